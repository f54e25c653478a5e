"""validate: the independent geometry (hand-computed cases) and the checker catching broken LTSs."""
from __future__ import annotations

import json
from fractions import Fraction as F

import numpy as np
import pytest
from typer.testing import CliRunner

from lts2smv.cli import app
from lts2smv.geometry.predicates import Point, sees
from lts2smv.lts_writers import write_json
from lts2smv.system import load_system, parse_system
from lts2smv.validating.sampling import validate
from lts2smv.validating.geometry import Boundary, NonGeneric

from repo_paths import ROOT as REPO_ROOT
from validate_helpers import convex_lts, replace

QUAD = [("0", "0"), ("0", "4"), ("5", "3"), ("4", "0")]  # clockwise
LSHAPE = str(REPO_ROOT / "examples/lshape.json")


def P(x, y) -> Point:
    return Point(F(x), F(y))


@pytest.fixture(scope="module")
def lshape():
    s = load_system(LSHAPE)
    return s, Boundary.of(s.vertices)


# --- the geometry, by hand ------------------------------------------------------------------
def test_lshape_fixed_points_by_hand(lshape):
    _, g = lshape
    # p1=(0,0) p2=(0,2) p3=(3,2) reflex p4=(3,4) p5=(6,4) p6=(6,0)
    assert g.reflex == (2,)
    assert sorted(g.fixed.items()) == [
        ((0, 0), "p1=p5>p3"), ((1, 0), "p2"), ((2, 0), "p3"), ((3, 0), "p4"),
        ((4, 0), "p5=p1>p3"), ((4, F(1, 2)), "p2>p3"), ((5, 0), "p6"), ((5, F(1, 2)), "p4>p3"),
    ]


def test_lshape_sequence_and_labels_by_hand(lshape):
    s, g = lshape
    obs = g.observe([g.spot_of(r) for r in s.robots], s.names)
    # r1=(1,0) projects through p3 to (5,4); r2=(6,5/2) projects to (0,3/2)
    assert obs.sequence == ("p1=p5>p3", "r2>p3", "p2", "p3", "p4", "r1>p3", "p5=p1>p3", "r2", "p2>p3", "p6", "p4>p3", "r1")
    assert obs.labels == {"see_r1_r2": True, "connectivity": True, "covering": True}


def test_lshape_uncovered_corner(lshape):
    s, g = lshape
    spots = [g.spot_of(P(1, 0)), g.spot_of(P(0, 1))]
    obs = g.observe(spots, s.names)
    assert obs.labels["covering"] is False
    x = g.uncovered_point(spots, [g.point(t) for t in spots], g.chords(spots))
    # cross-check with the kernel's own visibility: nobody sees the witness point
    assert x is not None and not any(sees(g.point(t), x, s.vertices) for t in spots)


def test_structural_projection_is_dropped(lshape):
    s, g = lshape
    # r1 on edge p2-p3, which ends at reflex p3: its projection is p2's, (6,2)
    obs = g.observe([g.spot_of(P(1, 2)), g.spot_of(P(4, 4))], s.names)
    assert "r1>p3" not in obs.sequence and "p2>p3" in obs.sequence
    assert obs.labels["covering"] is True


@pytest.mark.parametrize("robots", [[(3, 0), (5, 4)], [(1, 0), (5, 4)], [(0, 2), (5, 4)], [(1, 0), (1, 0)]])
def test_non_generic_configurations_raise(lshape, robots):
    s, g = lshape
    with pytest.raises(NonGeneric):
        g.observe([g.spot_of(P(*r)) for r in robots], s.names)


def test_blocked_robots_do_not_see_each_other(lshape):
    s, g = lshape
    obs = g.observe([g.spot_of(P(0, 1)), g.spot_of(P(4, 4))], s.names)
    assert obs.labels["see_r1_r2"] is False and obs.labels["connectivity"] is False


