"""Navigation algorithms: which moves are enabled in a state (built-in and plugin policies)."""
from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Callable, Mapping, Sequence

from lts2smv.errors import InputError
from lts2smv.plugins import call_plugin, load_plugin


@dataclass(frozen=True, slots=True)
class StateView:
    """What a policy may look at: read-only facts about one state."""

    names: tuple[str, ...]
    order: tuple[str, ...]  # robot names in clockwise order from p1
    edges: Mapping[str, int]  # 1-based edge number: edge i runs from p_i to p_{i+1}
    intervals: Mapping[str, int]
    sees: Mapping[tuple[str, str], bool]
    labels: frozenset[str]


Policy = Callable[[StateView], "set[str] | list[str] | tuple[str, ...]"]


def free(view: StateView) -> set[str]:
    return {f"{r}_{d}" for r in view.names for d in ("cw", "ccw")}


def cw(view: StateView) -> set[str]:
    return {f"{r}_cw" for r in view.names}


def ccw(view: StateView) -> set[str]:
    return {f"{r}_ccw" for r in view.names}


BUILTIN: Mapping[str, Policy] = MappingProxyType({"free": free, "cw": cw, "ccw": ccw})


def resolve_policy(spec: str) -> Policy:
    """A built-in name or ``package.module:function`` (a plugin: arbitrary code, see plugins.py)."""
    if spec in BUILTIN:
        return BUILTIN[spec]
    if ":" not in spec:
        raise InputError(f"--policy {spec!r}: unknown policy; use free, cw, ccw or package.module:function")
    return load_plugin(spec, "--policy")


def _move_set(moves: Sequence[str]) -> Callable[[object], frozenset[str]]:
    """The check of a policy's return value: a set, list or tuple of known move names."""
    known = frozenset(moves)

    def check(value: object) -> frozenset[str]:
        if isinstance(value, (str, bytes)) or not isinstance(value, (set, frozenset, list, tuple)):
            raise ValueError(f"a policy returns a set, list or tuple of moves like {{{moves[0]!r}}}, not a value of type {type(value).__name__}")
        for move in value:
            if not isinstance(move, str):
                raise ValueError(f"the move {move!r} is of type {type(move).__name__}, not a move name")
            if move not in known:
                raise ValueError(f"unknown move {move!r}; moves are {', '.join(moves)}")
        return frozenset(value)

    return check


def enabled_moves(decide: Policy, spec: str, view: StateView, moves: Sequence[str]) -> frozenset[str]:
    """The moves the policy enables in ``view``; a built-in policy is trusted, a plugin checked."""
    if spec in BUILTIN:
        return frozenset(decide(view))
    return call_plugin(decide, spec, view, option="--policy", check=_move_set(moves))
