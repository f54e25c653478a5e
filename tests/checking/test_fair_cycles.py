"""The explicit weak-fairness check of G F q: hand-made graphs, and agreement with NuSMV --fair."""
import numpy as np
import pytest

from checker_tools import need_nusmv
from repo_paths import EXAMPLES
from lts2smv.abstraction.build import load_lts
from lts2smv.algorithms.parser import load_algorithm
from lts2smv.algorithms.product import build_product
from lts2smv.algorithms.skeleton import product_lts
from lts2smv.checking.checkers import run_nusmv
from lts2smv.checking.fair_cycles import fair_avoiding, gf_fair_holds
from lts2smv.lts import LTS
from lts2smv.properties import parse_property


def graph(trans, q, names=("r1", "r2"), disabled=None, initial=0):
    """An LTS with actions r_cw/r_ccw/r_stay per robot, propositions q (and enabled_r when given)."""
    actions = tuple(f"{r}_{m}" for r in names for m in ("cw", "ccw", "stay"))
    n = len(q)
    props, cols = ["q"], [q]
    if disabled is not None:
        for r in names:
            props.append(f"enabled_{r}")
            cols.append([r not in disabled.get(s, ()) for s in range(n)])
    return LTS(polygon=(("0", "0"), ("1", "0"), ("0", "1")), robots=tuple(("0", "0") for _ in names), names=names,
               policy="algorithm:test", actions=actions, propositions=tuple(props),
               sequences=tuple((f"s{s}",) for s in range(n)), labels=np.array(cols, dtype=bool).T,
               robot_edges=np.zeros((n, len(names))), robot_intervals=np.zeros((n, len(names))),
               witnesses=tuple(tuple(("0", "0") for _ in names) for _ in range(n)), initial=initial,
               transitions=np.array([(s, actions.index(a), d) for s, a, d in trans]))


def test_a_fair_cycle_without_q_fails():
    lts = graph([(0, "r1_cw", 1), (1, "r2_cw", 0)], [False, False])
    assert not gf_fair_holds(lts, lts.holds("q"))
    assert fair_avoiding(lts, lts.holds("q")).tolist() == [True, True]


def test_a_loop_where_an_enabled_robot_never_moves_is_unfair():
    # 0 loops on r1 for ever (r2 enabled, never moving: unfair); every r2 move visits q in state 1
    trans = [(0, "r1_cw", 0), (0, "r2_cw", 1), (1, "r2_ccw", 0)]
    assert gf_fair_holds(graph(trans, [False, True]), np.array([False, True]))
    assert gf_fair_holds(graph(trans, [False, True], disabled={}), np.array([False, True]))
    # r2 disabled in 0 (but it has a move there: the label says otherwise): the r1 loop is fair
    assert not gf_fair_holds(graph(trans, [False, True], disabled={0: ("r2",)}), np.array([False, True]))


def test_unreachable_bad_cycles_and_transient_states_do_not_count():
    # 0 -> 1 (q) -> 2 (q) <-> 3 (q): everything after 0 is q; the !q cycle 4 <-> 5 is unreachable
    trans = [(0, "r1_cw", 1), (1, "r2_cw", 2), (2, "r1_cw", 3), (3, "r2_cw", 2), (4, "r1_cw", 5), (5, "r2_cw", 4)]
    q = np.array([False, True, True, True, False, False])
    assert gf_fair_holds(graph(trans, q), q)
    assert not gf_fair_holds(graph(trans, q, initial=4), q)


def test_deadlock_idle_loop_is_fair_when_no_robot_is_enabled():
    actions_trans = [(0, "r1_cw", 1), (1, "r1_stay", 1)]
    q = np.array([True, False])
    assert not gf_fair_holds(graph(actions_trans, q, names=("r1",), disabled={1: ("r1",)}), q)  # r1 disabled: fair
    assert not gf_fair_holds(graph(actions_trans, q, names=("r1",)), q)  # r1 stays: it moves, fair too


@pytest.mark.parametrize("alg", sorted((EXAMPLES / "algorithms").glob("*.toml")), ids=lambda p: p.stem)
@pytest.mark.parametrize("q", ["covering", "connectivity", "covering & !connectivity"])
def test_agrees_with_nusmv_fair_on_the_lshape_products(alg, q):
    need_nusmv()
    lts = product_lts(build_product(load_lts(EXAMPLES / "lshape.json"), load_algorithm(alg)))
    prop = parse_property(f"G F ({q})", "ltl", lts.propositions)
    target = parse_property(q, "invar", lts.propositions).formula
    from lts2smv.properties import evaluate

    (nusmv,) = run_nusmv(lts, [prop], fair=True)
    assert gf_fair_holds(lts, evaluate(target, lts)) == nusmv.holds
