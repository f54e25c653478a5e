"""Refined states: the Lemma 1 counterexample builds, its two configurations land in different
refined states with the right covering, and the refined LTS passes validate's independent checks."""
from __future__ import annotations

from fractions import Fraction as F

import pytest
from hypothesis import given, settings, strategies as st
from typer.testing import CliRunner

from lts2smv.abstraction.build import build_lts
from lts2smv.abstraction.events import compute_events
from lts2smv.geometry.boundary import locate as boundary_pos
from lts2smv.abstraction.labels import configuration_labels
from lts2smv.abstraction.refined import concurrency_root
from lts2smv.abstraction.sequence import configuration_sequence
from lts2smv.cli import app
from lts2smv.geometry.exact import parse_number
from lts2smv.geometry.predicates import Point
from lts2smv.lts import read_lts
from lts2smv.system import load_system, parse_system
from lts2smv.validating import certificates as vc
from lts2smv.validating.refined import split_sequence, windows_of
from lts2smv.validating.sampling import Context, validate

from repo_paths import EXAMPLES

LEMMA1 = EXAMPLES / "lemma1_counterexample.json"


@pytest.fixture(scope="module")
def lemma(tmp_path_factory):
    """The refined LTS of the counterexample, built once through the CLI with certificates."""
    out = tmp_path_factory.mktemp("lemma") / "lemma.json"
    result = CliRunner().invoke(app, ["build", str(LEMMA1), "-o", str(out), "--witnesses"])
    assert result.exit_code == 0, result.output
    return read_lts(out)


def spots_of(ctx: Context, robots):
    return [ctx.geo.spot_of(Point(parse_number(x), parse_number(y))) for x, y in robots]


def test_both_lemma1_configurations_land_in_different_refined_states(lemma):
    ctx = Context.of(lemma)
    a = ("14/5", "-4"), ("14", "13/4"), ("31/5", "14")  # the file: the triangle is unseen
    b = ("14/5", "-4"), ("14", "2"), ("31/5", "14")  # r2 below the concurrency at 44/21: covered
    obs_a, obs_b = (ctx.observe(spots_of(ctx, c)) for c in (a, b))
    plain_a, triples_a = split_sequence(obs_a.sequence)
    plain_b, triples_b = split_sequence(obs_b.sequence)
    assert plain_a == plain_b and triples_a == triples_b == (windows_of("[r1>p9 r2>p6 r3>p3: +]"),)
    assert obs_a.sequence[-1] == "[r1>p9 r2>p6 r3>p3: +]" and obs_b.sequence[-1] == "[r1>p9 r2>p6 r3>p3: -]"
    sa, sb = ctx.states[obs_a.sequence], ctx.states[obs_b.sequence]
    assert sa == lemma.initial == 0 and sb != sa
    cov = lemma.propositions.index("covering")
    assert not lemma.labels[sa, cov] and lemma.labels[sb, cov]
    assert obs_a.labels["covering"] is False and obs_b.labels["covering"] is True  # independent geometry


def test_concurrency_root_is_the_hand_computed_point():
    # r1 and r3 fixed as in the file; the windows r1>p3 and r3>p9 meet at (29/5, 6), and r2's
    # window through p6 = (10, 4) passes there when r2 = (14, 44/21) (docs/validate.md).
    system = load_system(LEMMA1)
    ev = compute_events(system)
    pos = [boundary_pos(p, system.vertices) for p in system.robots]
    base = [(ev.interval_of(p), p[1]) for p in pos]
    e2, t2 = boundary_pos(Point(F(14), F(44, 21)), system.vertices)
    assert e2 == pos[1][0]
    trio = []
    for r, pivot in ((0, 8), (1, 5), (2, 2)):  # r1>p9, r2>p6, r3>p3 in the internal numbering
        pockets = ev.pockets[base[r][0]]
        trio.append(next(i for i, pk in enumerate(pockets) if pk.pivot == pivot))
    assert concurrency_root(ev, base, 1, base[1][0], tuple(trio)) == t2


