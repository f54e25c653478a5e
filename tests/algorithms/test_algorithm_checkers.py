"""Products in the real checkers: NuSMV and Storm agree; Storm's numbers equal exact value iteration.

Skipped only when a tool is absent and LTS2SMV_REQUIRE_CHECKERS is unset (then a missing tool fails).
"""
from fractions import Fraction

import pytest

from algorithms_naive import bounded_reach, naive_product
from repo_paths import EXAMPLES
from lts2smv.abstraction.build import load_lts
from lts2smv.algorithms.mdp import export_prism, export_prism_lang, prob_text
from lts2smv.algorithms.parser import load_algorithm, parse_algorithm
from lts2smv.algorithms.product import build_product
from lts2smv.algorithms.queries import parse_query, run_queries
from lts2smv.algorithms.skeleton import product_lts
from checker_tools import need_nusmv, need_storm
from lts2smv.checking.checkers import run_nusmv, run_storm
from lts2smv.exporting.formats import export
from lts2smv.properties import parse_property

ALGS = sorted((EXAMPLES / "algorithms").glob("*.toml"))

@pytest.fixture(scope="module")
def lshape():
    return load_lts(EXAMPLES / "lshape.json")


def system_for(path):
    return EXAMPLES / ("ushape.json" if path.stem == "patrol" else "lshape.json")


PROPS = [("ltl", "G connectivity"), ("ltl", "F covering"), ("ltl", "G F covering"), ("ltl", "F G connectivity"),
         ("ctl", "AG EF !connectivity"), ("ctl", "EF deadlock"), ("invar", "covering | !connectivity")]


@pytest.mark.parametrize("path", ALGS, ids=lambda p: p.stem)
def test_nusmv_and_storm_agree_on_the_product(path):
    need_nusmv()
    need_storm()
    lts = product_lts(build_product(load_lts(system_for(path)), load_algorithm(path)))
    props = [parse_property(t, k, lts.propositions) for k, t in PROPS]
    storm = [r.holds for r in run_storm(lts, props)]
    for enc in ("factored", "flat"):
        assert [r.holds for r in run_nusmv(lts, props, encoding=enc)] == storm, enc


def test_weak_fairness_ignores_a_halted_robot(lshape):
    """r1 always halts, r2 sweeps: strong fairness (r1 moves infinitely often) would leave no fair path."""
    need_nusmv()
    alg = parse_algorithm({"schema": "lts2smv-algorithm/1", "name": "one",
                           "robots": {"r1": {"initial": "h", "modes": {"h": ["when true -> halt"]}},
                                      "r2": {"initial": "s", "modes": {"s": ["when true -> cw"]}}}}, "one")
    lts = product_lts(build_product(lshape, alg))
    assert not lts.holds("enabled_r1").any() and lts.holds("enabled_r2").all()
    props = [parse_property("F false", "ltl", lts.propositions), parse_property("G F covering", "ltl", lts.propositions)]
    # there are fair paths (r2 moves forever), so 'F false' fails; without weak fairness it would hold vacuously
    assert [r.holds for r in run_nusmv(lts, props, fair=True)] == [False, [r.holds for r in run_nusmv(lts, props[1:])][0]]


def test_fairness_excludes_a_scheduler_starving_the_leader(lshape):
    """Leader-follower: the scheduler may pick only the waiting follower forever (stay steps);
    under weak fairness the leader must move, so the robots lose sight eventually."""
    need_nusmv()
    lts = product_lts(build_product(lshape, load_algorithm(EXAMPLES / "algorithms" / "leader_follower.toml")))
    prop = [parse_property("F !connectivity", "ltl", lts.propositions)]
    assert [r.holds for r in run_nusmv(lts, prop)] == [False]
    assert [r.holds for r in run_nusmv(lts, prop, fair=True)] == [True]


QUERIES = ["Pmax=? [F<=4 covering & !connectivity]", "Pmin=? [F<=6 !connectivity]", "Pmax=? [F<=6 !see_r1_r2]"]


@pytest.mark.parametrize("path", [p for p in ALGS if p.stem != "patrol"], ids=lambda p: p.stem)
def test_storm_bounded_probabilities_equal_exact_value_iteration(lshape, path):
    need_storm()
    alg = load_algorithm(path)
    product = build_product(lshape, alg)
    lts = product_lts(product)
    model, init = naive_product(lshape, alg)
    qs = [parse_query(q, lts.propositions, product.is_dtmc) for q in QUERIES]
    got = run_queries(product, qs, exact=True)
    free_labels = {s: set(lshape.state_labels(s)) for s in range(lshape.num_states)}
    targets = [
        {k for k in model if {"covering"} <= free_labels[k[0]] and "connectivity" not in free_labels[k[0]]},
        {k for k in model if "connectivity" not in free_labels[k[0]]},
        {k for k in model if "see_r1_r2" not in free_labels[k[0]]},
    ]
    expect = [bounded_reach(model, targets[0], 4, True)[init], bounded_reach(model, targets[1], 6, False)[init],
              bounded_reach(model, targets[2], 6, True)[init]]
    assert [r.value for r in got] == expect
    floats = run_queries(product, qs)
    assert all(abs(f.value - float(e)) < 1e-6 for f, e in zip(floats, expect))


