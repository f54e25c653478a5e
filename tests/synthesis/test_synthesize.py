"""``lts2smv synthesize``: a hand-solved one-robot L-shape, and synthesised files loaded by the
algorithm parser, built as a product and verified by the real NuSMV and Storm."""
from __future__ import annotations

import json
from fractions import Fraction

import numpy as np
import pytest
from typer.testing import CliRunner

from lts2smv.abstraction.build import build_lts
from lts2smv.algorithms.parser import load_algorithm
from lts2smv.algorithms.product import build_product
from lts2smv.algorithms.skeleton import product_lts
from lts2smv.checking.checkers import run_nusmv, run_storm
from lts2smv.cli import app
from lts2smv.properties import parse_property
from lts2smv.synthesis.goals import parse_goal
from lts2smv.synthesis.strategy import solve
from lts2smv.system import parse_system

from composition_helpers import FIG1B, ROOT, fig1b, need_nusmv, need_storm

LSHAPE = [[0, 0], [6, 0], [6, 4], [3, 4], [3, 2], [0, 2]]


def one_robot(start):
    return build_lts(parse_system({"polygon": LSHAPE, "robots": [start]}, "lshape1"))


def kernel(witness) -> bool:
    """By hand: one robot sees the whole L iff it stands in its kernel [3, 6] x [0, 2]."""
    x, y = (Fraction(c) for c in witness[0])
    return 3 <= x <= 6 and 0 <= y <= 2


def test_one_robot_lshape_by_hand():
    lts = one_robot([1, 0])
    # |I| = 6 vertices + the projections (3, 0) of p4 and (6, 2) of p2 through the reflex p3 = (3, 2)
    assert lts.num_states == 8
    pairs = lts.transitions[:, :2]
    assert len(np.unique(pairs, axis=0)) == len(pairs) == 16  # one exit per move: a ring of 8
    covering = {s for s in range(8) if "covering" in lts.state_labels(s)}
    assert covering == {s for s in range(8) if kernel(lts.witnesses[s])}
    assert len(covering) == 2
    a, b = sorted(covering)
    assert any(s == a and d == b for s, _, d in lts.transitions.tolist())  # adjacent on the ring
    expected = {
        "G covering": covering,                      # shuttle between the two kernel intervals
        "F covering": set(range(8)),                 # walk round the ring
        "G !covering": set(range(8)) - covering,     # the other six form an arc: shuttle inside it
        "G !covering & F covering": set(),
        "G covering & G F covering": covering,
        "G F !covering": set(range(8)),
    }
    for goal, wins in expected.items():
        strategy = solve(lts, parse_goal(goal, lts.propositions))
        assert set(np.flatnonzero(strategy.winning).tolist()) == wins, goal


def _run(args, cache=("--no-cache",)):
    return CliRunner().invoke(app, ["synthesize", *map(str, args), *map(str, cache)])


def _product_verdicts(free, alg_path, goals):
    built = product_lts(build_product(free, load_algorithm(alg_path)))
    props = [parse_property(g, "ltl", built.propositions) for g in goals]
    return built, [r.holds for r in run_nusmv(built, props)], [r.holds for r in run_storm(built, props)]


def test_losing_goal_writes_the_winning_states(tmp_path):
    system = tmp_path / "lshape1.json"
    system.write_text(json.dumps({"polygon": LSHAPE, "robots": [[1, 0]]}))
    out = tmp_path / "g.toml"
    res = _run([system, "--goal", "G covering", "-o", out])
    assert res.exit_code == 1 and not out.exists()
    assert "2 of 8 states can still win" in res.output
    data = json.loads((tmp_path / "g.winning.json").read_text())
    lts = one_robot([1, 0])
    want = sorted(" ".join(lts.sequences[s]) for s in range(8) if kernel(lts.witnesses[s]))
    assert sorted(w["sequence"] for w in data["winning"]) == want and data["initial_wins"] is False
    res = _run([system, "--goal", "G !covering & F covering", "-o", out, "--winning", tmp_path / "w.json"])
    assert res.exit_code == 1 and json.loads((tmp_path / "w.json").read_text())["winning"] == []