def test_every_refined_witness_has_its_labels(lemma):
    """Each token state's witness has the state's plain sequence and, by the builder's exact labels, its labels."""
    system = load_system(LEMMA1)
    ev = compute_events(system)
    cov = lemma.propositions.index("covering")
    checked = 0
    for s, seq in enumerate(lemma.sequences):
        if not seq[-1].startswith("["):
            continue
        pos = [boundary_pos(Point(parse_number(x), parse_number(y)), system.vertices) for x, y in lemma.witnesses[s]]
        intervals, params = [ev.interval_of(p) for p in pos], [p[1] for p in pos]
        assert configuration_sequence(ev, system.names, intervals, params) == split_sequence(seq)[0]
        lab = configuration_labels(ev, intervals, params)
        assert lab.covering == bool(lemma.labels[s, cov])
        assert lab.covering == all(tok.endswith(": -]") for tok in seq if tok.startswith("["))
        checked += 1
    assert checked > 100


@pytest.mark.slow
def test_refined_lts_passes_validate(lemma):
    report = validate(lemma, samples=1000, steps=1000, seed=3, workers=2, witness_states=1000)
    assert report.violations == 0, report.counts


@pytest.mark.slow
def test_refined_transitions_have_confirmed_certificates(lemma):
    job = vc._Job(ctx=Context.of(lemma), rows=[tuple(map(int, r)) for r in lemma.transitions],
                  certificates=lemma.certificates, actions=lemma.actions, sequences=[tuple(q) for q in lemma.sequences])
    tokens = {s for s, q in enumerate(lemma.sequences) if q[-1].startswith("[")}
    rows = [i for i, (s, a, d) in enumerate(job.rows) if s in tokens or d in tokens]
    within = [i for i in rows if split_sequence(lemma.sequences[job.rows[i][0]])[0] == split_sequence(lemma.sequences[job.rows[i][2]])[0]]
    assert within  # moves that only cross a concurrency exist and are transitions
    for i in within + rows[:300]:
        assert vc.check_one(job, i) is None, (i, job.rows[i])


POLYGONS = [
    [[0, 0], [6, 0], [6, 4], [3, 4], [3, 2], [0, 2]],
    [[0, 0], [5, 0], [5, 3], [4, 3], [4, 1], [3, 1], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]],
    [[0, 10], [-2, 3], [-10, 3], [-4, -1], [-6, -8], [0, -4], [6, -8], [4, -1], [10, 3], [2, 3]],
]


@settings(max_examples=4)
@given(st.integers(0, len(POLYGONS) - 1), st.lists(st.tuples(st.integers(0, 11), st.integers(1, 6)), min_size=3, max_size=3, unique_by=lambda x: x[0]))
def test_random_three_robot_systems_build_and_validate(which, picks):
    polygon = POLYGONS[which]
    n = len(polygon)
    robots = []
    for e, num in picks:
        a, b = polygon[e % n], polygon[(e + 1) % n]
        t = F(num, 7)
        robots.append([str(a[0] + (b[0] - a[0]) * t), str(a[1] + (b[1] - a[1]) * t)])
    if len({tuple(r) for r in robots}) < 3:
        return
    lts = build_lts(parse_system({"polygon": polygon, "robots": robots}, "random"), nudge=True)
    report = validate(lts, samples=300, steps=300, seed=1, workers=1, witness_states=200)
    assert report.violations == 0, report.counts


def test_crossing_order_is_the_concurrency_determinant():
    """t_ab - t_ac = D(a, b, c) / (cross(r, s_b) cross(r, s_c)) (docs/refinement.md), on random rationals."""
    import random

    from lts2smv.abstraction.labels import _det3

    rng = random.Random(7)
    cr = lambda a, b: a[0] * b[1] - a[1] * b[0]
    line = lambda o, d: (d[1], -d[0], d[0] * o[1] - d[1] * o[0])  # as labels._window_line
    for _ in range(300):
        p, r, qb, sb, qc, sc = [(F(rng.randint(-40, 40), rng.randint(1, 9)), F(rng.randint(-40, 40), rng.randint(1, 9))) for _ in range(6)]
        if cr(r, sb) == 0 or cr(r, sc) == 0:
            continue
        t_ab = cr((qb[0] - p[0], qb[1] - p[1]), sb) / cr(r, sb)
        t_ac = cr((qc[0] - p[0], qc[1] - p[1]), sc) / cr(r, sc)
        assert t_ab - t_ac == _det3(line(p, r), line(qb, sb), line(qc, sc)) / (cr(r, sb) * cr(r, sc))


