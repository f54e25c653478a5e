"""The sharded refined build (``refined_shards``) gives the single-process refined LTS, byte for byte.

Fast: the refined shard file's identity checks, and the layout of the shards' refined states and
rows in the single-process creation order (hand case). Slow: the Lemma 1 example with three robots
and the twisted star with four, in process and through ``build --shards`` on a 2-worker LocalCluster,
against ``build`` without shards (the in-process Lemma 1 case is in test_shard_merge.py).
"""
from __future__ import annotations

import time
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from lts2smv.abstraction.build import build_lts
from lts2smv.abstraction.events import compute_events
from lts2smv.abstraction.refined_shards import (RefinedPart, read_part, refined_name, refined_recorder, run_refined_shard,
                                              write_part)
from lts2smv.abstraction.shard_files import ShardFileError, shard_name
from lts2smv.abstraction.shard_merge import merged_lts
from lts2smv.abstraction.shards import ShardJob, plan_shards, run_shard
from lts2smv.cli import app
from lts2smv.lts_writers import write_npz
from lts2smv.system import load_system
from repo_paths import EXAMPLES

EXPECT = {"build": "b" * 64, "shard": 1, "intervals": [3, 4], "plain_sha256": "c" * 64}


def tiny_part(n_plain=3) -> RefinedPart:
    cfg = ((0, Fraction(1, 3)), (2, Fraction(1, 2)))
    return RefinedPart(n_plain, {1: ((("t",),),)}, [(1, (True,)), (2, ()), (1, (False,))], [cfg, cfg, cfg], 2,
                       [((0, 0, 1), (cfg, (0, Fraction(2, 5)))), ((2, 1, 0), (cfg, (0, Fraction(1, 4))))], 1)


def test_part_file_round_trip_and_refusals(tmp_path):
    path = tmp_path / refined_name(1)
    write_part(path, tiny_part(), EXPECT)
    assert read_part(path, EXPECT) == tiny_part()
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temporary file left
    with pytest.raises(ShardFileError, match="another build"):
        read_part(path, {**EXPECT, "plain_sha256": "d" * 64})  # its plain shard was recomputed differently
    raw = bytearray(path.read_bytes())
    raw[-10] ^= 0xFF
    path.write_bytes(bytes(raw))
    with pytest.raises(ShardFileError, match="checksum|unreadable"):
        read_part(path, EXPECT)
    with pytest.raises(ShardFileError, match="missing"):
        read_part(tmp_path / refined_name(2), EXPECT)


def test_refined_states_are_laid_out_as_the_single_process_creates_them():
    """Plain walks of every shard first (b ascending), then the refined cells' walks: ids and rows."""
    ev = compute_events(load_system(EXAMPLES / "lshape.json"))
    a, b = tiny_part(3), tiny_part(4)  # states: a 0,1 | b 0,1 (plain walks), a 2 | b 2 (refined cells)
    rec = refined_recorder(ev, 2, 7, [a, b])
    assert rec.keys == [(1, (True,)), (2, ()), (4, (True,)), (5, ()), (1, (False,)), (4, (False,))]
    assert [rec.ids[key] for key in rec.keys] == list(range(6))
    # a's row 0->1 and b's (offset 2) 0->1 come from the plain walks; then a's 2->0 and b's 2->0.
    assert list(rec.found) == [(0, 0, 1), (2, 0, 3), (4, 1, 0), (5, 1, 2)]
    assert rec.triples == {1: a.triples[1], 4: b.triples[1]} and rec.triples_of(0) == ()
    with pytest.raises(ShardFileError, match="plain states"):
        refined_recorder(ev, 2, 8, [a, b])


# -- end to end (slow: each single-process refined build takes minutes here) --------------------------
def _same_file(tmp_path, a, b) -> bool:
    write_npz(a, tmp_path / "a.lts.npz")
    write_npz(b, tmp_path / "b.lts.npz")
    return (tmp_path / "a.lts.npz").read_bytes() == (tmp_path / "b.lts.npz").read_bytes()


