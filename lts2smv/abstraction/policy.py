"""Navigation algorithms: which moves are enabled in a state (built-in and plugin policies)."""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import MappingProxyType
from typing import Callable, Mapping

from lts2smv.errors import InputError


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
    """A built-in name or ``package.module:function``."""
    if spec in BUILTIN:
        return BUILTIN[spec]
    if ":" not in spec:
        raise InputError(f"--policy {spec!r}: unknown policy; use free, cw, ccw or package.module:function")
    module_name, _, func_name = spec.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as err:
        raise InputError(f"--policy {spec!r}: cannot import module {module_name!r} ({err}); check PYTHONPATH") from err
    func = getattr(module, func_name, None)
    if not callable(func):
        raise InputError(f"--policy {spec!r}: module {module_name!r} has no function {func_name!r}")
    return func
