"""Plain ``build`` on two forked workers (threshold forced low) gives the one-process bytes; failures are one line."""
from __future__ import annotations

import json
import os

import pytest
from typer.testing import CliRunner

import lts2smv.abstraction.local_shards as local_shards
import lts2smv.abstraction.shard_merge as shard_merge
from lts2smv.abstraction.build import build_lts
from lts2smv.abstraction.local_shards import parallel_walks
from lts2smv.cli import app
from lts2smv.errors import ShardError
from lts2smv.lts_writers import write_json, write_npz
from repo_paths import EXAMPLES, POLYGONS
from spread_systems import spread_system

LSHAPE = json.loads((EXAMPLES / "lshape.json").read_text())["polygon"]
FIG1B = json.loads((POLYGONS / "fig1b.json").read_text())["polygon"]
runner = CliRunner()


def written(tmp_path, lts, name: str) -> tuple[bytes, bytes]:
    write_npz(lts, tmp_path / f"{name}.lts.npz")
    write_json(lts, tmp_path / f"{name}.lts.json")
    return (tmp_path / f"{name}.lts.npz").read_bytes(), (tmp_path / f"{name}.lts.json").read_bytes()


def two_workers(monkeypatch) -> None:
    monkeypatch.setattr(local_shards, "MIN_CELLS", 0)
    monkeypatch.setattr(local_shards, "worker_count", lambda: 2)


@pytest.mark.parametrize("polygon, k, policy", [(LSHAPE, 2, "free"), (LSHAPE, 3, "free"), (LSHAPE, 3, "cw"),
                                                (FIG1B, 2, "free"), (LSHAPE, 4, "ccw")])
def test_two_workers_give_the_one_process_bytes(tmp_path, monkeypatch, polygon, k, policy):
    system, ev = spread_system(polygon, k)
    one = build_lts(system, policy=policy, nudge=True, events=ev)
    assert parallel_walks(ev, k, policy, False, True) == 1  # these small systems stay in one process by default
    two_workers(monkeypatch)
    calls = []
    real = local_shards.local_build
    monkeypatch.setattr(local_shards, "local_build", lambda *a, **kw: calls.append(a[2]) or real(*a, **kw))
    two = build_lts(system, policy=policy, nudge=True, events=ev)
    assert calls == [2]  # the parallel path did run, on two workers
    assert written(tmp_path, one, "one") == written(tmp_path, two, "two")


def test_only_big_free_or_one_direction_builds_without_certificates_go_parallel(monkeypatch):
    system, ev = spread_system(FIG1B, 3)
    monkeypatch.setattr(local_shards, "worker_count", lambda: 2)
    monkeypatch.setattr(local_shards, "MIN_CELLS", len(ev.intervals) ** 3)
    assert parallel_walks(ev, 3, "free", False, True) == 2
    assert parallel_walks(ev, 2, "free", False, True) == 1  # |I|^2 is under the threshold
    assert parallel_walks(ev, 3, "free", True, True) == 1  # certificates: one process
    assert parallel_walks(ev, 3, "pkg.mod:fn", False, False) == 1  # a policy file: one process
    monkeypatch.setattr(local_shards, "worker_count", lambda: 1)
    assert parallel_walks(ev, 3, "free", False, True) == 1


_REAL_TASK = local_shards.shard_task


def _fails(ev, job):
    """Shard 0 fails, the others run: the error must name shard 0 whichever worker reports first."""
    if job.index == 0:
        raise ValueError("boom")
    return _REAL_TASK(ev, job)


def _dies(ev, job):
    os._exit(3)


def _merge_dies(context, shard):
    os._exit(3)


@pytest.mark.parametrize("where, task, message", [
    ("walk", _fails, r"shard-0000\.npz \(intervals 0-\d+\) failed in a walk worker: ValueError: boom"),
    ("walk", _dies, "a walk or merge worker died"),
    ("merge", _merge_dies, "a walk or merge worker died")])
def test_a_failing_worker_is_one_error_line_and_no_output(tmp_path, monkeypatch, where, task, message):
    system, ev = spread_system(LSHAPE, 3)
    two_workers(monkeypatch)
    if where == "walk":
        monkeypatch.setattr(local_shards, "shard_task", task)
    else:
        monkeypatch.setattr(shard_merge, "_shard_codes", task)
    with pytest.raises(ShardError, match=message):
        build_lts(system, nudge=True, events=ev)
    path = tmp_path / "lshape3.json"
    path.write_text(json.dumps({"polygon": LSHAPE, "robots": [[str(c) for c in (r.x, r.y)] for r in system.robots]}))
    out = tmp_path / "out.lts.npz"
    result = runner.invoke(app, ["build", str(path), "--nudge", "-o", str(out)])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    errors = [line for line in lines if not line.startswith("warning: ")]  # the start's nudge may be reported first
    assert len(errors) == 1 and errors[0].startswith("error: ") and "worker" in errors[0], result.stderr
    assert not out.exists()


CROSS = {"polygon": [[0, 0], [8, 0], [8, 2], [5, 2], [5, 6], [8, 6], [8, 8], [0, 8], [0, 6], [3, 6], [3, 2], [0, 2]],
         "robots": [["8", "2/7"], ["8", "44/7"], ["48/7", "0"]]}  # split states (tests/abstraction/test_refined_complete.py)


def test_split_states_walk_their_refined_shards_in_the_workers(tmp_path, monkeypatch):
    """A system whose covering the sequence leaves open: the refined walks run per shard in the
    workers and the LTS is the one-process refined build's, byte for byte."""
    from lts2smv.abstraction.events import compute_events
    from lts2smv.system import parse_system

    system = parse_system(CROSS, "cross")
    ev = compute_events(system)
    one = build_lts(system, events=ev)
    assert any("]" in t for seq in one.sequences for t in seq)  # refined states exist
    two_workers(monkeypatch)
    calls = []
    real = local_shards.refined_from_shards
    monkeypatch.setattr(local_shards, "refined_from_shards", lambda *a, **kw: calls.append(a[3]) or real(*a, **kw))
    two = build_lts(system, events=ev)
    assert len(calls) == 1 and len(calls[0].shards) > 1  # the refined shards did run, from the plain shards' plan
    assert written(tmp_path, one, "one") == written(tmp_path, two, "two")
