"""The one mapping from LTS names (actions, propositions, robots) to safe model identifiers.

Rules, applied to a whole namespace at once so the result is injective and deterministic:
1. a name that is already ``[A-Za-z][A-Za-z0-9_]*`` and not reserved keeps its spelling;
2. any other name has each character outside ``[A-Za-z0-9_]`` replaced by ``_``, gets ``n_`` in
   front when it does not start with a letter, and ``_`` appended while it is reserved;
3. a name from rule 2 that collides with one already taken gets ``_2``, ``_3``, … appended.
Rule-1 names are placed first, so a legal name never changes because of another name.
Reserved words are compared case-insensitively.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from types import MappingProxyType
from typing import Iterable, Mapping

_LEGAL = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_BAD_CHAR = re.compile(r"[^A-Za-z0-9_]")

NUSMV_KEYWORDS = frozenset(
    """
    MODULE DEFINE MDEFINE CONSTANTS VAR IVAR FROZENVAR INIT TRANS INVAR SPEC CTLSPEC LTLSPEC PSLSPEC
    COMPUTE NAME INVARSPEC FAIRNESS JUSTICE COMPASSION ISA ASSIGN CONSTRAINT SIMPWFF CTLWFF LTLWFF
    PSLWFF COMPWFF IN MIN MAX MIRROR PRED PREDICATES process array of boolean integer real word
    word1 bool signed unsigned extend resize sizeof uwconst swconst EX AX EF AF EG AG E F O G H X Y
    Z A U S V T BU EBF ABF EBG ABG case esac mod next init union in xor xnor self TRUE FALSE count
    toint
    """.split()
)
PRISM_KEYWORDS = frozenset(
    """
    A bool clock const ctmc C double dtmc E endinit endinvariant endmodule endplayer endrewards
    endsystem false formula filter func F global G init invariant I int label max mdp min module X
    nondeterministic observable observables of Pmax Pmin P partial player pomdp popta probabilistic
    prob pta rate rewards Rmax Rmin R S smg stochastic system true U W deadlock
    """.split()
)
# Names the exporters use for their own variables, modules and labels.
INTERNAL = frozenset({"state", "move", "mover", "main", "robots", "s"})

RESERVED = {
    "nusmv": frozenset(w.lower() for w in NUSMV_KEYWORDS | INTERNAL),
    "prism": frozenset(w.lower() for w in PRISM_KEYWORDS | INTERNAL),
    "any": frozenset(w.lower() for w in NUSMV_KEYWORDS | PRISM_KEYWORDS | INTERNAL),
}


@dataclass(frozen=True, slots=True)
class IdentifierMap:
    """A name → identifier mapping for one namespace; ``ident[name]`` and ``name_of(ident)``."""

    forward: Mapping[str, str]
    backward: Mapping[str, str]

    def __getitem__(self, name: str) -> str:
        return self.forward[name]

    def name_of(self, ident: str) -> str:
        return self.backward[ident]


def _sanitise(name: str, reserved: frozenset[str]) -> str:
    out = _BAD_CHAR.sub("_", name)
    if not out[:1].isalpha() or not out[:1].isascii():
        out = "n_" + out
    while out.lower() in reserved:
        out += "_"
    return out


def identifier_map(names: Iterable[str], dialect: str = "any") -> IdentifierMap:
    """Map distinct names to distinct legal identifiers of ``dialect`` (nusmv, prism or any)."""
    names = list(names)
    if len(set(names)) != len(names):
        dupes = sorted({n for n in names if names.count(n) > 1})
        raise ValueError(f"duplicate names {dupes}")
    reserved = RESERVED[dialect]
    forward: dict[str, str] = {}
    taken: set[str] = set()
    for name in names:
        if _LEGAL.fullmatch(name) and name.lower() not in reserved:
            forward[name] = name
            taken.add(name.lower())
    for name in names:
        if name in forward:
            continue
        base = _sanitise(name, reserved)
        candidate, k = base, 1
        while candidate.lower() in taken:
            k += 1
            candidate = f"{base}_{k}"
        forward[name] = candidate
        taken.add(candidate.lower())
    ordered = {n: forward[n] for n in names}
    return IdentifierMap(MappingProxyType(ordered), MappingProxyType({v: k for k, v in ordered.items()}))


