"""``export --open``: the world module composed with hand-written controllers in real NuSMV and
Storm gives the verdicts of an explicit product computed here from the free LTS."""
from __future__ import annotations

import numpy as np
import pytest

from lts2smv.checking.checkers import run_nusmv, run_storm, storm_formula
from lts2smv.algorithms.observations import PROJECTION, VERTEX, token_kind
from lts2smv.exporting.open_world import export_open, observables
from lts2smv.properties import parse_property

from composition_helpers import ROOT, explicit_product, fig1b, need_nusmv, need_storm, run_nusmv_file, run_storm_file


def test_token_kinds_by_hand():
    robots = ["r1", "r2"]
    assert token_kind("p3", robots) == VERTEX
    assert token_kind("p5=p1>p3", robots) == VERTEX  # a vertex coinciding with a projection
    assert token_kind("r1>p3", robots) == PROJECTION
    assert token_kind("p2>p3=r1>p4", robots) == PROJECTION
    assert token_kind("r2", robots) == 1


def _obs(lts):
    return {o.name: o.values for o in observables(lts)}


def test_lshape_state0_observations_by_hand(tmp_path):
    from lts2smv.abstraction.build import load_lts

    lts = load_lts(ROOT / "examples" / "lshape.json")
    seq = lts.sequences[0]
    # state 0 reads p1=p5>p3 r2>p3 p2 p3 p4 r1>p3 p5=p1>p3 r2 p2>p3 p6 p4>p3 r1 (see the README)
    assert seq[-1] == "r1" and seq[7] == "r2"
    obs = _obs(lts)
    assert obs["r1_next_is_vertex"][0] and not obs["r1_next_is_projection"][0]  # cyclic: wraps to p1=p5>p3
    assert obs["r1_prev_is_projection"][0] and not obs["r1_prev_is_robot"][0]  # p4>p3
    assert obs["r2_next_is_projection"][0] and obs["r2_prev_is_vertex"][0]      # p2>p3, p5=p1>p3
    assert obs["r1_edge"][0] == 6 and obs["r2_edge"][0] == 5                   # edges 5 and 4, 0-based
    assert obs["r1_sees_r2"][0] and obs["r2_seen_by_r1"][0]


def test_observation_invariants_on_fig1b():
    lts = fig1b()
    obs = _obs(lts)
    for r in lts.names:
        for side in ("next", "prev"):
            kinds = sum(obs[f"{r}_{side}_is_{k}"].astype(int) for k in ("vertex", "projection", "robot"))
            assert (kinds == 1).all()  # exactly one kind per token
    # with two robots, the token after r1 is a robot iff it is r2, iff the token before r2 is r1
    assert np.array_equal(obs["r1_next_is_robot"], obs["r1_next_is_r2"])
    assert np.array_equal(obs["r1_next_is_r2"], obs["r2_prev_is_r1"])
    assert np.array_equal(obs["r1_sees_r2"], lts.holds("see_r1_r2"))


# ---------------------------------------------------------------- composition

def controller(lts):
    """Two modes; first matching case wins, as in the NuSMV case and the PRISM guards below."""
    see = lts.holds("see_r1_r2")
    cov = lts.holds("covering")
    r1_next_r2 = np.array([seq[(seq.index("r1") + 1) % len(seq)] == "r2" for seq in lts.sequences])
    r2_edge1 = lts.robot_edges[:, 1] == 0  # r2 on edge 1 (p1 -> p2)

    def choose(s, mode):
        if mode == "a":
            if see[s] and not r1_next_r2[s]:
                return [("r1_cw", "a")]
            if r1_next_r2[s]:
                return [("r1_ccw", "b")]
            return [("r2_ccw", "b")]
        if cov[s]:
            return [("r2_cw", "a")]
        if r2_edge1[s]:
            return [("stay", "a")]
        return [("r1_ccw", "b"), ("r2_cw", "b")]

    return choose


NUSMV_MAIN = """
MODULE main
IVAR move : {stay, r1_cw, r1_ccw, r2_cw, r2_ccw};
VAR w : world(move);
    mode : {a, b};
INIT mode = a;
TRANS
  case
    mode = a & w.r1_sees_r2 & !w.r1_next_is_r2 : move = r1_cw & next(mode) = a;
    mode = a & w.r1_next_is_r2 : move = r1_ccw & next(mode) = b;
    mode = a : move = r2_ccw & next(mode) = b;
    w.covering : move = r2_cw & next(mode) = a;
    w.r2_edge = 1 : move = stay & next(mode) = a;
    TRUE : (move = r1_ccw | move = r2_cw) & next(mode) = b;
  esac;
DEFINE mode_b := mode = b;
"""

PRISM_CONTROLLER = """
module controller
  mode : [0..1] init 0;
  [r1_cw] mode=0 & r1_sees_r2 & !r1_next_is_r2 -> (mode'=0);
  [r1_ccw] mode=0 & r1_next_is_r2 -> (mode'=1);
  [r2_ccw] mode=0 & !(r1_sees_r2 & !r1_next_is_r2) & !r1_next_is_r2 -> (mode'=1);
  [r2_cw] mode=1 & covering -> (mode'=0);
  [stay] mode=1 & !covering & r2_edge=1 -> (mode'=0);
  [r1_ccw] mode=1 & !covering & r2_edge!=1 -> (mode'=1);
  [r2_cw] mode=1 & !covering & r2_edge!=1 -> (mode'=1);
endmodule
label "mode_b" = mode=1;
"""