def test_covering_witness_agrees_with_kernel_visibility():
    """Random configurations of the pinwheel: every uncovered verdict has a witness nobody sees."""
    import random

    s = load_system(REPO_ROOT / "examples/lemma1_counterexample.json")
    g = Boundary.of(s.vertices)
    rng = random.Random(7)
    verdicts = set()
    for _ in range(60):
        spots = [(rng.randrange(g.n), F(rng.randrange(1, 997), 997)) for _ in range(3)]
        try:
            obs = g.observe(spots, s.names)
        except NonGeneric:
            continue
        pts = [g.point(t) for t in spots]
        x = g.uncovered_point(spots, pts, g.chords(spots))
        assert (x is None) == obs.labels["covering"]
        if x is not None:
            assert not any(sees(p, x, s.vertices) for p in pts)
        for a in range(3):
            for b in range(a + 1, 3):
                assert obs.labels[f"see_r{a + 1}_r{b + 1}"] == sees(pts[a], pts[b], s.vertices)
        verdicts.add(obs.labels["covering"])
    assert verdicts == {True, False}


def test_window_along_the_boundary_bounds_only_its_interior_piece():
    """fig1b: r1's window through p8 = (3,2) runs down its own edge line x = 3 to p11 = (3,1),
    then along the edge (3,1)-(3,0). Only the chord piece (3,2)-(3,1) bounds r1's pocket, the
    right corridor [3,4] x [1,2], which r2 (in the top corridor, on its wall x = 2) cannot see
    either: P is uncovered. (The old face test took the midpoint of the whole window, p11,
    found it on the boundary and skipped the window.)"""
    vertices = [P(x, y) for x, y in json.load(open(REPO_ROOT / "benchmarks/polygons/fig1b.json"))["polygon"]]
    g = Boundary.of(vertices)  # already clockwise: p1..p12 as listed
    assert g.vertices == tuple(vertices)
    r1, r2 = P(3, F(8127416432, 2147483647)), P(2, F(9147401088, 2147483647))
    spots = [g.spot_of(r1), g.spot_of(r2)]
    assert spots[0][0] == 6 and spots[1][0] == 4  # r1 on p7->p8, r2 on p5->p6
    by_hand = P(F(7, 2), F(3, 2))
    assert not sees(r1, by_hand, vertices) and not sees(r2, by_hand, vertices)
    chords = g.chords(spots)
    assert any(c.robot == 0 and c.a == P(3, 2) and c.b == P(3, 0) for c in chords)
    obs = g.observe(spots, ["r1", "r2"])
    assert obs.labels == {"see_r1_r2": False, "connectivity": False, "covering": False}
    x = g.uncovered_point(spots, [r1, r2], chords)
    assert x is not None and 3 < x.x < 4 and 1 < x.y < 2  # in the corridor
    assert not sees(r1, x, vertices) and not sees(r2, x, vertices)


# --- the checker on hand-made LTSs ------------------------------------------------------------
@pytest.fixture(scope="module")
def quad():
    return convex_lts(QUAD, ("r1", "r2"))


def test_correct_lts_has_no_violation(quad):
    report = validate(quad, samples=400, steps=1500, seed=3, workers=1)
    assert report.violations == 0
    assert report.states_hit == quad.num_states == 20
    assert report.events > 50


def test_report_is_deterministic_across_workers(quad):
    one = validate(quad, samples=300, steps=300, seed=5, workers=1).to_dict()
    two = validate(quad, samples=300, steps=300, seed=5, workers=2).to_dict()
    for d in (one, two):
        d.pop("seconds"), d.pop("workers")
    assert one == two


def test_batched_samples_check_the_same_things(quad):
    """--batch draws other configurations (one robot moves within a batch) but checks them alike."""
    good = validate(quad, samples=400, steps=0, seed=3, workers=1, batch=8)
    assert good.violations == 0 and good.samples == 400 and good.states_hit == quad.num_states
    one = validate(quad, samples=300, steps=0, seed=5, workers=1, batch=8).to_dict()
    two = validate(quad, samples=300, steps=0, seed=5, workers=2, batch=8).to_dict()
    for d in (one, two):
        d.pop("seconds"), d.pop("workers")
    assert one == two
    labels = np.array(quad.labels)
    labels[4, quad.propositions.index("covering")] = False
    bad = validate(replace(quad, labels=labels), samples=400, steps=0, seed=3, workers=1, batch=8)
    assert bad.counts["label"] >= 1 and bad.witnesses["label"][0]["state"] == 4


