"""The shipped examples built by the real builder: export, check, agree across checkers."""

import pytest

import mini_checker as mc
from lts2smv.checking.checkers import run_nusmv, run_storm
from lts2smv.choices import FORMATS
from lts2smv.exporting.formats import export
from lts2smv.properties import parse_property

from checker_tools import need_nusmv, need_storm
from test_checkers import assert_real_counterexample
from repo_paths import ROOT as REPO_ROOT

EXAMPLES = REPO_ROOT / "examples"
SMALL = ["lshape.json"]

PROPS = [
    ("ltl", "G F covering"), ("ltl", "F G connectivity"), ("ltl", "G (covering -> F !covering)"), ("ltl", "G connectivity"),
    ("ltl", "X (covering U !connectivity)"),
    ("ctl", "AG EF covering"), ("ctl", "EF !connectivity"), ("ctl", "EG covering"), ("ctl", "AF !covering"),
    ("ctl", "E[ covering U !connectivity ]"), ("ctl", "EF deadlock"), ("invar", "connectivity | covering"),
]


def load(name):
    from lts2smv.abstraction.build import load_lts

    return load_lts(EXAMPLES / name)


@pytest.mark.parametrize("name", SMALL)
def test_every_format_exports(name, tmp_path):
    lts = load(name)
    props = [parse_property(t, k, lts.propositions) for k, t in PROPS]
    for fmt in FORMATS:
        for path in export(lts, fmt, tmp_path / f"m.{fmt}", props):
            assert path.stat().st_size > 0


@pytest.mark.parametrize("name", SMALL)
def test_examples_agree(name):
    need_nusmv()
    need_storm()
    lts = load(name)
    props = [parse_property(t, k, lts.propositions) for k, t in PROPS]
    g = mc.Graph(lts)
    nusmv = run_nusmv(lts, props)
    nusmv_raw = run_nusmv(lts, props, translate=False)
    storm = run_storm(lts, props)
    storm_file = run_storm(lts, props, via="prism")
    verdicts = set()
    for p, a, b, c, d in zip(props, nusmv, nusmv_raw, storm, storm_file):
        assert a.holds == b.holds == c.holds == d.holds, f"{name}: {p.text}"
        if p.kind != "ltl":  # the lasso enumeration is too slow at this size; CTL is exact
            assert a.holds == mc.check(lts, p), f"{name}: {p.text}"
        verdicts.add(a.holds)
        for r in (a, b):
            if not r.holds:
                assert_real_counterexample(lts, r)
    assert verdicts == {True, False}
