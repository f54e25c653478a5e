"""Synthesis goals: ``G p``, ``F q``, ``G p & F q``, ``G F q``, ``G p & G F q`` over the labels."""
from __future__ import annotations

from dataclasses import dataclass

from lts2smv.errors import PropertyError
from lts2smv.properties import Bin, Property, Temporal, display, evaluate, is_propositional, parse_property  # noqa: F401 (evaluate: used by strategy, fair)

GOAL_FORMS = "G p, F q, G p & F q, G F q or G p & G F q (p, q without temporal operators)"


@dataclass(frozen=True, slots=True)
class Goal:
    """``safe``: the p of G p (None: none); ``reach``: the q of F q; ``recur``: the q of G F q."""

    text: str
    prop: Property
    safe: object | None
    reach: object | None
    recur: object | None


def _conjuncts(f) -> list:
    if isinstance(f, Bin) and f.op == "&":
        return _conjuncts(f.left) + _conjuncts(f.right)
    return [f]


def parse_goal(text: str, propositions, where: str = "--goal") -> Goal:
    """Parse ``text`` as an LTL formula and match it against the supported goal forms."""
    prop = parse_property(text, "ltl", propositions, where=f"{where} {text!r}")
    safe, reach, recur = [], [], []
    for part in _conjuncts(prop.formula):
        if isinstance(part, Temporal) and is_propositional(part.arg) and part.op in ("G", "F"):
            (safe if part.op == "G" else reach).append(part.arg)
        elif (isinstance(part, Temporal) and part.op == "G" and isinstance(part.arg, Temporal)
              and part.arg.op == "F" and is_propositional(part.arg.arg)):
            recur.append(part.arg.arg)
        else:
            raise PropertyError(f"{where} {text!r}: the part {display(part)} is not a supported goal; use {GOAL_FORMS}")
    if len(safe) > 1 or len(reach) > 1 or len(recur) > 1 or (reach and recur):
        raise PropertyError(f"{where} {text!r}: at most one G p and one F q or G F q; use {GOAL_FORMS} (combine with & inside p)")
    return Goal(text, prop, safe[0] if safe else None, reach[0] if reach else None, recur[0] if recur else None)
