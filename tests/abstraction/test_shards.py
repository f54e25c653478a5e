"""Sharded builds: the partition, shard files, the exact merge, and `build --shards` on a 2-worker Dask cluster.

The claim under test is that the sharded build is the single-process build: the merged Space
equals the walked one (keys, witnesses with their types, ids, transitions), and the written
LTS files are byte-identical (compared with ``cmp``-style equality of the bytes).
"""
from __future__ import annotations

import json
import os
import time
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from gmpy2 import mpq
from hypothesis import given, strategies as st
from typer.testing import CliRunner

from lts2smv.abstraction.events import compute_events
from lts2smv.abstraction.shard_files import (ShardData, ShardFileError, decode_values, encode_values, payload, read_shard,
                                             shard_name, write_shard)
from lts2smv.abstraction.shards import ShardJob, merge_shards, partition, plan_shards, run_shard
from lts2smv.abstraction.space import unique_rows
from lts2smv.abstraction.statespace import Walker
from lts2smv.cli import app
from lts2smv.errors import ShardError
from lts2smv.lts import read_lts
from lts2smv.system import parse_system
from repo_paths import EXAMPLES, POLYGONS
from spread_systems import spread_system

REQUIRE = bool(os.environ.get("LTS2SMV_REQUIRE_CHECKERS"))
try:
    import distributed  # noqa: F401
    HAVE_DASK = True
except ImportError:  # pragma: no cover - CI installs the shards extra
    HAVE_DASK = False

runner = CliRunner()
LSHAPE = json.loads((EXAMPLES / "lshape.json").read_text())["polygon"]
FIG1B = json.loads((POLYGONS / "fig1b.json").read_text())["polygon"]


def need_dask():
    if not HAVE_DASK:
        if REQUIRE:
            pytest.fail("LTS2SMV_REQUIRE_CHECKERS is set but dask.distributed is missing: pip install -e '.[shards]'")
        pytest.skip("dask.distributed is not installed (pip install -e '.[shards]')")


def system_file(tmp_path: Path, polygon, k: int) -> Path:
    system, _ = spread_system(polygon, k)
    doc = {"polygon": polygon, "robots": [[str(p.x), str(p.y)] for p in system.robots]}
    path = tmp_path / f"system{k}.json"
    path.write_text(json.dumps(doc))
    return path


# --- the partition ---------------------------------------------------------------------------------
def test_partition_by_hand():
    assert partition([1, 1, 1, 1], 2) == [(0, 1), (2, 3)]
    assert partition([5, 1, 1, 1, 1, 1], 2) == [(0,), (1, 2, 3, 4, 5)]  # 5 | 5
    assert partition([1, 1, 1, 1, 1, 5], 2) == [(0, 1, 2, 3, 4), (5,)]
    assert partition([3, 3, 3], 3) == [(0,), (1,), (2,)]
    assert partition([7], 1) == [(0,)]
    with pytest.raises(ValueError):
        partition([1, 2], 3)


@given(st.lists(st.integers(0, 50), min_size=1, max_size=40), st.data())
def test_partition_covers_in_order_and_balances(weights, data):
    n = data.draw(st.integers(1, len(weights)))
    parts = partition(weights, n)
    assert len(parts) == n and all(parts)
    assert [b for p in parts for b in p] == list(range(len(weights)))  # contiguous, in order, each b once
    w = [max(1, x) for x in weights]
    # No shard exceeds its fair share by more than the two heaviest intervals (cuts at the quantiles).
    heavy = sum(sorted(w)[-2:])
    assert max(sum(w[b] for b in p) for p in parts) <= sum(w) / n + heavy


# --- shard files -----------------------------------------------------------------------------------
def test_values_keep_exact_value_and_type():
    values = (mpq(1, 3), Fraction(-7, 2), mpq(10**30 + 1, 10**29), Fraction(0))
    back = decode_values(encode_values(values))
    assert back == values and [type(v) for v in back] == [type(v) for v in values]


def small_space(k: int = 3):
    system, ev = spread_system(LSHAPE, k)
    walker = Walker(ev, k)
    walker.run(only=[1, 2])
    return walker.space


