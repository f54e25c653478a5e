"""The low-memory merge (``shard_merge``) gives the single-process build's LTS, byte for byte.

The shard tasks run in this process (no Dask: tests/abstraction/test_shards.py runs them on a
2-worker cluster through the CLI); the merged LTS is written and compared with the bytes of
``build_lts``'s, for the free policy and for the one-direction policies (whose search keeps
only some actions).
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from lts2smv.abstraction.build import build_lts
from lts2smv.abstraction.shard_files import ShardFileError, read_shard, shard_name, write_shard
from lts2smv.abstraction.shard_merge import IdLookup, merged_lts
from lts2smv.abstraction.shards import ShardJob, plan_shards, run_shard
from lts2smv.lts_writers import write_json, write_npz
from repo_paths import EXAMPLES, POLYGONS
from spread_systems import spread_system

LSHAPE = json.loads((EXAMPLES / "lshape.json").read_text())["polygon"]
FIG1B = json.loads((POLYGONS / "fig1b.json").read_text())["polygon"]


def shards_of(tmp_path, system, ev, n):
    plan = plan_shards(system, ev, n)
    for i, intervals in enumerate(plan.shards):
        run_shard(ShardJob(system, plan.build, i, intervals, str(tmp_path / shard_name(i))))
    return plan


def same_bytes(tmp_path, a, b) -> bool:
    out = []
    for name, lts in (("a", a), ("b", b)):
        write_npz(lts, tmp_path / f"{name}.lts.npz")
        write_json(lts, tmp_path / f"{name}.lts.json")
        out.append(((tmp_path / f"{name}.lts.npz").read_bytes(), (tmp_path / f"{name}.lts.json").read_bytes()))
    return out[0] == out[1]


@pytest.mark.parametrize("polygon, k, n, policy", [(LSHAPE, 2, 3, "free"), (LSHAPE, 3, 4, "free"), (LSHAPE, 3, 2, "cw"),
                                                    (FIG1B, 3, 5, "free"), (FIG1B, 2, 4, "ccw"), (LSHAPE, 4, 3, "free")])
def test_merged_lts_is_the_single_process_lts(tmp_path, monkeypatch, polygon, k, n, policy):
    import lts2smv.abstraction.shard_merge as shard_merge

    monkeypatch.setattr(shard_merge, "CHUNK", 97)  # many chunks per search layer and per renumbering step
    system, ev = spread_system(polygon, k)
    plain = build_lts(system, policy=policy, nudge=True, events=ev)
    plan = shards_of(tmp_path, system, ev, n)
    warnings = []
    merged = merged_lts(system, ev, plan, tmp_path, policy, nudge=True, warn=warnings.append)
    assert merged.num_states == plain.num_states and np.array_equal(merged.transitions, plain.transitions)
    assert same_bytes(tmp_path, plain, merged)
    assert any("loop on 'idle'" in w for w in warnings) == ("idle" in plain.actions)


def test_a_search_that_kept_no_rows_is_made_again(tmp_path, monkeypatch):
    """The plain search keeps no rows when a refined build may follow (some state is unsure); if none
    is reachable after all, the merge searches again, keeping them: the same LTS, byte for byte."""
    import lts2smv.abstraction.shard_merge as shard_merge

    kept, search = [], shard_merge.reachable

    def first_keeps_none(space, start, ok, scratch=None):
        kept.append(scratch is not None and len(kept) > 0)
        return search(space, start, ok, scratch if kept[-1] else None)

    monkeypatch.setattr(shard_merge, "reachable", first_keeps_none)
    system, ev = spread_system(LSHAPE, 2)
    plain = build_lts(system, policy="cw", nudge=True, events=ev)
    merged = merged_lts(system, ev, shards_of(tmp_path, system, ev, 3), tmp_path, "cw", nudge=True)
    assert kept == [False, True]
    assert same_bytes(tmp_path, plain, merged)


def test_labels_are_made_on_the_worker_and_checked(tmp_path):
    system, ev = spread_system(LSHAPE, 3)
    plan = shards_of(tmp_path, system, ev, 2)
    data, meta = read_shard(tmp_path / shard_name(0), plan.expect(0))
    assert data.labels is not None and len(data.labels) == meta["states"] and "labels_sha256" in meta
    # labels altered after the meta was written: the labels' checksum catches it
    bad = data.labels.copy()
    bad[0, 0] = ~bad[0, 0]
    from dataclasses import replace
    write_shard(tmp_path / "x.npz", replace(data, labels=bad), {})
    with np.load(tmp_path / "x.npz") as z:
        arrays = {name: z[name] for name in z.files}
    m = json.loads(arrays.pop("meta").tobytes())
    m["labels_sha256"] = meta["labels_sha256"]
    with open(tmp_path / "x.npz", "wb") as handle:
        np.savez(handle, meta=np.frombuffer(json.dumps(m).encode(), dtype=np.uint8), **arrays)
    with pytest.raises(ShardFileError, match="labels"):
        read_shard(tmp_path / "x.npz", {})


def test_a_shard_without_labels_is_labelled_by_the_merge(tmp_path):
    """Shards written before labels moved to the workers still merge to the same LTS."""
    system, ev = spread_system(LSHAPE, 3)
    plan = shards_of(tmp_path, system, ev, 3)
    data, meta = read_shard(tmp_path / shard_name(1), plan.expect(1))
    from dataclasses import replace
    write_shard(tmp_path / shard_name(1), replace(data, labels=None, unsure=None, why=None), plan.expect(1))
    assert read_shard(tmp_path / shard_name(1), plan.expect(1))[0].labels is None
    assert same_bytes(tmp_path, build_lts(system, nudge=True, events=ev), merged_lts(system, ev, plan, tmp_path, nudge=True))


def test_lookup_and_repeats():
    codes = np.array([50, 10, 40, 20], np.int64)
    look = IdLookup(codes)
    assert look.ids(np.array([20, 50, 10])).tolist() == [3, 0, 1]
    assert look.repeated() is None
    with pytest.raises(ShardFileError, match="in no shard"):
        look.ids(np.array([30]))
    assert IdLookup(np.array([5, 7, 5])).repeated() == (0, 2)


def test_keys_wider_than_one_word(tmp_path, monkeypatch):
    """Keys over 64 bits are looked up as multi-word codes (``KeyCodes``' void rows): same LTS."""
    import lts2smv.abstraction.shard_merge as shard_merge
    from lts2smv.abstraction.keyarray import KeyCodes

    def wide(ev, k):
        coder = KeyCodes(np.array([[1 << 40] * k + [1 << 30] * (k * (k - 1) // 2)], np.int64), k)
        assert len(coder.layout) > 1
        return coder

    monkeypatch.setattr(shard_merge, "key_coder", wide)
    system, ev = spread_system(LSHAPE, 3)
    plan = shards_of(tmp_path, system, ev, 3)
    assert same_bytes(tmp_path, build_lts(system, nudge=True, events=ev), merged_lts(system, ev, plan, tmp_path, nudge=True))


def test_missing_or_foreign_shards_are_refused(tmp_path):
    system, ev = spread_system(LSHAPE, 3)
    plan = shards_of(tmp_path, system, ev, 3)
    (tmp_path / shard_name(2)).unlink()
    with pytest.raises(ShardFileError, match="shard-0002.npz is missing"):
        merged_lts(system, ev, plan, tmp_path, nudge=True)
    # shard 1's file in shard 2's place: another shard number and intervals
    (tmp_path / shard_name(2)).write_bytes((tmp_path / shard_name(1)).read_bytes())
    with pytest.raises(ShardFileError, match="shard-0002.npz has shard 1, expected 2"):
        merged_lts(system, ev, plan, tmp_path, nudge=True)


def test_undecided_states_hand_the_build_to_the_refined_shards(tmp_path):
    """k = 3 with states whose covering the sequence does not decide (the Lemma 1 example): the
    merge finds them among the reachable states, the shards' refined walks run (in this process)
    and their merge gives the single-process refined LTS, byte for byte."""
    from lts2smv.abstraction.events import compute_events
    from lts2smv.abstraction.refined_shards import refined_name
    from lts2smv.system import load_system

    system = load_system(EXAMPLES / "lemma1_counterexample.json")
    ev = compute_events(system)
    plain = build_lts(system, events=ev)
    plan = shards_of(tmp_path, system, ev, 3)
    merged = merged_lts(system, ev, plan, tmp_path)
    assert all((tmp_path / refined_name(i)).exists() for i in range(3))
    assert len(plain.sequences[0]) and any("]" in t for seq in plain.sequences for t in seq)  # split states exist
    assert same_bytes(tmp_path, plain, merged)
