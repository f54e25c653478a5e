"""The optimal scheduler's most likely path: a hand-made MDP whose optimum is known, and ``show``."""
from __future__ import annotations

import dataclasses
from fractions import Fraction

import numpy as np
import pytest
from PIL import Image

from checker_tools import need_storm
from repo_paths import EXAMPLES
from lts2smv.algorithms.likely import follow, likely_path
from lts2smv.algorithms.load import load_product
from lts2smv.algorithms.mdp import rows
from lts2smv.algorithms.product import IDLE
from lts2smv.algorithms.queries import parse_query
from lts2smv.algorithms.skeleton import product_lts
from lts2smv.errors import PropertyError

LSHAPE = EXAMPLES / "lshape.json"
WALK = EXAMPLES / "algorithms" / "random_walk.toml"


@pytest.fixture(scope="module")
def walk():
    return load_product(LSHAPE, WALK, use_cache=False)


@pytest.fixture(scope="module")
def hand(walk):
    """A five-state MDP over free states of the L-shape (hand-made, probabilities over 10).

    0 (not covering): A = r1_cw: 2/5 -> 1 (covering), 3/5 -> 2 (not covering, dead);
                      B = r2_cw: 1 -> 3 (not covering).
    3: C = r1_ccw: 9/10 -> 4 (covering), 1/10 -> 2.      1, 2, 4: idle loops.
    Pmax [F covering] = 9/10 by B then C (the greedy A gives only 2/5); Pmin = 2/5 by A.
    """
    free = walk.product.free
    cov = free.holds("covering")
    f_cov, f_not = int(np.flatnonzero(cov)[0]), int(np.flatnonzero(~cov)[0])
    # actions: A(0) B(1) at 0, idle(2) at 1, idle(3) at 2, C(4) at 3, idle(5) at 4
    act_src = np.array([0, 0, 1, 2, 3, 4])
    act_name = np.array([0, 1, 3, 3, 2, 3], dtype=np.int32)  # r1_cw, r2_cw, r1_ccw, idle
    ent_act = np.array([0, 0, 1, 2, 3, 4, 4, 5])
    ent_dst = np.array([1, 2, 3, 1, 2, 4, 2, 4])
    ent_num = np.array([4, 6, 10, 10, 10, 9, 1, 10])
    ent_move = np.array([0, 0, 3, IDLE, IDLE, 1, 1, IDLE])
    return dataclasses.replace(
        walk.product, free_state=np.array([f_not, f_cov, f_not, f_not, f_cov]),
        modes=np.zeros((5, len(walk.product.components)), dtype=np.int16), act_src=act_src, act_name=act_name,
        act_moves=np.array([10, 10, 0, 0, 10, 0]), action_names=("r1_cw", "r2_cw", "r1_ccw", "idle"),
        ent_act=ent_act, ent_dst=ent_dst, ent_num=ent_num, ent_move=ent_move, denominator=10)


def test_follow_takes_the_most_likely_successor_of_the_chosen_row(hand):
    r = rows(hand)
    target = np.array([False, True, False, False, True])
    assert follow(r, lambda s: 1 if s == 0 else 0, target) == ([(0, 1, 2), (3, 4, 6), (4, None, None)], "target")  # row 4 = [->2, ->4]
    assert follow(r, lambda s: 0, target) == ([(0, 0, 1), (2, 3, 4), (2, None, None)], "repeat")


def test_storm_scheduler_picks_the_optimum_and_the_path_follows_it(hand):
    need_storm()
    lts = product_lts(hand)
    best = likely_path(hand, lts, parse_query("Pmax=? [F covering]", lts.propositions, False))
    assert best.value == pytest.approx(0.9, abs=1e-6)
    assert [s.state for s in best.steps] == [0, 3, 4] and best.end == "target"
    assert [(s.action, s.moves, s.prob) for s in best.steps[:2]] == [("r2_cw", ("r2 cw",), Fraction(1)),
                                                                      ("r1_ccw", ("r1 ccw",), Fraction(9, 10))]
    worst = likely_path(hand, lts, parse_query("Pmin=? [F covering]", lts.propositions, False))
    assert worst.value == pytest.approx(0.4, abs=1e-6)
    assert [s.state for s in worst.steps] == [0, 2, 2] and worst.end == "repeat"
    assert (worst.steps[0].action, worst.steps[0].prob, worst.steps[1].moves) == ("r1_cw", Fraction(3, 5), ("idle",))