def test_shard_file_round_trip_and_corruption(tmp_path):
    space = small_space()
    data = payload(space, 3)
    path = tmp_path / shard_name(0)
    meta = write_shard(path, data, {"build": "x", "shard": 0, "intervals": [1, 2]})
    got, meta2 = read_shard(path, {"build": "x", "shard": 0})
    assert meta2 == meta and meta["states"] == len(space.keys) and meta["rows"] == len(space.src)
    assert [tuple(r) for r in got.keys.tolist()] == list(space.keys)
    assert [tuple(got.values[j] for j in row) for row in got.witness.tolist()] == space.witness
    assert np.array_equal(got.rows, space.walked_rows())
    with pytest.raises(ShardFileError, match="build"):
        read_shard(path, {"build": "y"})
    # A flipped byte inside the zip: the archive's CRC catches it.
    raw = bytearray(path.read_bytes())
    raw[raw.index(data.keys.tobytes()[:64]) + 40] ^= 1
    path.write_bytes(bytes(raw))
    with pytest.raises(ShardFileError, match="unreadable"):
        read_shard(path, {})
    # A valid archive whose key array was changed after its meta was written: the SHA-256 catches it.
    keys = data.keys.copy()
    keys[0, 0] += 1
    with open(path, "wb") as handle:
        np.savez(handle, meta=np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8), keys=keys, witness=data.witness,
                 values=encode_values(data.values), rows=data.rows)
    with pytest.raises(ShardFileError, match="checksum"):
        read_shard(path, {})
    path.write_bytes(bytes(raw[: len(raw) // 2]))
    with pytest.raises(ShardFileError, match="unreadable"):
        read_shard(path, {})
    path.unlink()
    with pytest.raises(ShardFileError, match="missing"):
        read_shard(path, {})


def test_payload_numbers_values_by_first_appearance_and_keeps_types_apart():
    space = small_space()
    half = Fraction(1, 2)
    space.witness[0] = (mpq(1, 2), half, mpq(1, 2))  # equal values of two types: two entries
    data = payload(space, 3)
    expect: dict = {}
    for wit in space.witness:
        for v in wit:
            expect.setdefault((type(v), v), len(expect))
    assert [(type(v), v) for v in data.values] == list(expect)
    assert data.witness[0].tolist() == [0, 1, 0]
    assert [tuple(data.values[j] for j in row) for row in data.witness.tolist()] == space.witness
    space.witness[1] = (0.5, half, half)
    with pytest.raises(TypeError, match="float"):
        payload(space, 3)


def test_counts_are_checked_besides_the_checksum(tmp_path):
    data = payload(small_space(), 3)
    path = tmp_path / shard_name(0)
    write_shard(path, ShardData(data.keys[:-1], data.witness[:-1], data.values, data.rows[:0]), {"build": "x"})
    got, meta = read_shard(path, {"build": "x"})
    assert meta["states"] == len(data.keys) - 1 and meta["rows"] == 0  # what was written is what is read


# --- the merge equals the single-process walk --------------------------------------------------------
@pytest.mark.parametrize("polygon, k, n", [(LSHAPE, 2, 3), (LSHAPE, 3, 4), (FIG1B, 3, 5), (LSHAPE, 4, 2)])
def test_merge_equals_single_process_walk(tmp_path, polygon, k, n):
    system, ev = spread_system(polygon, k)
    whole = Walker(ev, k).run()
    plan = plan_shards(system, ev, n)
    for i, intervals in enumerate(plan.shards):  # the shard tasks, run in this process
        run_shard(ShardJob(system, plan.build, i, intervals, str(tmp_path / shard_name(i))))
    merged = merge_shards(ev, plan, tmp_path).space
    assert list(merged.keys) == list(whole.keys)
    assert dict(merged.index) == dict(whole.index)
    assert merged.witness == whole.witness
    assert [type(v) for w in merged.witness for v in w] == [type(v) for w in whole.witness for v in w]
    n = len(whole.keys)  # a shard stores its robot-0 rows without repeats (sorted): the same moves
    assert np.array_equal(unique_rows(merged.walked_rows(), n), unique_rows(whole.walked_rows(), n))
    assert np.array_equal(merged.transitions(), whole.transitions())
    # Every shard holds exactly the states with robot 1 in its intervals.
    for i, intervals in enumerate(plan.shards):
        data, _ = read_shard(tmp_path / shard_name(i), plan.expect(i))
        assert len(data.keys) == sum(1 for key in whole.keys if key[1] in intervals)


def test_merge_refuses_a_missing_or_foreign_shard(tmp_path):
    system, ev = spread_system(LSHAPE, 3)
    plan = plan_shards(system, ev, 3)
    for i, intervals in enumerate(plan.shards):
        run_shard(ShardJob(system, plan.build, i, intervals, str(tmp_path / shard_name(i))))
    (tmp_path / shard_name(0)).rename(tmp_path / "kept")
    (tmp_path / shard_name(1)).rename(tmp_path / shard_name(0))  # shard 1's file under shard 0's name
    with pytest.raises(ShardFileError, match="shard-0000.npz has shard 1"):
        merge_shards(ev, plan, tmp_path)
    (tmp_path / shard_name(0)).rename(tmp_path / shard_name(1))
    with pytest.raises(ShardFileError, match="shard-0000.npz is missing"):
        merge_shards(ev, plan, tmp_path)


def test_build_id_names_system_k_and_shard_count():
    system, ev = spread_system(LSHAPE, 3)
    other, _ = spread_system(LSHAPE, 2)
    moved = parse_system({"polygon": LSHAPE, "robots": [[str(p.x), str(p.y)] for p in system.robots[::-1]]}, "t")
    ids = {plan_shards(system, ev, 3).build, plan_shards(system, ev, 4).build, plan_shards(other, ev, 3).build,
           plan_shards(moved, ev, 3).build}
    assert len(ids) == 4
    assert plan_shards(system, ev, 3) == plan_shards(system, compute_events(system), 3)  # deterministic


# --- build --shards on Dask ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def scheduler():
    """A 2-worker LocalCluster (processes) shared by the CLI tests; its address."""
    need_dask()
    from lts2smv.abstraction.dask_shards import local_cluster

    cluster = local_cluster(2)
    yield cluster.scheduler_address
    cluster.close()


def build(args) -> tuple[int, str]:
    result = runner.invoke(app, ["build", "--nudge", *map(str, args)])
    return result.exit_code, result.stderr


def plain_and_sharded(tmp_path, system, suffix, *extra):
    plain, sharded = tmp_path / f"plain{suffix}", tmp_path / f"sharded{suffix}"
    assert build([system, "-o", plain])[0] == 0
    code, err = build([system, "-o", sharded, *extra])
    assert code == 0, err
    return plain.read_bytes(), sharded.read_bytes()


@pytest.mark.parametrize("polygon, k, n, suffix", [(LSHAPE, 2, 3, ".lts.npz"), (LSHAPE, 3, 4, ".lts.json"),
                                                    (FIG1B, 3, 6, ".lts.npz")])
def test_sharded_build_is_byte_identical(tmp_path, scheduler, polygon, k, n, suffix):
    system = system_file(tmp_path, polygon, k)
    plain, sharded = plain_and_sharded(tmp_path, system, suffix, "--shards", n, "--scheduler", scheduler)
    assert plain == sharded
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # the temporary shard folder is gone


def test_default_local_cluster(tmp_path):
    need_dask()
    system = system_file(tmp_path, LSHAPE, 3)
    plain, sharded = plain_and_sharded(tmp_path, system, ".lts.npz", "--shards", 3, "--workers", 2)
    assert plain == sharded


def test_sharded_product_is_byte_identical(tmp_path, scheduler):
    """--algorithm with --shards: the free LTS from the shards, then the same product."""
    args = [EXAMPLES / "lshape.json", "--algorithm", EXAMPLES / "algorithms" / "bounce.toml", "--no-cache"]
    plain, sharded = tmp_path / "plain.lts.npz", tmp_path / "sharded.lts.npz"
    assert build([*args, "-o", plain])[0] == 0
    code, err = build([*args, "-o", sharded, "--shards", 3, "--scheduler", scheduler, "--shard-dir", tmp_path / "sd"])
    assert code == 0, err
    assert plain.read_bytes() == sharded.read_bytes()
    assert sorted(p.name for p in (tmp_path / "sd").glob("shard-*.npz")) == [shard_name(i) for i in range(3)]


def test_sharded_witnesses_are_byte_identical_and_resume(tmp_path, scheduler):
    """--witnesses with --shards: each shard's certificates beside it, merged in shard order."""
    system = system_file(tmp_path, LSHAPE, 3)
    folder = tmp_path / "sd"
    first, sharded = tmp_path / "plain.lts.npz", tmp_path / "sharded.lts.npz"
    assert build([system, "-o", first, "--witnesses"])[0] == 0
    code, err = build([system, "-o", sharded, "--witnesses", "--shards", 4, "--scheduler", scheduler, "--shard-dir", folder])
    assert code == 0, err
    plain = first.read_bytes()
    assert plain == sharded.read_bytes()
    lts = read_lts(first)  # the certificates themselves are checked by replay in tests/validating
    assert lts.certificates is not None and sum(c is not None for c in lts.certificates) == len(lts.transitions)
    names = sorted(p.name for p in folder.glob("certificates-*.npz"))
    assert names == [f"certificates-{i:04d}.npz" for i in range(4)]
    stamps = {p.name: p.stat().st_mtime_ns for p in folder.iterdir()}
    (folder / names[2]).unlink()
    time.sleep(0.01)
    again = tmp_path / "again.lts.npz"
    assert build([system, "-o", again, "--witnesses", "--shards", 4, "--scheduler", scheduler, "--shard-dir", folder])[0] == 0
    assert again.read_bytes() == plain
    changed = sorted(p.name for p in folder.iterdir() if p.stat().st_mtime_ns != stamps.get(p.name))
    assert changed == [names[2], shard_name(2)]  # the shard walked again, with its recorder
    other = tmp_path / "other.lts.npz"  # the folder of a build with certificates is not one without
    code, err = build([system, "-o", other, "--shards", 4, "--scheduler", scheduler, "--shard-dir", folder])
    assert code == 2 and "holds the shards of another build" in err and not other.exists()


def test_resume_recomputes_only_missing_and_corrupt_shards(tmp_path, scheduler):
    system = system_file(tmp_path, FIG1B, 3)
    folder = tmp_path / "sd"
    first = tmp_path / "first.lts.npz"
    assert build([system, "-o", first, "--shards", 5, "--scheduler", scheduler, "--shard-dir", folder])[0] == 0
    stamps = {p.name: p.stat().st_mtime_ns for p in folder.glob("shard-*.npz")}
    assert sorted(stamps) == [shard_name(i) for i in range(5)]
    (folder / shard_name(1)).unlink()
    corrupt = folder / shard_name(3)
    raw = bytearray(corrupt.read_bytes())
    raw[len(raw) // 2] ^= 0xFF  # inside the arrays (the zip's CRC or the checksum catches it)
    corrupt.write_bytes(bytes(raw))
    stamps[shard_name(3)] = corrupt.stat().st_mtime_ns
    time.sleep(0.01)
    again = tmp_path / "again.lts.npz"
    assert build([system, "-o", again, "--shards", 5, "--scheduler", scheduler, "--shard-dir", folder])[0] == 0
    now = {p.name: p.stat().st_mtime_ns for p in folder.glob("shard-*.npz")}
    changed = sorted(name for name in now if now[name] != stamps.get(name))
    assert changed == [shard_name(1), shard_name(3)]
    assert again.read_bytes() == first.read_bytes()


# Fault injection: module-level tasks, so Dask's workers import them from this test module.
def dies_once(job: ShardJob) -> dict:
    """Shard 1's first attempt kills its worker process (a marker file records the attempt)."""
    marker = Path(job.path).with_suffix(".died")
    if job.index == 1 and not marker.exists():
        marker.write_text("x")
        os._exit(1)
    return run_shard(job)


def always_fails(job: ShardJob) -> dict:
    if job.index == 2:
        raise RuntimeError("disk full")
    return run_shard(job)


def sleeps_then_marks(job: ShardJob) -> dict:
    """A task still running when its cluster is closed: it marks its start, and its end 6 s later."""
    Path(job.path + ".started").write_text("x")
    time.sleep(6)
    Path(job.path).write_text("ran")
    return {"shard": job.index}


def test_closing_the_build_cluster_stops_what_still_runs(tmp_path):
    """The refined walks started ahead are dropped when the search needs none: closing the cluster
    ends them (its workers go), and a cluster given no job never starts one."""
    need_dask()
    from lts2smv.abstraction.dask_shards import ShardCluster

    idle = ShardCluster(None, 1, "rerun")
    assert idle.submit([], sleeps_then_marks, "refined") == {} and idle.collect({}, print) == []
    idle.close()
    assert idle._client is None
    cluster = ShardCluster(None, 1, "rerun")
    path = tmp_path / "ran"
    cluster.submit([ShardJob(None, "b" * 64, 0, (0,), str(path))], sleeps_then_marks, "refined")
    for _ in range(600):
        if Path(f"{path}.started").exists():
            break
        time.sleep(0.1)
    cluster.close()
    time.sleep(8)  # past the task's end, had it gone on
    assert Path(f"{path}.started").exists() and not path.exists()


def test_a_dead_worker_is_replaced_and_its_shard_rerun(tmp_path, scheduler):
    from lts2smv.abstraction.build import build_lts
    from lts2smv.abstraction.dask_shards import sharded_walk

    system, _ = spread_system(LSHAPE, 3)
    figures = []
    walk = sharded_walk(system, 3, tmp_path / "sd", scheduler=scheduler, task=dies_once, figures=figures)
    sharded = build_lts(system, nudge=True, walk=walk)
    assert (tmp_path / "sd" / "shard-0001.died").exists()
    assert sorted(f["shard"] for f in figures) == [0, 1, 2]
    plain = build_lts(system, nudge=True)
    assert np.array_equal(sharded.transitions, plain.transitions) and sharded.num_states == plain.num_states


def test_a_failing_shard_is_named(tmp_path, scheduler):
    from lts2smv.abstraction.build import build_lts
    from lts2smv.abstraction.dask_shards import sharded_walk

    system, _ = spread_system(LSHAPE, 3)
    walk = sharded_walk(system, 3, tmp_path / "sd", scheduler=scheduler, task=always_fails)
    with pytest.raises(ShardError, match=r"shard-0002.npz \(interval.*\) failed after 2 retries: RuntimeError: disk full"):
        build_lts(system, nudge=True, walk=walk)
    assert sorted(p.name for p in (tmp_path / "sd").glob("shard-*")) == [shard_name(0), shard_name(1)]  # kept for a resume


def one_error(tmp_path, args) -> str:
    before = sorted(p.name for p in tmp_path.iterdir())
    code, err = build(args)
    assert code == 2, err
    lines = [line for line in err.splitlines() if not line.startswith("warning: ")]  # the --nudge warnings
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    return lines[0]


def test_bad_shard_options(tmp_path):
    system = system_file(tmp_path, LSHAPE, 3)
    out = tmp_path / "out.lts.npz"
    assert "--shards 0: give a number of shards between 1 and" in one_error(tmp_path, [system, "-o", out, "--shards", 0])
    assert "--shards 999" in one_error(tmp_path, [system, "-o", out, "--shards", 999])
    assert "--scheduler needs --shards" in one_error(tmp_path, [system, "-o", out, "--scheduler", "tcp://127.0.0.1:9"])
    assert "--workers 0" in one_error(tmp_path, [system, "-o", out, "--shards", 2, "--workers", 0])


def test_unreachable_scheduler(tmp_path):
    need_dask()
    system = system_file(tmp_path, LSHAPE, 3)
    start = time.monotonic()
    message = one_error(tmp_path, [system, "-o", tmp_path / "out.lts.npz", "--shards", 2, "--scheduler", "tcp://127.0.0.1:9"])
    assert "--scheduler tcp://127.0.0.1:9: no Dask scheduler answered within 5 s" in message
    assert time.monotonic() - start < 60


def test_shard_folder_of_another_build(tmp_path, scheduler):
    system3, system2 = system_file(tmp_path, LSHAPE, 3), system_file(tmp_path, LSHAPE, 2)
    folder = tmp_path / "sd"
    assert build([system3, "-o", tmp_path / "a.lts.npz", "--shards", 2, "--scheduler", scheduler, "--shard-dir", folder])[0] == 0
    message = one_error(tmp_path, [system2, "-o", tmp_path / "b.lts.npz", "--shards", 2, "--scheduler", scheduler, "--shard-dir", folder])
    assert "holds the shards of another build" in message
    message = one_error(tmp_path, [system3, "-o", tmp_path / "b.lts.npz", "--shards", 3, "--scheduler", scheduler, "--shard-dir", folder])
    assert "holds the shards of another build" in message
    stray = tmp_path / "stray"
    stray.mkdir()
    (stray / "notes.txt").write_text("mine")
    message = one_error(tmp_path, [system3, "-o", tmp_path / "b.lts.npz", "--shards", 2, "--shard-dir", stray])
    assert "is not empty and has no manifest.json" in message
