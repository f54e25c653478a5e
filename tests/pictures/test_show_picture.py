"""The pure data layer under ``lts2smv show``: exact values on the L-shape, computed by hand.

L-shape (examples/lshape.json), clockwise from p1:
p1 (0,0), p2 (0,2), p3 (3,2) reflex, p4 (3,4), p5 (6,4), p6 (6,0).
r1 = (1,0): its window through p3 runs along y = x - 1 and ends at (5,4); pocket (3,2)(3,4)(5,4).
r2 = (6,5/2): its window through p3 runs along y = 2 + (x-3)/6 and ends at (0,3/2);
pocket (0,3/2)(0,2)(3,2). Each pocket is seen by the other robot: covered, and r1 sees r2.
"""
from __future__ import annotations

import dataclasses
import json
from fractions import Fraction as F

import pytest

from lts2smv.errors import InputError
from lts2smv.geometry.predicates import Point, signed_area2
from lts2smv.geometry.boundary import position as boundary_position
from lts2smv.lts import LTS
from lts2smv.pictures.picture import (
    CCW,
    Motion,
    Tick,
    grid_shape,
    picture,
    state_picture,
    uncovered_regions,
    visibility_polygon,
)
from lts2smv.pictures.traces import parse_trace, trace_frames
from lts2smv.system import parse_system
from repo_paths import ROOT as REPO_ROOT

ROOT = REPO_ROOT
LSHAPE = json.loads((ROOT / "examples" / "lshape.json").read_text())


def P(x, y) -> Point:
    return Point(F(x), F(y))


P1, P2, P3, P4, P5, P6 = P(0, 0), P(0, 2), P(3, 2), P(3, 4), P(6, 4), P(6, 0)
R1, R2 = P(1, 0), P(6, F(5, 2))


@pytest.fixture
def lshape():
    return parse_system(LSHAPE, "lshape.json")


def test_polygon_reflex_and_robots(lshape):
    pic = picture(lshape)
    assert pic.polygon == (P1, P2, P3, P4, P5, P6)
    assert pic.vertex_names == ("p1", "p2", "p3", "p4", "p5", "p6")
    assert pic.reflex == (2,)
    assert [(r.name, r.point, r.edge) for r in pic.robots] == [("r1", R1, 5), ("r2", R2, 4)]


def test_windows_exact(lshape):
    pic = picture(lshape)
    assert [(w.robot, w.pivot, w.start, w.end) for w in pic.windows] == [(0, 2, P3, P(5, 4)), (1, 2, P3, P(0, F(3, 2)))]


def test_visibility_polygons_exact(lshape):
    pic = picture(lshape)
    assert pic.visibility == (
        (R1, P1, P2, P3, P(5, 4), P5, P6),
        (R2, P6, P1, P(0, F(3, 2)), P3, P4, P5),
    )
    # area of the L is 18; the pockets cut off are 2 and 3/4 (clockwise: negative area)
    assert [-signed_area2(v) / 2 for v in pic.visibility] == [F(16), F(69, 4)]


def test_labels_see_graph_and_coverage(lshape):
    pic = picture(lshape)
    assert pic.see_edges == ((0, 1),)
    assert pic.uncovered == ()
    assert pic.labels == (("connectivity", True), ("covering", True), ("see_r1_r2", True))
    assert pic.title == "connectivity  covering  see_r1_r2"


def test_uncovered_pocket_is_reported(lshape):
    # r2 at (2,0) looks through p3 along y = 2x - 4, ending at (4,4); its pocket lies inside r1's.
    pic = picture(lshape, (R1, P(2, 0)))
    assert pic.windows[1].end == P(4, 4)
    assert pic.uncovered == (((3.0, 2.0), (3.0, 4.0), (4.0, 4.0)),)
    assert pic.labels == (("connectivity", True), ("covering", False), ("see_r1_r2", True))
    assert "!covering" in pic.title


def test_not_seeing_each_other(lshape):
    # r1 (1,0) to r2 (9/2,4) crosses x = 3 at y = 16/7 > 2, so just left of x = 3 it is above
    # the lower arm (y <= 2): it leaves P, and the two robots do not see each other.
    pic = picture(lshape, (R1, P(F(9, 2), 4)))
    assert pic.see_edges == ()
    assert pic.labels[0] == ("connectivity", False)
    assert pic.labels[2] == ("see_r1_r2", False)


