"""The product MDP against an independent naive construction, hand-made systems and the cache."""
import io
import zipfile
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from algorithms_naive import bounded_reach, naive_product
from repo_paths import EXAMPLES
from lts2smv.abstraction.build import load_lts
from lts2smv.algorithms import cache
from lts2smv.algorithms.load import load_product
from lts2smv.algorithms.parser import load_algorithm, parse_algorithm
from lts2smv.algorithms.product import build_product
from lts2smv.algorithms.skeleton import product_lts
from lts2smv.errors import InputError
from lts2smv.lts import LTS

ALGS = sorted((EXAMPLES / "algorithms").glob("*.toml"))
LSHAPE = EXAMPLES / "lshape.json"


@pytest.fixture(scope="module")
def lshape():
    return load_lts(LSHAPE)


def as_naive(product):
    """The product in the naive form: {(free, mode names): set of distributions}."""
    out = {}
    for p in range(product.num_states):
        key = (int(product.free_state[p]), product.mode_names(p))
        dists = []
        for a in np.flatnonzero(product.act_src == p).tolist():
            dist = {}
            for e in np.flatnonzero(product.ent_act == a).tolist():
                d = int(product.ent_dst[e])
                t = (int(product.free_state[d]), product.mode_names(d))
                dist[t] = dist.get(t, Fraction(0)) + product.prob(e)
            dists.append(frozenset(dist.items()))
        out[key] = sorted(dists, key=sorted)
    return out


def uniform(alg_path):
    text = Path(alg_path).read_text().replace('name = "', 'scheduler = "uniform"\nname = "', 1)
    import tomllib
    return parse_algorithm(tomllib.loads(text), str(alg_path) + " (uniform)")


@pytest.mark.parametrize("path", [p for p in ALGS if p.stem != "patrol"], ids=lambda p: p.stem)
def test_product_equals_naive_construction(lshape, path):
    alg = load_algorithm(path)
    variants = [alg] + ([uniform(path)] if alg.kind == "robots" else [])
    for a in variants:
        product = build_product(lshape, a)
        model, init = naive_product(lshape, a)
        mine = as_naive(product)
        assert (int(product.free_state[0]), product.mode_names(0)) == init
        assert set(mine) == set(model)
        for key, dists in model.items():
            assert mine[key] == sorted(dists, key=sorted), key
        # every distribution sums to exactly 1
        sums = np.bincount(product.ent_act, weights=product.ent_num, minlength=len(product.act_src))
        assert np.all(sums == product.denominator)


def test_patrol_on_the_u_shape_equals_naive():
    lts = load_lts(EXAMPLES / "ushape.json")
    alg = load_algorithm(EXAMPLES / "algorithms" / "patrol.toml")
    product = build_product(lts, alg)
    model, _ = naive_product(lts, alg)
    assert set(as_naive(product)) == set(model)


def test_uniform_scheduler_without_ambiguity_is_a_dtmc(lshape):
    product = build_product(lshape, uniform(EXAMPLES / "algorithms" / "sweep_cw.toml"))
    assert product.is_dtmc
    # two robots always enabled: each moves with probability exactly 1/2
    assert {product.prob(e) for e in range(len(product.ent_act))} == {Fraction(1, 2)}


def tiny_lts():
    """One robot; from state 0 a clockwise move can end in 1 (covering) or 2 (not): geometric ambiguity."""
    trans = [(0, 0, 1), (0, 0, 2), (0, 1, 3), (1, 0, 0), (1, 1, 0), (2, 0, 0), (2, 1, 0), (3, 0, 0), (3, 1, 0)]
    labels = np.zeros((4, 3), dtype=bool)
    labels[:, 0] = True
    labels[1, 1] = True
    seqs = (("p1", "r1", "p2", "p3"), ("p1", "p2", "r1", "p3"), ("p1", "p2", "p3", "r1"), ("r1", "p1", "p2", "p3"))
    return LTS(polygon=(("0", "0"), ("1", "0"), ("0", "1")), robots=(("0", "0"),), names=("r1",), policy="free",
               actions=("r1_cw", "r1_ccw"), propositions=("connectivity", "covering", "deadlock"), sequences=seqs,
               labels=labels, robot_edges=np.zeros((4, 1)), robot_intervals=np.arange(4).reshape(4, 1),
               witnesses=((("0", "0"),),) * 4, initial=0, transitions=np.array(trans))


WALK = {"schema": "lts2smv-algorithm/1", "name": "walk",
        "robots": {"default": {"initial": "w", "modes": {"w": ["when true -> cw 1/2 | ccw 1/2"]}}}}


def test_adversarial_geometry_gives_pmin_below_pmax():
    """Hand computation: a cw draw (1/2) lands on covering only if the adversary lets it."""
    lts = tiny_lts()
    product = build_product(lts, parse_algorithm(WALK, "walk"))
    model, init = naive_product(lts, parse_algorithm(WALK, "walk"))
    targets = {k for k in model if k[0] == 1}
    assert bounded_reach(model, targets, 1, True)[init] == Fraction(1, 2)
    assert bounded_reach(model, targets, 1, False)[init] == 0
    # within 3 steps: 1/2 at step 1, else back at 0 after step 2 and 1/2 again: 3/4; the adversary can always avoid it
    assert bounded_reach(model, targets, 3, True)[init] == Fraction(3, 4)
    assert bounded_reach(model, targets, 3, False)[init] == 0
    # state 0 has two actions: the two exit tuples (1 or 2 for the cw draw, 3 for ccw)
    assert np.count_nonzero(product.act_src == 0) == 2
    assert not product.is_dtmc


