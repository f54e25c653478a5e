"""Real NuSMV and Storm against the mini checker: verdicts agree, counterexamples are real paths.

Skipped only when a tool is absent and LTS2SMV_REQUIRE_CHECKERS is unset; with it set (CI) a
missing tool fails the test.
"""
import pytest

import mini_checker as mc
from lts2smv.checking.checkers import run_nusmv, run_storm
from lts2smv.properties import parse_property

from checker_tools import need_nusmv, need_storm
from regen_golden import SYSTEMS, random_lts

BATTERY = [
    ("ltl", "G F covering"), ("ltl", "F G covering"), ("ltl", "G connectivity"), ("ltl", "F covering"),
    ("ltl", "G (covering -> F connectivity)"), ("ltl", "X X covering"), ("ltl", "!covering U connectivity"),
    ("ltl", "G (covering -> X !covering)"), ("ltl", "F G deadlock | G F connectivity"),
    ("ctl", "AG EF covering"), ("ctl", "EF deadlock"), ("ctl", "EG connectivity"), ("ctl", "AF covering"),
    ("ctl", "E[ connectivity U covering ]"), ("ctl", "A[ !deadlock U covering ]"), ("ctl", "AX EX covering"),
    ("ctl", "AG (covering -> AF connectivity)"),
    ("invar", "connectivity | covering"), ("invar", "!deadlock"),
]

MODELS = [(name, make) for name, make in SYSTEMS.items()] + [(f"random{seed}", lambda seed=seed: random_lts(7, seed, degree=2)) for seed in range(6)]


def battery(lts):
    return [parse_property(text, kind, lts.propositions) for kind, text in BATTERY]


def assert_real_counterexample(lts, result):
    """Every step is an LTS transition from the initial state; an LTL lasso really violates the formula."""
    trace = result.trace
    assert trace is not None, f"no counterexample for failing {result.prop.text}"
    assert trace.steps[0].state == lts.initial and trace.steps[0].action is None
    edges = {(s, lts.actions[a], d) for s, a, d in lts.transitions.tolist()}
    for prev, step in zip(trace.steps, trace.steps[1:]):
        assert (prev.state, step.action, step.state) in edges
    if trace.loop is not None:
        assert trace.steps[-1].state == trace.steps[trace.loop].state
        if result.prop.kind == "ltl":
            g = mc.Graph(lts)
            states = [s.state for s in trace.steps[:-1]]
            assert not mc.holds_on_lasso(g, result.prop.formula, states, trace.loop)


@pytest.mark.parametrize("name, make", MODELS, ids=[m[0] for m in MODELS])
def test_nusmv_storm_and_mini_checker_agree(name, make):
    need_nusmv()
    need_storm()
    lts = make()
    props = battery(lts)
    expected = [mc.check(lts, p) for p in props]
    runs = {
        "nusmv flat": run_nusmv(lts, props, encoding="flat"),
        "nusmv flat LTL": run_nusmv(lts, props, translate=False, encoding="flat"),
        "nusmv factored": run_nusmv(lts, props, encoding="factored"),
        "nusmv factored LTL": run_nusmv(lts, props, translate=False, encoding="factored"),
        "storm": run_storm(lts, props),
        "storm LTL": run_storm(lts, props, translate=False),
        "storm prism-lang": run_storm(lts, props, via="prism"),
    }
    for i, (p, want) in enumerate(zip(props, expected)):
        got = {how: results[i].holds for how, results in runs.items()}
        assert got == dict.fromkeys(runs, want), f"{name}: {p.kind} {p.text}: expected {want}, got {got}"
    assert False in expected and True in expected  # the battery has failing and holding properties
    for how, results in runs.items():
        if how.startswith("nusmv"):
            for r in results:
                if not r.holds:
                    assert_real_counterexample(lts, r)


def test_fair_runs_restrict_to_paths_where_every_robot_moves():
    need_nusmv()
    lts = SYSTEMS["two2"]()
    # only r1 moves into the deadlock state 5, which then idles forever: an unfair path
    props = [parse_property("F G deadlock", "ltl", lts.propositions), parse_property("G F !deadlock", "ltl", lts.propositions)]
    for encoding in ("flat", "factored"):
        plain = run_nusmv(lts, props, encoding=encoding)
        fair = run_nusmv(lts, props, fair=True, encoding=encoding)
        assert [r.holds for r in plain] == [False, False], encoding
        assert [r.holds for r in fair] == [False, True], encoding


def test_nusmv_failure_is_a_checker_error(tmp_path):
    from lts2smv.errors import CheckerError

    fake = tmp_path / "NuSMV"
    fake.write_text("#!/bin/sh\necho broken >&2\nexit 3\n")
    fake.chmod(0o755)
    lts = SYSTEMS["square1"]()
    with pytest.raises(CheckerError, match=r"NuSMV failed \(exit 3\)"):
        run_nusmv(lts, battery(lts)[:1], binary=str(fake))


def test_trace_file_carries_the_system_and_is_read_back(tmp_path):
    """``--trace-out`` writes the system (polygon, robots, names), so ``show --trace`` can check it."""
    import json

    from lts2smv.checking.checkers import trace_records, write_traces
    from lts2smv.pictures.traces import parse_trace
    from lts2smv.system import parse_system

    need_nusmv()
    lts = SYSTEMS["two2"]()
    results = run_nusmv(lts, [parse_property("G connectivity", "ltl", lts.propositions)])
    path = tmp_path / "trace.json"
    write_traces(lts, trace_records(lts, results), path)
    doc = json.loads(path.read_text())
    assert doc["system"] == lts.system_dict()
    assert doc["traces"][0]["steps"][0]["state"] == lts.initial
    system = parse_system({k: v for k, v in doc["system"].items() if k != "policy"}, "two2")
    trace = parse_trace(doc, str(path), system)
    assert len(trace.steps) == len(doc["traces"][0]["steps"])