def test_event_ticks_on_lshape(lshape):
    # I = the six vertices and the projections of p2 and p4 through p3: (6,2) and (3,0).
    pic = picture(lshape)
    assert set(pic.ticks) == {Tick(P1, 0), Tick(P2, 1), Tick(P3, 2), Tick(P4, 3), Tick(P5, 4), Tick(P(6, 2), 4), Tick(P6, 5), Tick(P(3, 0), 5)}
    positions = [boundary_position(t.point, pic.polygon) for t in pic.ticks]
    assert positions == sorted(positions)


def test_same_picture_for_either_orientation_of_the_input(lshape):
    reversed_doc = dict(LSHAPE, polygon=[LSHAPE["polygon"][0], *reversed(LSHAPE["polygon"][1:])])
    assert picture(parse_system(reversed_doc)) == picture(lshape)


def test_visibility_region_does_not_depend_on_the_start_vertex(lshape):
    doc = dict(LSHAPE, polygon=LSHAPE["polygon"][2:] + LSHAPE["polygon"][:2])
    rotated = parse_system(doc)
    assert rotated.vertices != lshape.vertices
    for r in (R1, R2):
        assert set(visibility_polygon(r, rotated.vertices)) == set(visibility_polygon(r, lshape.vertices))


def test_convex_polygon_sees_everything():
    square = parse_system({"polygon": [[0, 0], [0, 4], [4, 4], [4, 0]], "robots": [[2, 0]]})
    pic = picture(square)
    assert pic.reflex == () and pic.windows == ()
    assert pic.visibility == ((P(2, 0), P(0, 0), P(0, 4), P(4, 4), P(4, 0)),)
    assert pic.labels == (("connectivity", True), ("covering", True))


def test_uncovered_regions_of_nothing_is_the_polygon():
    square = (P(0, 0), P(0, 1), P(1, 1), P(1, 0))
    assert uncovered_regions(square, []) == (((0.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0)),)


def test_picture_is_immutable(lshape):
    pic = picture(lshape)
    with pytest.raises(dataclasses.FrozenInstanceError):
        pic.title = "x"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        pic.robots[0].point = P(0, 0)  # type: ignore[misc]


def _lts(polygon=(("0", "0"), ("0", "2"), ("3", "2"), ("3", "4"), ("6", "4"), ("6", "0"))) -> LTS:
    return LTS(
        polygon=polygon,
        robots=(("1", "0"), ("6", "5/2")),
        names=("a", "b"),
        policy="free",
        actions=("move_a_cw", "move_a_ccw", "move_b_cw", "move_b_ccw"),
        propositions=("connectivity", "covering", "see_a_b"),
        sequences=(("s0",), ("s1",)),
        labels=[[1, 1, 1], [0, 1, 0]],
        robot_edges=[[5, 4], [5, 3]],
        robot_intervals=[[0, 0], [0, 0]],
        witnesses=((("1", "0"), ("6", "5/2")), (("1", "0"), ("9/2", "4"))),
        initial=0,
        transitions=[[0, 2, 1]],
    )


def test_state_picture_uses_the_witness_and_the_lts_names(lshape):
    pic = state_picture(lshape, _lts(), 1, "l.json")
    assert [(r.name, r.point) for r in pic.robots] == [("a", R1), ("b", P(F(9, 2), 4))]
    assert pic.title == "state 1\n!connectivity  covering  !see_a_b"
    assert state_picture(lshape, _lts(), 0, "l.json").title.startswith("state 0 (initial)\n")


def test_state_picture_unknown_state(lshape):
    with pytest.raises(InputError, match=r"^l\.json: unknown state 2; states are 0\.\.1$"):
        state_picture(lshape, _lts(), 2, "l.json")
    with pytest.raises(InputError, match="unknown state -1"):
        state_picture(lshape, _lts(), -1, "l.json")


def test_state_picture_of_another_system(lshape):
    other = _lts(polygon=(("0", "0"), ("0", "2"), ("3", "2"), ("3", "4"), ("7", "4"), ("7", "0")))
    with pytest.raises(InputError, match=r"^l\.json was made for another system"):
        state_picture(lshape, other, 0, "l.json")