def test_random_walk_expected_moves_exact(lshape):
    """Uniform scheduler + random walk = DTMC; the expected moves solve a linear system we solve exactly here."""
    need_storm()
    import tomllib
    text = (EXAMPLES / "algorithms" / "random_walk.toml").read_text().replace('name = "', 'scheduler = "uniform"\nname = "', 1)
    alg = parse_algorithm(tomllib.loads(text), "rw")
    product = build_product(lshape, alg)
    assert product.is_dtmc
    lts = product_lts(product)
    target = ~lts.holds("connectivity")
    # x_s = 0 on target, x_s = 1 + sum_t P(s,t) x_t elsewhere (every step moves a robot); Gauss-Jordan on Fractions
    n = product.num_states
    rows = [dict() for _ in range(n)]
    for e in range(len(product.ent_act)):
        s = int(product.act_src[product.ent_act[e]])
        rows[s][int(product.ent_dst[e])] = rows[s].get(int(product.ent_dst[e]), 0) + product.prob(e)
    idx = [s for s in range(n) if not target[s]]
    pos = {s: i for i, s in enumerate(idx)}
    m = len(idx)
    A = [[Fraction(0)] * (m + 1) for _ in range(m)]
    for i, s in enumerate(idx):
        A[i][i] += 1
        A[i][m] = Fraction(1)
        for t, p in rows[s].items():
            if t in pos:
                A[i][pos[t]] -= p
    for c in range(m):
        piv = next(r for r in range(c, m) if A[r][c] != 0)
        A[c], A[piv] = A[piv], A[c]
        inv = 1 / A[c][c]
        A[c] = [v * inv for v in A[c]]
        for r in range(m):
            if r != c and A[r][c] != 0:
                f = A[r][c]
                A[r] = [a - f * b for a, b in zip(A[r], A[c])]
    expect = A[pos[0]][m] if 0 in pos else Fraction(0)
    q = parse_query('R{"moves"}=? [F !connectivity]', lts.propositions, True)
    assert run_queries(product, [q], exact=True)[0].value == expect


def test_prism_language_export_gives_the_same_values_in_storm(tmp_path, lshape):
    need_storm()
    import stormpy
    product = build_product(lshape, load_algorithm(EXAMPLES / "algorithms" / "random_walk.toml"))
    export_prism_lang(product, tmp_path / "m.prism")
    program = stormpy.parse_prism_program(str(tmp_path / "m.prism"))
    texts = ['Pmax=? [ F<=5 !"connectivity" ]', 'Pmin=? [ F<=5 !"connectivity" ]', 'R{"moves"}min=? [ F !"connectivity" ]']
    props = stormpy.parse_properties(";".join(texts), program)
    model = stormpy.build_model(program, props)
    lts = product_lts(product)
    ours = run_queries(product, [parse_query(t.replace('"connectivity"', "connectivity"), lts.propositions, False) for t in texts])
    for p, mine in zip(props, ours):
        value = stormpy.model_checking(model, p, only_initial_states=True).get_value(model.initial_states[0])
        assert abs(value - mine.value) < 1e-5
    assert model.nr_states == product.num_states


def test_prism_explicit_files_carry_probabilities_and_modes(tmp_path, lshape):
    product = build_product(lshape, load_algorithm(EXAMPLES / "algorithms" / "random_walk.toml"))
    export_prism(product, tmp_path / "m")
    tra = (tmp_path / "m.tra").read_text().splitlines()
    n, choices, entries = map(int, tra[0].split())
    assert (n, choices, entries) == (product.num_states, len(product.act_src), len(tra) - 1)
    total = {}
    for line in tra[1:]:
        s, c, d, p, a = line.split()
        total[(s, c)] = total.get((s, c), Fraction(0)) + Fraction(p)
    assert set(total.values()) == {Fraction(1)} and len(total) == choices
    sta = (tmp_path / "m.sta").read_text().splitlines()
    assert sta[0] == "(s,edge_r1,interval_r1,edge_r2,interval_r2,mode_r1,mode_r2)"
    lab = (tmp_path / "m.lab").read_text().splitlines()[0]
    assert '"r1_mode_walk"' in lab and '"enabled_r2"' in lab


def test_exports_are_byte_identical(tmp_path, lshape):
    alg = load_algorithm(EXAMPLES / "algorithms" / "bounce.toml")
    outs = []
    for i in range(2):
        product = build_product(lshape, alg)
        d = tmp_path / str(i)
        d.mkdir()
        export_prism(product, d / "m")
        export_prism_lang(product, d / "m.prism")
        export(product_lts(product), "nusmv", d / "m.smv", fair=True)
        outs.append({p.name: p.read_bytes() for p in sorted(d.iterdir())})
    assert outs[0] == outs[1] and len(outs[0]) == 6


def test_probability_text_is_exact_when_possible():
    assert [prob_text(1, 2), prob_text(1, 4), prob_text(3, 3), prob_text(1, 3), prob_text(7, 40)] == \
        ["0.5", "0.25", "1", "0.33333333333333331", "0.175"]


def test_trace_records_modes_and_show_reads_them(tmp_path):
    need_nusmv()
    import json
    import subprocess
    import sys
    from lts2smv.pictures.traces import load_trace, trace_frames
    from lts2smv.system import load_system
    trace = tmp_path / "t.json"
    proc = subprocess.run([sys.executable, "-m", "lts2smv", "check", str(EXAMPLES / "lshape.json"), "--algorithm",
                           str(EXAMPLES / "algorithms" / "bounce.toml"), "--ltl", "G connectivity", "--trace-out", str(trace),
                           "--cache-dir", str(tmp_path / "c")], capture_output=True, text=True)
    assert proc.returncode == 1, proc.stderr
    doc = json.loads(trace.read_text())
    steps = doc["traces"][0]["steps"]
    assert all(set(s["modes"]) == {"r1", "r2"} for s in steps)
    # the modes agree with the mode labels of the same step
    assert all(f"{r}_mode_{m}" in s["labels"] for s in steps for r, m in s["modes"].items())
    system = load_system(EXAMPLES / "lshape.json")
    frames = trace_frames(system, load_trace(trace, system))
    assert all("modes r1=" in f.title for f in frames)