def _perturbed_witnesses(lts, job, seed: int, per_state: int = 2):
    """Configurations near the witnesses of split states: each robot moved by a small random rational."""
    import random

    from gmpy2 import mpq

    from lts2smv.validating.context import coordinate, spot_at

    rng = random.Random(seed)
    n = job.ctx.geo.n
    out = []
    for s, seq in enumerate(lts.sequences):
        if not seq[-1].startswith("["):
            continue
        base = spots_of(job.ctx, lts.witnesses[s])  # a witness itself may be generic for one robot's motion only
        for _ in range(per_state):
            out.append([spot_at(mpq(coordinate(p)) + mpq(rng.randint(-999, 999), 10 ** rng.randint(3, 6)), n) for p in base])
    return out


def test_refined_transitions_contain_the_brute_force_ones(lemma):
    """Exact motion with validate's geometry from random configurations and from configurations near
    every split state's witness: each first change of state it finds is a transition of the LTS."""
    from refined_brute import brute_rows, job_of, lts_rows, random_configurations

    job = job_of(lemma)
    configs = random_configurations(job, 150, 5) + _perturbed_witnesses(lemma, job, 9)
    rows = brute_rows(job, configs)
    within = {r for r in rows if r[0][-1].startswith("[") and split_sequence(r[0])[0] == split_sequence(r[2])[0]}
    assert len(within) > 50  # moves that only cross a concurrency are among them
    missing = rows - lts_rows(lemma)
    assert not missing, sorted(missing)[:2]


def test_count_refined_matches_the_built_lts(lemma):
    """``count --refined`` (the free system) against the built LTS: every state is reachable here."""
    import json

    result = CliRunner().invoke(app, ["count", str(LEMMA1), "-k", "3", "--refined", "--json"])
    assert result.exit_code == 0, result.output
    got = json.loads(result.output.strip().splitlines()[-1])
    plain = {split_sequence(tuple(q))[0] for q in lemma.sequences}
    assert got["states"] == len(plain) and got["refined_states"] == lemma.num_states
    assert got["refined_states"] > got["states"]  # the Lemma 1 example has split states


def test_count_refined_refuses_five_robots():
    result = CliRunner().invoke(app, ["count", str(LEMMA1), "-k", "5", "--refined"])
    assert result.exit_code == 2 and "1 to 4 robots" in result.output


def test_sampled_states_have_their_witness_sequence_and_labels(lemma):
    """Sequences (from the plain key) and labels (per pair cell) of the refined assembly equal the
    geometry of each state's own witness, on 1,500 states drawn at random, split or not."""
    import random

    system = load_system(LEMMA1)
    ev = compute_events(system)
    slots = [(i, j) for i in range(3) for j in range(i + 1, 3)]
    for s in random.Random(5).sample(range(lemma.num_states), 1500):
        pos = [boundary_pos(Point(parse_number(x), parse_number(y)), system.vertices) for x, y in lemma.witnesses[s]]
        intervals, params = [ev.interval_of(p) for p in pos], [p[1] for p in pos]
        assert configuration_sequence(ev, system.names, intervals, params) == split_sequence(lemma.sequences[s])[0]
        lab = configuration_labels(ev, intervals, params)
        assert lab.covering == bool(lemma.labels[s, 1])
        assert lab.connectivity == bool(lemma.labels[s, 0])
        assert [lab.see[p] for p in slots] == lemma.labels[s, 2:5].tolist()


def _plain(value):
    """Nested tuples and lists as lists, numpy arrays as lists: what two LTSs are compared on."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def test_refined_assembly_equals_the_per_state_one(lemma):
    """The refined LTS assembled on arrays (unsplit states by rank, sequences as pieces, robot m's
    values as the images of robot 0's) is the one the per-state code gave, kept in
    old_refined_build.py (every refined state a record, each value from the geometry), certificates too."""
    from old_refined_build import build_refined as per_state
    from lts2smv.abstraction.build import initial_configuration

    system = load_system(LEMMA1)
    ev = compute_events(system)
    intervals, params = initial_configuration(system, ev)
    old = per_state(system, ev, "free", tuple(zip(intervals, params)), certify=True)
    assert len(old.sequences) == len(lemma.sequences) > 60_000
    for field in ("robots", "actions", "propositions", "labels", "robot_edges", "robot_intervals", "transitions",
                  "sequences", "witnesses", "certificates"):
        assert _plain(getattr(old, field)) == _plain(getattr(lemma, field)), field
    assert sum(s[-1].startswith("[") for s in old.sequences) > 200  # split states, with their brackets