def trace_doc(polygon=None, first_action=None) -> dict:
    steps = [
        {"state": 0, "action": first_action, "robots": [["1", "0"], ["6", "5/2"]], "labels": ["connectivity", "covering", "see_r1_r2"]},
        {"state": 4, "action": "move_r2_ccw", "robots": [["1", "0"], ["9/2", "4"]], "labels": ["covering"]},
        {"state": 7, "action": "move_r1_ccw", "robots": [["5", "0"], ["9/2", "4"]], "labels": ["connectivity", "covering", "see_r1_r2"]},
    ]
    return {
        "system": {"polygon": polygon or LSHAPE["polygon"], "robots": LSHAPE["robots"], "names": ["r1", "r2"], "policy": "free"},
        "property": "F (covering & !connectivity)",
        "steps": steps,
    }


def test_trace_frames_highlight_the_mover(lshape):
    trace = parse_trace(trace_doc(), "t.json", lshape)
    frames = trace_frames(lshape, trace)
    assert [f.motion for f in frames] == [None, Motion(1, CCW, P4), Motion(0, CCW, P6)]
    assert frames[1].title == "step 1 (state 4): move_r2_ccw\n!connectivity  covering  !see_r1_r2"
    assert frames[0].title.startswith("step 0 (state 0)\n")


def test_trace_direction_from_positions_when_the_action_does_not_say(lshape):
    doc = trace_doc()
    for step in doc["steps"][1:]:
        step["action"] = "step"
    frames = trace_frames(lshape, parse_trace(doc, "t.json", lshape))
    assert [f.motion for f in frames] == [None, Motion(1, CCW, P4), Motion(0, CCW, P6)]


def test_trace_from_another_system(lshape):
    doc = trace_doc(polygon=[[0, 0], [7, 0], [7, 4], [3, 4], [3, 2], [0, 2]])
    with pytest.raises(InputError, match=r"^t\.json was made for another system"):
        parse_trace(doc, "t.json", lshape)


def test_trace_with_a_robot_off_the_boundary(lshape):
    doc = trace_doc()
    doc["steps"][1]["robots"][0] = ["1", "1"]
    with pytest.raises(InputError, match=r"^t\.json: steps\[1\]: robot 1 at \(1, 1\) is not on the boundary"):
        parse_trace(doc, "t.json", lshape)


def test_not_a_trace(lshape):
    with pytest.raises(InputError, match=r"^t\.json: not a trace file"):
        parse_trace({"foo": 1}, "t.json", lshape)
    with pytest.raises(InputError, match=r"^t\.json: the trace has no steps$"):
        parse_trace({"steps": []}, "t.json", lshape)


def checker_doc(system: bool = False) -> dict:
    """The shape ``lts2smv check --trace-out`` writes: several traces, names at the top."""
    one = trace_doc()
    first = {"property": "G connectivity", "kind": "LTLSPEC", "backend": "nusmv", "holds": False, "loop_start": 1, "steps": one["steps"]}
    second = dict(first, property="G see_r1_r2", loop_start=None, steps=one["steps"][:2])
    doc = {"schema": "lts2smv-trace/1", "robots": ["r1", "r2"], "traces": [first, second]}
    if system:
        doc["system"] = one["system"]
    return doc


def test_checker_trace_file(lshape):
    trace = parse_trace(checker_doc(), "t.json", lshape)
    assert (trace.property, trace.loop, len(trace.steps), trace.names) == ("G connectivity", 1, 3, ("r1", "r2"))
    assert trace.heading == "counterexample to ltlspec: G connectivity   (lasso: the last step equals step 1)"
    second = parse_trace(checker_doc(), "t.json", lshape, index=1)
    assert (second.property, second.loop, len(second.steps)) == ("G see_r1_r2", None, 2)
    with pytest.raises(InputError, match=r"^t\.json: no trace 2; the file holds traces 0\.\.1$"):
        parse_trace(checker_doc(), "t.json", lshape, index=2)
    with pytest.raises(InputError, match="holds no counterexample"):
        parse_trace(dict(checker_doc(), traces=[]), "t.json", lshape)


