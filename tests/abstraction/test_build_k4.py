"""Four robots in ``build``: states equal ``count``, moves equal direct walks, labels equal the
direct geometry of ``configuration_labels`` (``covered``: every choice of pockets, Helly)."""
from __future__ import annotations

import pytest

from lts2smv.abstraction.build import build_lts
from lts2smv.abstraction.count import count_states
from lts2smv.geometry.boundary import locate
from lts2smv.abstraction.labels import StateLabeler, configuration_labels
from lts2smv.abstraction.statespace import Walker
from lts2smv.errors import InputError
from lts2smv.geometry.exact import parse_number
from lts2smv.geometry.predicates import Point
from lts2smv.system import parse_system
from spread_systems import spread_system

LSHAPE = [[0, 0], [6, 0], [6, 4], [3, 4], [3, 2], [0, 2]]
SPIKE = [[0, 0], [8, 0], [8, 6], [5, 6], [4, 2], [3, 6], [0, 6]]


def params_of(lts, ev, s):
    intervals, params = [], []
    for x, y in lts.witnesses[s]:
        e, t = locate(Point(parse_number(x), parse_number(y)), ev.vertices)
        intervals.append(ev.interval_of((e, t)))
        params.append(t)
    return intervals, params


@pytest.mark.parametrize("polygon", [LSHAPE])
def test_four_robot_build_has_counts_states_and_direct_moves(polygon):
    system, ev = spread_system(polygon, 4)
    lts = build_lts(system, nudge=True, events=ev)
    assert lts.num_states == count_states(ev, 4)
    assert lts.actions[:8] == tuple(f"r{i}_{d}" for i in range(1, 5) for d in ("cw", "ccw"))
    # every state moves every robot both ways, and the moves are those of walking each robot
    direct = Walker(ev, 4).run(movers=[0, 1, 2, 3])
    rows = direct.transitions()
    by_key = {key: s for s, key in enumerate(direct.keys)}
    walker = Walker(ev, 4)
    ids = [by_key[walker.key_of(*params_of(lts, ev, s))] for s in range(lts.num_states)]
    assert sorted(ids) == list(range(len(direct.keys)))
    mine = {(ids[s], a, ids[d]) for s, a, d in lts.transitions.tolist()}
    assert mine == set(map(tuple, rows.tolist()))


@pytest.mark.parametrize("polygon", [LSHAPE])
def test_four_robot_labels_equal_direct_geometry(polygon):
    system, ev = spread_system(polygon, 4)
    lts = build_lts(system, nudge=True, events=ev)
    props = lts.propositions
    seen = set()
    for s in range(lts.num_states):
        intervals, params = params_of(lts, ev, s)
        ref = configuration_labels(ev, intervals, params)
        got = dict(zip(props, lts.labels[s].tolist()))
        assert got["covering"] == ref.covering, s
        assert got["connectivity"] == ref.connectivity, s
        for (i, j), v in ref.see.items():
            assert got[f"see_{lts.names[i]}_{lts.names[j]}"] == v, s
        seen.add((ref.covering, ref.connectivity))
    assert len(seen) >= 3  # the polygon exercises covered and uncovered, connected and not


def test_general_covering_agrees_with_the_three_robot_rule():
    """The k >= 4 search, run on three robots, decides covering as the k = 3 code does."""
    system, ev = spread_system(SPIKE, 3)
    space = Walker(ev, 3).run()
    labeler = StateLabeler(ev, 3)
    differ = 0
    for key, params in zip(space.keys, space.witness):
        lab = labeler.labels(key[:3], params, key[3:])
        meets = {}
        for n, (i, j) in enumerate(labeler.slots):
            meets[(i, j)] = labeler._pair(key[i], key[j], key[3 + n], params[i], params[j])[1]
        general = labeler._covering_many(key[:3], params, meets)
        differ += general[0] != lab.covering or bool(general[1]) != bool(lab.unsure)
    assert differ == 0
    assert len(space.keys) > 100


def test_five_robots_are_refused():
    robots = [["1", "0"], ["5", "0"], ["6", "1"], ["4", "4"], ["0", "1"]]
    system = parse_system({"polygon": LSHAPE, "robots": robots}, "five.json")
    with pytest.raises(InputError, match="five.json: 5 robots; the exact LTS builder handles 1 to 4 robots"):
        build_lts(system, nudge=True)


@pytest.mark.slow
def test_fig1b_four_robots_has_the_papers_count():
    """Polygon (b) of Table 1 with four robots: 709,104 states (the paper's table and ``count``)."""
    import json

    from repo_paths import ROOT

    polygon = json.loads((ROOT / "benchmarks" / "polygons" / "fig1b.json").read_text())["polygon"]
    system, ev = spread_system(polygon, 4)
    lts = build_lts(system, nudge=True, events=ev)
    assert lts.num_states == count_states(ev, 4) == 709_104
