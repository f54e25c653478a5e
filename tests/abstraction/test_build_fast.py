"""The fast output path (token orders from keys, streamed writers) against the slow, direct one.

Every state's sequence is recomputed from its witness by ``configuration_sequence`` (positions of
all points in Fractions, sorted), and every file is compared with what the plain writers
(one ``json.dumps`` of everything; ``np.savez_compressed`` of schema 1, read back) give.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lts2smv.abstraction.build import build_lts
from lts2smv.geometry.boundary import locate
from lts2smv.geometry.exact import format_number, parse_number
from lts2smv.geometry.predicates import Point
from lts2smv.lts import LTS, SCHEMA, TextRows, read_lts
from lts2smv.lts_writers import _state_record, write_json, write_npz
from lts2smv.abstraction.sequence import configuration_sequence
from old_npz import write_old_npz
from spread_systems import spread_system as midpoint_system

ROOT = Path(__file__).resolve().parents[2]
LSHAPE = [[0, 0], [6, 0], [6, 4], [3, 4], [3, 2], [0, 2]]


def fig(name: str):
    return json.loads((ROOT / "benchmarks" / "polygons" / f"{name}.json").read_text())["polygon"]


def slow_sequence(lts: LTS, ev, s: int) -> tuple[str, ...]:
    """The state's sequence recomputed from its witness points, in Fraction arithmetic."""
    intervals, params = [], []
    for r, (x, y) in enumerate(lts.witnesses[s]):
        e, t = locate(Point(parse_number(x), parse_number(y)), ev.vertices)
        a = ev.interval_of((e, t))
        assert a == lts.robot_intervals[s, r]
        intervals.append(a)
        params.append(t)
    return configuration_sequence(ev, lts.names, intervals, params)


@pytest.mark.parametrize("polygon, k", [(LSHAPE, 3), (fig("fig1b"), 3), (fig("fig1d"), 2)])
def test_sequences_equal_the_direct_computation(polygon, k):
    system, ev = midpoint_system(polygon, k)
    lts = build_lts(system, nudge=True, events=ev)
    assert isinstance(lts.sequences, TextRows)
    assert lts.num_states > 50
    for s in range(lts.num_states):
        seq = lts.sequences[s]
        assert seq == slow_sequence(lts, ev, s), s
        assert lts.sequences.json(s) == json.dumps(list(seq), separators=(",", ":"))
        assert lts.witnesses.json(s) == json.dumps([list(p) for p in lts.witnesses[s]], separators=(",", ":"))
    # the tokens are all distinct and every robot appears once, as a token of its own
    for s in range(0, lts.num_states, 7):
        seq = lts.sequences[s]
        assert len(set(seq)) == len(seq)
        assert all(seq.count(name) == 1 for name in lts.names)


def plain(lts: LTS) -> LTS:
    """The same LTS with its sequences and witnesses as plain tuples (the writers' slow path)."""
    return LTS(
        polygon=lts.polygon, robots=lts.robots, names=lts.names, policy=lts.policy, actions=lts.actions,
        propositions=lts.propositions, sequences=tuple(lts.sequences), labels=lts.labels,
        robot_edges=lts.robot_edges, robot_intervals=lts.robot_intervals,
        witnesses=tuple(lts.witnesses), initial=lts.initial, transitions=lts.transitions,
    )


def reference_json(lts: LTS) -> bytes:
    dump = lambda obj: json.dumps(obj, separators=(",", ":"), ensure_ascii=True)
    head = {
        "schema": SCHEMA, "system": lts.system_dict(), "actions": list(lts.actions),
        "propositions": list(lts.propositions), "initial": lts.initial,
        "num_states": lts.num_states, "num_transitions": int(len(lts.transitions)),
    }
    lines = [dump(_state_record(lts, s)) for s in range(lts.num_states)]
    rows = [f"[{a},{b},{c}]" for a, b, c in lts.transitions.tolist()]
    return (dump(head)[:-1] + ',\n"states":[\n' + ",\n".join(lines) + '\n],\n"transitions":[\n' + ",\n".join(rows) + "\n]}\n").encode()


def test_writers_equal_the_plain_writers(tmp_path):
    system, ev = midpoint_system(LSHAPE, 3)
    lts = build_lts(system, nudge=True, events=ev)
    slow = plain(lts)
    write_old_npz(slow, tmp_path / "old.lts.npz")
    old = read_lts(tmp_path / "old.lts.npz")
    for which in (lts, slow):
        write_npz(which, tmp_path / "a.lts.npz")
        back = read_lts(tmp_path / "a.lts.npz")
        assert list(back.sequences) == list(old.sequences) and list(back.witnesses) == list(old.witnesses)
        assert np.array_equal(back.transitions, old.transitions) and np.array_equal(back.labels, old.labels)
        write_json(which, tmp_path / "a.lts.json")
        assert (tmp_path / "a.lts.json").read_bytes() == reference_json(slow)
        write_json(back, tmp_path / "a.lts.json")
        assert (tmp_path / "a.lts.json").read_bytes() == reference_json(slow)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.lts.json", "a.lts.npz", "old.lts.npz"]


def test_witness_points_are_exact():
    system, ev = midpoint_system(LSHAPE, 2)
    lts = build_lts(system, nudge=True, events=ev)
    assert lts.witnesses[0] == tuple(tuple(format_number(parse_number(c)) for c in r) for r in lts.robots)
    for s in range(lts.num_states):
        for x, y in lts.witnesses[s]:
            p = Point(parse_number(x), parse_number(y))
            locate(p, ev.vertices)  # on the boundary, exactly