def test_checker_trace_file_of_another_system(lshape):
    doc = checker_doc(system=True)
    doc["system"]["polygon"] = [[0, 0], [7, 0], [7, 4], [3, 4], [3, 2], [0, 2]]
    with pytest.raises(InputError, match=r"^t\.json was made for another system \(its polygon differs"):
        parse_trace(doc, "t.json", lshape)
    # without a "system" record, robots off this polygon's boundary give the same verdict
    doc = checker_doc()
    doc["traces"][0]["steps"][1]["robots"][1] = ["7", "4"]
    with pytest.raises(InputError, match=r"^t\.json was made for another system \(steps\[1\] robot 2 at \(7, 4\) is off"):
        parse_trace(doc, "t.json", lshape)


def test_grid_shape():
    assert [grid_shape(n) for n in (1, 3, 4, 5, 9)] == [(1, 1), (1, 3), (1, 4), (2, 4), (3, 4)]


POLYGONS = {
    "comb": [[0, 0], [5, 0], [5, 4], [4, 4], [4, 1], [3, 1], [3, 4], [2, 4], [2, 1], [1, 1], [1, 4], [0, 4]],
    "collinear": [[0, 0], [2, 0], [4, 0], [4, 2], [4, 4], [2, 4], [2, 2], [0, 2]],
    "spiral": [[0, 0], [10, 0], [10, 10], [2, 10], [2, 4], [6, 4], [6, 6], [4, 6], [4, 8], [8, 8], [8, 2], [0, 2]],
    "zigzag": [[0, 0], [4, 1], [8, 0], [7, 4], [8, 8], [4, 7], [0, 8], [1, 4]],
}


@pytest.mark.parametrize("name", sorted(POLYGONS))
def test_visibility_polygon_agrees_with_sees(name):
    """Independent check: q lies in the exact visibility polygon of p iff geometry.sees(p, q)."""
    from lts2smv.geometry.predicates import Location, locate, sees

    vertices = parse_system({"polygon": POLYGONS[name], "robots": [POLYGONS[name][0]]}).vertices
    xs, ys = [int(v.x) for v in vertices], [int(v.y) for v in vertices]
    grid = [Point(i + F(1, 2) + F(1, 97), j + F(1, 2) - F(1, 89)) for i in range(min(xs), max(xs)) for j in range(min(ys), max(ys))]
    grid += [Point(F(i), F(j)) for i in range(min(xs), max(xs) + 1) for j in range(min(ys), max(ys) + 1)]  # grazing lines
    inside = [q for q in grid if locate(q, vertices) != Location.EXTERIOR]
    n = len(vertices)
    for e in range(n):
        a, b = vertices[e], vertices[(e + 1) % n]
        for t in (F(0), F(2, 5)):
            p = Point(a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t)
            vis = visibility_polygon(p, vertices)
            for q in inside:
                assert sees(p, q, vertices) == (locate(q, vis) != Location.EXTERIOR), (p, q)


def test_picture_labels_agree_with_the_built_lts(lshape):
    """The picture's own labels (geometry.sees, shapely covering) for every state's witness
    equal the labels the builder gives the state: two independent computations."""
    from lts2smv.abstraction.build import build_lts

    lts = build_lts(lshape)
    assert lts.num_states > 10
    for s in range(lts.num_states):
        pic = state_picture(lshape, lts, s, "lshape LTS")
        assert set(pic.true_labels) == set(lts.state_labels(s)) - {"deadlock"}, s


def test_picture_covering_is_exact_where_the_uncovered_area_is_a_sliver():
    """Lemma 1 example: just above the point where the three windows turn concurrent (r2 = (14, 44/21)) the
    uncovered triangle is far below any area tolerance; the picture's label still says !covering,
    as the builder's own exact labels do, and past the flip (r2 lower) it says covering."""
    from lts2smv.abstraction.build import initial_configuration
    from lts2smv.abstraction.events import compute_events
    from lts2smv.abstraction.labels import configuration_labels as builder_labels

    data = json.loads((ROOT / "examples" / "lemma1_counterexample.json").read_text())
    tiny = F(1, 10**7)
    for y, covering in ((F(44, 21) + tiny, False), (F(44, 21) - tiny, True)):
        data["robots"][1] = [14, str(y)]
        system = parse_system(data, "lemma1")
        pic = picture(system)
        assert dict(pic.labels)["covering"] is covering
        ev = compute_events(system)
        assert builder_labels(ev, *initial_configuration(system, ev)).covering is covering
        # the float union sees no uncovered piece above its sliver tolerance either way
        assert uncovered_regions(system.vertices, pic.visibility) == ()