PROPERTIES = ["G connectivity", "F covering", "G F covering", "G (covering -> F !covering)", "G F mode_b",
              "F G see_r1_r2", "G (mode_b -> F !mode_b)"]


@pytest.fixture(scope="module")
def product():
    lts = fig1b()
    prod = explicit_product(lts, controller(lts), "a", {"mode_b": lambda m: m == "b"})
    props = [parse_property(p, "ltl", prod.propositions) for p in PROPERTIES]
    return lts, prod, props


def test_the_system_has_geometric_nondeterminism(product):
    lts, prod, _ = product
    pairs = lts.transitions[:, :2]
    assert len(np.unique(pairs, axis=0)) < len(pairs)  # some move has several first exits
    src_act = prod.transitions[:, :2]
    assert len(np.unique(src_act, axis=0)) < len(src_act)  # ... and the product reaches one


def _nusmv_text(world: str) -> str:
    specs = []
    for i, p in enumerate(PROPERTIES):
        f = p
        for name in ("connectivity", "covering", "see_r1_r2"):
            f = f.replace(name, f"w.{name}")
        specs.append(f"LTLSPEC NAME p{i} := {f};")
    return world + NUSMV_MAIN + "\n".join(specs) + "\n"


def test_nusmv_composition_matches_the_explicit_product(product, tmp_path):
    need_nusmv()
    lts, prod, props = product
    export_open(lts, "nusmv", tmp_path / "world.smv")
    model = tmp_path / "model.smv"
    model.write_text(_nusmv_text((tmp_path / "world.smv").read_text()))
    composed, reachable = run_nusmv_file(model, [f"p{i}" for i in range(len(PROPERTIES))])
    expected = [r.holds for r in run_nusmv(prod, props, encoding="flat")]
    assert reachable == prod.num_states
    assert composed == expected
    assert True in expected and False in expected  # the battery tells models apart


def test_storm_composition_matches_the_explicit_product(product, tmp_path):
    need_storm()
    lts, prod, props = product
    export_open(lts, "prism-lang", tmp_path / "world.prism")
    model = tmp_path / "model.prism"
    model.write_text((tmp_path / "world.prism").read_text() + PRISM_CONTROLLER)
    formulas = [storm_formula(p, {q: q for q in prod.propositions}) for p in props]
    composed, states = run_storm_file(model, formulas)
    expected = [r.holds for r in run_storm(prod, props)]
    assert states == prod.num_states
    assert composed == expected
    assert True in expected and False in expected


def test_open_export_is_deterministic_and_refuses_bad_options(tmp_path):
    from typer.testing import CliRunner

    from lts2smv.cli import app

    system = str(ROOT / "examples" / "lshape.json")
    runner = CliRunner()
    outs = []
    for i in range(2):
        out = tmp_path / f"w{i}.prism"
        res = runner.invoke(app, ["export", system, "--open", "--format", "prism-lang", "-o", str(out)])
        assert res.exit_code == 0, res.output
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]
    for extra in (["--format", "aut"], ["--format", "nusmv", "--ltl", "F covering"], ["--format", "nusmv", "--fair"]):
        out = tmp_path / "bad.smv"
        res = runner.invoke(app, ["export", system, "--open", *extra, "-o", str(out)])
        assert res.exit_code == 2 and "error: " in res.output and not out.exists()


CENTRAL_TOML = """
schema = "lts2smv-algorithm/1"
name = "two_modes"
kind = "central"
description = "the controller of the NuSMV and PRISM composition tests, as an algorithm file"
[central]
initial = "a"
[central.modes]
a = [
  "when r1 sees r2 & !r1.next_is r2 -> r1 cw",
  "when r1.next_is r2 -> r1 ccw goto b",
  "when true -> r2 ccw goto b",
]
b = [
  "when covering -> r2 cw goto a",
  "when r2.edge = 1 -> r2 stay goto a",
  "when true -> r1 ccw | r2 cw",
]
"""


def test_builtin_product_of_the_same_algorithm_agrees(product, tmp_path):
    """algo's parser and product builder on the same controller: same states, same verdicts."""
    need_nusmv()
    need_storm()
    from lts2smv.algorithms.parser import load_algorithm
    from lts2smv.algorithms.product import build_product
    from lts2smv.algorithms.skeleton import product_lts

    lts, prod, props = product
    path = tmp_path / "two_modes.toml"
    path.write_text(CENTRAL_TOML)
    built = product_lts(build_product(lts, load_algorithm(path)))
    assert built.num_states == prod.num_states
    builtin_props = [parse_property(p.text, "ltl", built.propositions) for p in props]
    expected = [r.holds for r in run_nusmv(prod, props, encoding="flat")]
    assert [r.holds for r in run_nusmv(built, builtin_props)] == expected
    assert [r.holds for r in run_storm(built, builtin_props)] == expected