def test_winning_one_robot_file_is_verified_by_nusmv_and_storm(tmp_path):
    need_nusmv()
    need_storm()
    system = tmp_path / "lshape1.json"
    system.write_text(json.dumps({"polygon": LSHAPE, "robots": [["9/2", 0]]}))  # starts in the kernel
    out = tmp_path / "stay_covering.toml"
    res = _run([system, "--goal", "G covering", "-o", out])
    assert res.exit_code == 0, res.output
    built, nusmv, storm = _product_verdicts(one_robot(["9/2", 0]), out, ["G covering", "G !deadlock", "F !covering"])
    assert nusmv == storm == [True, True, False]
    assert built.num_states == 2  # it shuttles between the two kernel intervals


GOALS = ["G connectivity & G F covering", "G connectivity & F covering", "G F !connectivity", "F !connectivity", "G connectivity"]


@pytest.mark.parametrize("goal", GOALS)
def test_fig1b_synthesised_file_satisfies_its_goal(goal, tmp_path):
    """Polygon (b) with two robots has moves with several first exits: the file must win them all."""
    need_nusmv()
    need_storm()
    out = tmp_path / "alg.toml"
    res = _run([FIG1B, "--goal", goal, "-o", out])
    assert res.exit_code == 0, res.output
    text = out.read_bytes()
    assert b'kind = "central"' in text and b"central controller" in text.lower()
    for again in ("again1.toml", "again2.toml"):  # through the free-LTS cache: written, then read
        res = _run([FIG1B, "--goal", goal, "-o", tmp_path / again], cache=("--cache-dir", tmp_path / "cache"))
        assert res.exit_code == 0 and (tmp_path / again).read_bytes() == text  # deterministic
    assert len(list((tmp_path / "cache").iterdir())) == 1
    _, nusmv, storm = _product_verdicts(fig1b(), out, [goal])
    assert nusmv == storm == [True]


def test_fig1b_winning_moves_have_several_exits_somewhere():
    """The test above is about adversarial exits: the product of G F !connectivity plays a move
    with several first exits, and NuSMV and Storm check all of them."""
    from lts2smv.synthesis.strategy import reachable_under

    lts = fig1b()
    strategy = solve(lts, parse_goal("G F !connectivity", lts.propositions))
    trans = lts.transitions
    played = trans[strategy.action[trans[:, 0]] == trans[:, 1]]
    played = played[reachable_under(lts, strategy)[played[:, 0]]]
    _, counts = np.unique(played[:, 0], return_counts=True)
    assert (counts > 1).any()


def test_bad_input_is_one_line_exit_2(tmp_path):
    out = tmp_path / "x.toml"
    for args in (["--goal", "G F G covering"], ["--goal", "G coverin"], ["--goal", "F covering U connectivity"],
                 ["--goal", "F covering", "--name", "1bad"], ["--goal", "G covering & G connectivity"]):
        res = _run([FIG1B, *args, "-o", out])
        assert res.exit_code == 2 and res.output.startswith("error: ") and res.output.count("\n") == 1, res.output
        assert not out.exists()
    res = _run([FIG1B, "--goal", "F covering", "-o", tmp_path / "x.json"])
    assert res.exit_code == 2 and "*.toml" in res.output


def test_the_example_is_up_to_date(tmp_path, monkeypatch):
    """examples/algorithms/synthesised_patrol.toml is what its documented command writes."""
    monkeypatch.chdir(ROOT)
    out = tmp_path / "synthesised_patrol.toml"
    res = _run(["examples/lshape.json", "--goal", "G connectivity & G F covering", "--fair", "--name", "synthesised_patrol", "-o", out])
    assert res.exit_code == 0, res.output
    assert out.read_bytes() == (ROOT / "examples" / "algorithms" / "synthesised_patrol.toml").read_bytes()


def test_fig1b_fair_patrol_moves_both_robots(tmp_path):
    """--fair: the written controller (modes = next obligation) also moves every robot again and
    again; NuSMV and Storm check it on the product (enabled_ri: the controller picks ri)."""
    need_nusmv()
    need_storm()
    out = tmp_path / "fair.toml"
    goal = "G connectivity & G F covering"
    res = _run([FIG1B, "--goal", goal, "--fair", "-o", out])
    assert res.exit_code == 0, res.output
    assert set(load_algorithm(out).controllers[0][1].modes) == {"want_goal", "want_r1", "want_r2"}
    _, nusmv, storm = _product_verdicts(fig1b(), out, [f"{goal} & G F enabled_r1 & G F enabled_r2", "F deadlock"])
    assert nusmv == storm == [True, False]
    res = _run([FIG1B, "--goal", "F covering", "--fair", "-o", out])
    assert res.exit_code == 2 and "--fair" in res.output
