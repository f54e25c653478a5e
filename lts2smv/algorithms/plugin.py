"""Python controller classes (``--algorithm package.module:Class``): arbitrary code, documented as such.

The class is instantiated once per robot, ``Class(robot_name, robot_names)``, and must provide
``modes()``, ``initial_mode()`` and ``choices(mode, obs)`` returning a list of
``(move, next_mode, probability or None)``. It is called once per (free state, robot, mode), and
its answers become the same rule tables a file's rules give, so the product is built the same way.
Any exception, ``sys.exit`` or bad answer is one InputError naming the plugin.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from lts2smv.errors import InputError
from lts2smv.algorithms.model import MOVES, Algorithm, Choice, Const, Controller, Rule
from lts2smv.algorithms.observations import PROJECTION, VERTEX, ObservationTable


@dataclass(frozen=True, slots=True)
class Observation:
    """What a plugin controller sees in one state (the same facts as the file observations)."""

    robot: str
    sees: frozenset[str]
    edge: int          # 1-based
    interval: int
    next_is: str       # "vertex", "projection" or a robot name
    prev_is: str
    connectivity: bool
    covering: bool


def _load_class(spec: str):
    where = f"--algorithm {spec!r}"
    module_name, _, attr = spec.partition(":")
    try:
        obj = importlib.import_module(module_name)
        for part in attr.split("."):
            obj = getattr(obj, part)
    except SystemExit as err:
        raise InputError(f"{where}: importing the plugin called sys.exit({err.code!r}); remove it") from None
    except Exception as err:  # noqa: BLE001 - plugin code may raise anything
        raise InputError(f"{where}: cannot load the plugin ({type(err).__name__}: {err}); check PYTHONPATH and the name") from None
    if not callable(obj):
        raise InputError(f"{where}: {attr!r} is not a class")
    return obj


def _call(where: str, func, *args):
    try:
        return func(*args)
    except SystemExit as err:
        raise InputError(f"{where}: the plugin called sys.exit({err.code!r}); a plugin must return, not exit") from None
    except Exception as err:  # noqa: BLE001
        raise InputError(f"{where}: the plugin raised {type(err).__name__}: {' '.join(str(err).split())[:160]}; fix the plugin") from None


def _choices(where: str, answer, modes) -> tuple[Choice, ...]:
    try:
        items = list(answer)
        out = []
        for move, goto, prob in items:
            if move not in MOVES:
                raise ValueError(f"move {move!r} is not one of {', '.join(MOVES)}")
            if goto not in modes:
                raise ValueError(f"next mode {goto!r} is not one of {', '.join(modes)}")
            out.append(Choice(None, move, None if prob is None else Fraction(prob), goto))
    except (TypeError, ValueError) as err:
        raise InputError(f"{where}: bad answer from choices() ({err}); return a list of (move, next_mode, probability or None)") from None
    given = [c.prob is not None for c in out]
    if any(given) and (not all(given) or sum(c.prob for c in out) != 1 or any(not 0 < c.prob <= 1 for c in out)):
        raise InputError(f"{where}: probabilities must be given for all choices or none, each in (0, 1], summing to exactly 1")
    return tuple(out)


def plugin_algorithm(spec: str, table: ObservationTable) -> tuple[Algorithm, list[np.ndarray]]:
    """The plugin as an Algorithm (one rule per distinct answer) and its per-mode rule tables."""
    cls = _load_class(spec)
    names = table.names
    kinds = table.neighbour_kinds()
    label = lambda v: "vertex" if v == VERTEX else "projection" if v == PROJECTION else names[v]
    conn, cov = table.label("connectivity"), table.label("covering")
    controllers, tables = [], []
    for r, name in enumerate(names):
        where = f"--algorithm {spec!r} (robot {name})"
        inst = _call(where, cls, name, tuple(names))
        modes = tuple(_call(where, inst.modes))
        initial = _call(where, inst.initial_mode)
        if not modes or initial not in modes:
            raise InputError(f"{where}: modes() must be non-empty and contain initial_mode() {initial!r}")
        rules: dict[tuple, int] = {}
        arr = np.full((len(modes), table.size), -1, dtype=np.int16)
        sees = [table.sees(r, o) for o in range(len(names))]
        for s in range(table.size):
            obs = Observation(name, frozenset(names[o] for o in range(len(names)) if o != r and sees[o][s]),
                              int(table.lts.robot_edges[s, r]) + 1, int(table.lts.robot_intervals[s, r]),
                              label(kinds[s, r, 0]), label(kinds[s, r, 1]), bool(conn[s]), bool(cov[s]))
            for m, mode in enumerate(modes):
                chs = _choices(where, _call(where, inst.choices, mode, obs), modes)
                arr[m, s] = rules.setdefault(chs, len(rules))
        ordered = sorted(rules, key=rules.get)
        rule_objs = tuple(Rule(Const(True), chs, f"plugin answer {i}", f"plugin {spec} answer {i}") for i, chs in enumerate(ordered))
        controllers.append((name, Controller(initial, modes, tuple(rule_objs for _ in modes), f"plugin {spec}")))
        tables.append(arr)
    alg = Algorithm(f"--algorithm {spec}", spec.replace(":", "_").replace(".", "_"), f"Python plugin {spec}", "robots",
                    "nondeterministic", tuple(controllers))
    return alg, tables