def test_halt_gives_labelled_deadlocks(lshape):
    alg = parse_algorithm({"schema": "lts2smv-algorithm/1", "name": "stop",
                           "robots": {"default": {"initial": "go", "modes": {
                               "go": ["when covering -> cw goto stop", "when true -> ccw"],
                               "stop": ["when true -> halt"]}}}}, "stop")
    warnings = []
    product = build_product(lshape, alg, warn=warnings.append)
    lts = product_lts(product)
    dead = lts.holds("deadlock")
    both_stopped = lts.holds("r1_mode_stop") & lts.holds("r2_mode_stop")
    assert np.array_equal(dead, both_stopped) and dead.any()
    assert warnings and "deadlock" in warnings[0]
    idle = lts.actions.index("idle")
    loops = lts.transitions[lts.transitions[:, 1] == idle]
    assert np.array_equal(np.sort(loops[:, 0]), np.flatnonzero(dead)) and np.all(loops[:, 0] == loops[:, 2])
    assert not (lts.holds("enabled_r1") & lts.holds("r1_mode_stop")).any()


def test_missing_rule_is_reported_with_the_observation(lshape):
    alg = parse_algorithm({"schema": "lts2smv-algorithm/1", "name": "partial",
                           "robots": {"default": {"initial": "a", "modes": {"a": ["when covering -> cw"]}}}}, "partial.toml")
    with pytest.raises(InputError) as err:
        build_product(lshape, alg)
    msg = str(err.value)
    assert msg.startswith("partial.toml: robots.default.modes.a: no rule matches the observation of robot r")
    assert "!covering" in msg and "edge = " in msg and "next_is " in msg and "\n" not in msg


def test_controller_that_never_moves_is_an_error(lshape):
    alg = parse_algorithm({"schema": "lts2smv-algorithm/1", "name": "lazy",
                           "robots": {"default": {"initial": "a", "modes": {"a": ["when true -> stay"]}}}}, "lazy.toml")
    with pytest.raises(InputError, match="no robot ever moves"):
        build_product(lshape, alg)


def test_unknown_robot_table_is_an_error(lshape):
    alg = parse_algorithm({"schema": "lts2smv-algorithm/1", "name": "x",
                           "robots": {"r9": {"initial": "a", "modes": {"a": ["when true -> cw"]}}}}, "x.toml")
    with pytest.raises(InputError, match="no robot 'r9'"):
        build_product(lshape, alg)


def test_guard_naming_unknown_robot_is_an_error(lshape):
    alg = parse_algorithm({"schema": "lts2smv-algorithm/1", "name": "x",
                           "robots": {"default": {"initial": "a", "modes": {"a": ["when sees r7 -> cw", "when true -> ccw"]}}}}, "x.toml")
    with pytest.raises(InputError, match=r"x.toml: robots.default.modes.a rule 1 at column 6: unknown robot 'r7'"):
        build_product(lshape, alg)


def test_cache_round_trip_and_corruption(tmp_path, lshape):
    alg = EXAMPLES / "algorithms" / "bounce.toml"
    warnings = []
    first = load_product(LSHAPE, alg, cache_dir=tmp_path, warn=warnings.append)
    files = list(tmp_path.glob("*.npz"))
    assert len(files) == 1
    second = load_product(LSHAPE, alg, cache_dir=tmp_path, warn=warnings.append)
    fresh = load_product(LSHAPE, alg, use_cache=False)
    for a, b in ((first, second), (first, fresh)):
        assert np.array_equal(a.lts.transitions, b.lts.transitions)
        assert np.array_equal(a.lts.labels, b.lts.labels)
        assert list(a.lts.sequences) == list(b.lts.sequences)
        assert list(a.lts.witnesses) == list(b.lts.witnesses)
    assert not [w for w in warnings if "rebuilding" in w]
    # corrupt: truncated file -> rebuilt, replaced, never trusted
    data = files[0].read_bytes()
    files[0].write_bytes(data[: len(data) // 2])
    third = load_product(LSHAPE, alg, cache_dir=tmp_path, warn=warnings.append)
    assert any("rebuilding" in w for w in warnings)
    assert np.array_equal(third.lts.transitions, first.lts.transitions)
    with zipfile.ZipFile(files[0]) as zf, zipfile.ZipFile(io.BytesIO(data)) as was:  # zip timestamps aside
        assert {i.filename: zf.read(i) for i in zf.infolist()} == {i.filename: was.read(i) for i in was.infolist()}
    # a valid file under another key (another system) is not used
    key = files[0].stem
    other = tmp_path / ("0" * 64 + ".npz")
    files[0].rename(other)
    assert cache.load(other, "0" * 64, {"polygon": [], "names": []}) is None
    assert cache.load(other, key, {"polygon": [list(p) for p in lshape.polygon], "names": list(lshape.names)}) is not None


def test_python_plugin_gives_the_same_product_as_the_file(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(Path(__file__).parent))
    file_ = load_product(LSHAPE, EXAMPLES / "algorithms" / "bounce.toml", use_cache=False)
    plug = load_product(LSHAPE, "bounce_plugin:Bounce", use_cache=False)
    assert np.array_equal(file_.lts.transitions, plug.lts.transitions)
    assert np.array_equal(file_.lts.labels, plug.lts.labels)
    with pytest.raises(InputError, match=r"bounce_plugin:Broken.*move 'jump' is not one of"):
        load_product(LSHAPE, "bounce_plugin:Broken", use_cache=False)
    with pytest.raises(InputError, match="cannot load the plugin"):
        load_product(LSHAPE, "bounce_plugin:Nothing", use_cache=False)