@pytest.mark.slow
def test_twisted_star_four_robots_in_process(tmp_path):
    system = load_system(EXAMPLES / "twisted_star4.json")
    ev = compute_events(system)
    plan = plan_shards(system, ev, 4)
    for i, intervals in enumerate(plan.shards):
        run_shard(ShardJob(system, plan.build, i, intervals, str(tmp_path / shard_name(i))))
    merged = merged_lts(system, ev, plan, tmp_path)
    assert any((tmp_path / refined_name(i)).exists() for i in range(4))
    one = build_lts(system, events=ev)
    assert _same_file(tmp_path, one, merged)
    # and the per-state assembly kept as oracle (four robots: states with several split triples)
    from old_refined_build import build_refined as per_state
    from lts2smv.abstraction.build import initial_configuration

    intervals, params = initial_configuration(system, ev)
    old = per_state(system, ev, "free", tuple(zip(intervals, params)))
    assert max(s[-1].startswith("[") + s[-2].startswith("[") for s in old.sequences) == 2
    for field in ("labels", "transitions", "robot_intervals"):
        assert np.array_equal(np.asarray(getattr(old, field)), np.asarray(getattr(one, field))), field
    assert list(old.sequences) == list(one.sequences) and list(old.witnesses) == list(one.witnesses)


@pytest.mark.slow
@pytest.mark.parametrize("example, n", [("lemma1_counterexample.json", 3), ("twisted_star4.json", 5)])
def test_sharded_refined_build_on_a_local_cluster(tmp_path, example, n):
    pytest.importorskip("distributed", reason="dask.distributed is the shards extra: pip install -e '.[shards]'")
    runner = CliRunner()
    plain, sharded = tmp_path / "plain.lts.npz", tmp_path / "sharded.lts.npz"
    system = str(EXAMPLES / example)
    assert runner.invoke(app, ["build", system, "-o", str(plain)]).exit_code == 0
    result = runner.invoke(app, ["build", system, "-o", str(sharded), "--shards", str(n), "--workers", "2",
                                 "--shard-dir", str(tmp_path / "sd")])
    assert result.exit_code == 0, result.stderr
    assert sorted(p.name for p in (tmp_path / "sd").glob("refined-*.pkl")) == [refined_name(i) for i in range(n)]
    assert plain.read_bytes() == sharded.read_bytes()


# Module-level tasks, so Dask's workers import them from this test module.
def last_plain_shard_waits(job: ShardJob) -> dict:
    """A plain shard; the last one first waits a few seconds, so a worker is free before the merge can start."""
    if job.index == 2:
        time.sleep(4)
    return run_shard(job)


def refined_noting_its_start(job: ShardJob) -> dict:
    """A refined shard that first writes the time it started beside its plain shard file."""
    Path(job.path).with_suffix(".started").write_text(repr(time.time()))
    return run_refined_shard(job)


def test_refined_shards_start_before_the_merge(tmp_path):
    """A refined shard starts as soon as its plain shard is written: here, while the last plain shard still runs."""
    pytest.importorskip("distributed", reason="dask.distributed is the shards extra: pip install -e '.[shards]'")
    from lts2smv.abstraction.dask_shards import sharded_build

    system = load_system(EXAMPLES / "lemma1_counterexample.json")
    ev = compute_events(system)
    merging: list[float] = []
    figures: list[dict] = []
    told: list[dict] = []
    lts = sharded_build(system, ev, 3, tmp_path / "sd", workers=2, figures=figures, task=last_plain_shard_waits,
                        refined_task=refined_noting_its_start, on_merge=lambda _n: merging.append(time.time()),
                        on_refined=told.append)
    started = {int(p.stem.split("-")[1]): float(p.read_text()) for p in (tmp_path / "sd").glob("shard-*.started")}
    plain = {f["shard"]: f for f in figures if "states" in f}
    assert sorted(plain) == [0, 1, 2] and sorted(started) == [0, 1, 2]
    assert sorted(f["shard"] for f in told) == [0, 1, 2]  # the progress bar's: every refined shard, once
    early = [i for i in (0, 1) if plain[i]["unsure"]]
    assert early, "the test needs unsure states in a shard before the last"
    assert all(started[i] < merging[0] for i in early), (started, merging[0])
    assert lts.num_states == len(lts.sequences) > 0