def test_dropped_transition_is_caught(quad):
    t = quad.transitions
    keep = np.ones(len(t), dtype=bool)
    keep[7] = False
    broken = replace(quad, transitions=t[keep])
    report = validate(broken, samples=50, steps=3000, seed=3, workers=1)
    assert report.counts["missing_transition"] >= 1
    src, act, dst = (int(v) for v in t[7])
    found = [w for w in report.witnesses["missing_transition"] if (w["source"], w["target"]) == (src, dst)]
    assert found and found[0]["action"] == quad.actions[act]


def test_flipped_label_is_caught(quad):
    labels = np.array(quad.labels)
    labels[4, quad.propositions.index("covering")] = False
    report = validate(replace(quad, labels=labels), samples=400, steps=0, seed=3, workers=1)
    assert report.counts["label"] >= 1
    w = report.witnesses["label"][0]
    assert w["state"] == 4 and w["labels"] == {"covering": {"lts": False, "geometry": True}}


def test_missing_state_is_caught(quad):
    seqs = list(quad.sequences)
    seqs[2] = tuple(reversed(seqs[2]))
    report = validate(replace(quad, sequences=tuple(seqs)), samples=400, steps=0, seed=3, workers=1)
    assert report.counts["unknown_state"] >= 1


# --- the command ---------------------------------------------------------------------------
def test_cli_exit_codes_and_witness_files(quad, tmp_path):
    good = tmp_path / "good.json"
    write_json(quad, good)
    runner = CliRunner()
    res = runner.invoke(app, ["validate", str(good), "--samples", "100", "--steps", "100", "--json", "-j", "1"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["violations"] == 0
    labels = np.array(quad.labels)
    labels[:, quad.propositions.index("see_r1_r2")] = False
    bad = tmp_path / "bad.json"
    write_json(replace(quad, labels=labels), bad)
    out = tmp_path / "wit"
    res = runner.invoke(app, ["validate", str(bad), "--samples", "50", "--steps", "0", "-j", "1", "--witness-dir", str(out)])
    assert res.exit_code == 1
    assert "violations: " in res.stdout and "label" in res.stdout
    files = sorted(out.glob("*.json"))
    assert files
    system = parse_system(json.loads(files[0].read_text()), str(files[0]))
    assert len(system.robots) == 2
    res = runner.invoke(app, ["validate", str(tmp_path / "missing.json")])
    assert res.exit_code == 2 and res.stderr.startswith("error: ") and len(res.stderr.strip().splitlines()) == 1


# --- Lemma 1 counterexample ------------------------------------------------------------------
def test_lemma1_counterexample_same_sequence_different_covering():
    """examples/lemma1_counterexample.json: moving r2 from (14,13/4) to (14,2) keeps the sequence
    but makes P covered; the three windows r1>p3, r2>p6, r3>p9 are concurrent at r2=(14,44/21)."""
    s = load_system(REPO_ROOT / "examples/lemma1_counterexample.json")
    g = Boundary.of(s.vertices)
    r1, r3 = s.robots[0], s.robots[2]
    assert s.robots[1] == P(14, F(13, 4))

    def at(y):
        spots = [g.spot_of(r1), g.spot_of(P(14, y)), g.spot_of(r3)]
        return spots, g.observe(spots, s.names)

    spots_a, a = at(F(13, 4))
    spots_b, b = at(F(2))
    assert a.sequence == b.sequence
    assert a.labels["covering"] is False and b.labels["covering"] is True
    assert {k: v for k, v in a.labels.items() if k != "covering"} == {k: v for k, v in b.labels.items() if k != "covering"}
    # no event on the way (exact intermediate positions), and the flip is at the concurrency
    for i in range(1, 60):
        y = 2 + F(5, 4) * F(i, 60)
        _, mid = at(y)
        assert mid.sequence == a.sequence
        assert mid.labels["covering"] is (y < F(44, 21))
    # the uncovered witness is seen by nobody, by the kernel's own predicate too
    pts = [g.point(t) for t in spots_a]
    x = g.uncovered_point(spots_a, pts, g.chords(spots_a))
    assert x is not None and not any(sees(p, x, s.vertices) for p in pts)
    # concurrency: the supporting lines of the three windows meet at (29/5, 6) when r2 = (14, 44/21)
    from lts2smv.geometry.predicates import orient
    apex = P(F(29, 5), 6)
    assert orient(r1, P(4, 0), apex) == 0 and orient(r3, P(6, 10), apex) == 0
    assert orient(P(14, F(44, 21)), P(10, 4), apex) == 0


def test_unrefined_lemma1_state_is_caught():
    """A state space that labels the counterexample's state by its first configuration is wrong:
    validate finds the covered configuration (given as the state's witness) with the other label."""
    from lts2smv.lts import LTS

    s = load_system(REPO_ROOT / "examples/lemma1_counterexample.json")
    g = Boundary.of(s.vertices)
    spots = [g.spot_of(p) for p in s.robots]
    a = g.observe(spots, s.names)
    props = ("connectivity", "covering", "see_r1_r2", "see_r1_r3", "see_r2_r3", "deadlock")
    row = [a.labels.get(p, False) for p in props]
    covered = (("14/5", "-4"), ("14", "2"), ("31/5", "14"))
    polygon = tuple((str(v.x), str(v.y)) for v in s.vertices)
    lts = LTS(polygon=polygon, robots=covered, names=s.names, policy="free", actions=(),
              propositions=props, sequences=(a.sequence,), labels=np.array([row]), robot_edges=np.zeros((1, 3)),
              robot_intervals=np.zeros((1, 3)), witnesses=(covered,), initial=0, transitions=np.zeros((0, 3)))
    report = validate(lts, samples=0, steps=0, witness_states=1, workers=1)
    assert report.counts["label"] == 1
    assert report.witnesses["label"][0]["labels"] == {"covering": {"lts": False, "geometry": True}}


def test_state_witnesses_are_checked(quad):
    wrong = tuple((("1", "0"), ("1/2", "0")) for _ in quad.sequences)  # both robots on edge p4-p1
    report = validate(replace(quad, witnesses=wrong), samples=0, steps=0, witness_states=quad.num_states, workers=1)
    assert report.counts["witness_sequence"] == quad.num_states - 1


from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 5), st.integers(1, 96)), min_size=2, max_size=3, unique=True))
def test_permuting_robots_permutes_nothing_else(positions):
    """Swapping which robot stands where (with its name) changes neither sequence nor labels."""
    s = load_system(LSHAPE)
    g = Boundary.of(s.vertices)
    spots = [(e, F(t, 97)) for e, t in positions]
    names = tuple(f"r{i + 1}" for i in range(len(spots)))
    try:
        a = g.observe(spots, names)
    except NonGeneric:
        with pytest.raises(NonGeneric):
            g.observe(spots[::-1], names[::-1])
        return
    b = g.observe(spots[::-1], names[::-1])
    assert a.sequence == b.sequence
    norm = lambda labels: {("see",) + tuple(sorted(k[4:].split("_"))) if k.startswith("see_") else k: v for k, v in labels.items()}
    assert norm(a.labels) == norm(b.labels)


def test_robot_names_with_underscores():
    """see_<ri>_<rj> is matched as a whole name: robots a_b and c_d validate cleanly, and a flipped
    see_a_b_c_d label is caught as a label violation."""
    from lts2smv.abstraction.build import build_lts

    data = json.loads((REPO_ROOT / "examples/lshape.json").read_text())
    data["names"] = ["a_b", "c_d"]
    lts = build_lts(parse_system(data, "lshape"))
    assert "see_a_b_c_d" in lts.propositions
    assert validate(lts, samples=300, steps=100, workers=1).violations == 0
    labels = lts.labels.copy()
    col = lts.propositions.index("see_a_b_c_d")
    labels[:, col] = ~labels[:, col]
    report = validate(replace(lts, labels=labels), samples=300, steps=0, workers=1)
    assert report.counts["label"] > 0
    assert set(report.witnesses["label"][0]["labels"]) == {"see_a_b_c_d"}
