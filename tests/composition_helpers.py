"""Shared by the open-world and synthesis tests: a small system with geometric nondeterminism,
explicit products built in the test itself, and NuSMV / Storm runs of hand-written models."""
from __future__ import annotations

import re
import subprocess
from functools import lru_cache
from pathlib import Path

import numpy as np

from lts2smv.abstraction.build import build_lts
from lts2smv.checking.checkers import _unlimited_stack, find_nusmv
from lts2smv.lts import LTS
from lts2smv.system import parse_system

from checker_tools import need_nusmv, need_storm  # noqa: F401  (re-exported for the tests)
from repo_paths import POLYGONS, ROOT  # noqa: F401  (ROOT re-exported for the tests)

FIG1B = POLYGONS / "fig1b.json"


@lru_cache(maxsize=None)
def fig1b() -> LTS:
    """Polygon (b) of Table 1 with two robots: 626 states, 36 moves with several first exits."""
    import json

    return build_lts(parse_system(json.loads(FIG1B.read_text()), str(FIG1B)))


def explicit_product(lts: LTS, controller, initial_mode, extra_props: dict) -> LTS:
    """The product of ``lts`` with ``controller(state, mode) -> [(move or 'stay', next mode)]``,
    reachable part, as an LTS with actions ('stay',) + lts.actions; labels: the free labels plus
    ``extra_props[name](mode)``."""
    actions = ("stay",) + tuple(lts.actions)
    succ: dict[tuple[int, int], list[int]] = {}
    for s, a, d in lts.transitions.tolist():
        succ.setdefault((s, a + 1), []).append(d)
    index = {(lts.initial, initial_mode): 0}
    order = [(lts.initial, initial_mode)]
    trans = []
    i = 0
    while i < len(order):
        s, m = order[i]
        for move, m2 in controller(s, m):
            a = actions.index(move)
            for d in ([s] if move == "stay" else succ.get((s, a), [])):
                key = (d, m2)
                if key not in index:
                    index[key] = len(order)
                    order.append(key)
                trans.append((i, a, index[key]))
        i += 1
    n = len(order)
    props = tuple(lts.propositions) + tuple(extra_props)
    labels = np.zeros((n, len(props)), dtype=bool)
    for j, (s, m) in enumerate(order):
        labels[j, :len(lts.propositions)] = lts.labels[s]
        for q, f in enumerate(extra_props.values()):
            labels[j, len(lts.propositions) + q] = f(m)
    k = len(lts.names)
    return LTS(
        polygon=lts.polygon, robots=lts.robots, names=lts.names, policy="test-product", actions=actions,
        propositions=props, sequences=tuple(lts.sequences[s] for s, _ in order), labels=labels,
        robot_edges=np.array([lts.robot_edges[s] for s, _ in order]).reshape(n, k),
        robot_intervals=np.full((n, k), -1), witnesses=tuple(lts.witnesses[s] for s, _ in order),
        initial=0, transitions=np.array(trans).reshape(-1, 3),
    )


_SPEC = re.compile(r"^-- (?:specification|invariant) .* is (true|false)$")


def run_nusmv_file(model: Path, names: list[str]) -> tuple[list[bool], int]:
    """Check the named specs of ``model`` in that order; (verdicts, number of reachable states)."""
    cmds = model.with_suffix(".cmds")
    lines = ["set on_failure_script_quits 1", "go", "print_reachable_states"]
    lines += [f"check_ltlspec -P {n}" for n in names] + ["quit"]
    cmds.write_text("\n".join(lines) + "\n")
    proc = subprocess.run([find_nusmv(), "-source", cmds.name, model.name], cwd=model.parent, stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=300, preexec_fn=_unlimited_stack)
    assert proc.returncode == 0, proc.stderr + proc.stdout
    verdicts = [m.group(1) == "true" for m in map(_SPEC.match, proc.stdout.splitlines()) if m]
    reach = re.search(r"reachable states: (\d+)", proc.stdout)
    assert len(verdicts) == len(names) and reach, proc.stdout
    return verdicts, int(reach.group(1))


def run_storm_file(model: Path, formulas: list[str]) -> tuple[list[bool], int]:
    """Build ``model`` (PRISM language) with Storm and check ``formulas``; (verdicts, states)."""
    import stormpy

    program = stormpy.parse_prism_program(str(model))
    props = stormpy.parse_properties(";".join(formulas), program)
    built = stormpy.build_model(program, props)
    init = built.initial_states[0]
    return [bool(stormpy.model_checking(built, p, only_initial_states=True)[init]) for p in props], built.nr_states