def test_walk_path_is_a_positive_path_to_the_target(walk):
    """On the random walk: each step is an entry of the chosen action, and the last state is the target."""
    need_storm()
    q = parse_query("Pmin=? [F covering & !connectivity]", walk.lts.propositions, walk.product.is_dtmc)
    path = likely_path(walk.product, walk.lts, q)
    target = walk.lts.holds("covering") & ~walk.lts.holds("connectivity")
    assert path.end == "target" and target[path.steps[-1].state] and not target[[s.state for s in path.steps[:-1]]].any()
    p = walk.product
    for a, b in zip(path.steps, path.steps[1:]):
        acts = np.flatnonzero((p.act_src == a.state) & (np.array(p.action_names)[p.act_name] == a.action))
        assert any(((p.ent_act == x) & (p.ent_dst == b.state)).any() for x in acts)
        assert 0 < a.prob <= 1


@pytest.mark.parametrize("query,fragment", [
    ("Pmax=? [G connectivity]", "unbounded reachability"),
    ("Pmax=? [F<=3 covering]", "unbounded reachability"),
    ("Pmax>=0.5 [F covering]", "value query"),
])
def test_queries_without_a_scheduler_path_are_refused(walk, query, fragment):
    q = parse_query(query, walk.lts.propositions, walk.product.is_dtmc)
    with pytest.raises(PropertyError, match=fragment):
        likely_path(walk.product, walk.lts, q)


def run(*args):
    """The show command inside a command group, as in the full CLI."""
    import typer
    from typer.testing import CliRunner

    from lts2smv.cli.show import show_command

    group = typer.Typer(add_completion=False)
    group.callback()(lambda: None)
    group.command("show")(show_command)
    return CliRunner().invoke(group, ["show", *map(str, args)])


def test_show_draws_the_path_and_refuses_bad_combinations(tmp_path):
    need_storm()
    out = tmp_path / "path.png"
    res = run(LSHAPE, "--algorithm", WALK, "--query", "Pmin=? [F covering & !connectivity]", "-o", out, "--no-cache")
    assert res.exit_code == 0, res.output
    assert "states along the most likely path (target)" in res.output
    assert Image.open(out).size[0] > 0
    again = tmp_path / "again.png"
    run(LSHAPE, "--algorithm", WALK, "--query", "Pmin=? [F covering & !connectivity]", "-o", again, "--no-cache")
    assert again.read_bytes() == out.read_bytes()
    gif = tmp_path / "path.gif"
    assert run(LSHAPE, "--algorithm", WALK, "--query", "Pmax=? [F covering]", "-o", gif, "--no-cache").exit_code == 0
    for args, fragment in [
        (("--algorithm", WALK), "go together"),
        (("--query", "Pmax=? [F covering]"), "go together"),
        (("--algorithm", WALK, "--query", "F covering"), "expected P=?"),
        (("--algorithm", WALK, "--query", "Pmax=? [G covering]"), "unbounded reachability"),
        (("--algorithm", WALK, "--query", "Pmax=? [F covering]", "--trace", tmp_path / "t.json"), "do not combine"),
    ]:
        bad = tmp_path / "bad.png"
        res = run(LSHAPE, *args, "-o", bad, "--no-cache")
        assert res.exit_code == 2, res.output
        lines = [x for x in res.output.splitlines() if x.strip()]
        assert len(lines) == 1 and lines[0].startswith("error:") and fragment in lines[0], res.output
        assert not bad.exists()
