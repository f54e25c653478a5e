"""Properties written in the checkers' syntax: NuSMV specifications, PRISM and Storm property strings."""
from __future__ import annotations

from lts2smv.exporting.identifiers import IdentifierMap
from lts2smv.properties import Bin, Const, Ctl, CtlUntil, Not, Prop, Property, Temporal, Until, is_propositional


def _smv(f, ids: IdentifierMap) -> str:
    if isinstance(f, Prop):
        return ids[f.name]
    if isinstance(f, Const):
        return "TRUE" if f.value else "FALSE"
    if isinstance(f, Not):
        return f"!{_smv(f.arg, ids)}"
    if isinstance(f, Bin):
        return f"({_smv(f.left, ids)} {f.op} {_smv(f.right, ids)})"
    if isinstance(f, Temporal):
        return f"({f.op} {_smv(f.arg, ids)})"
    if isinstance(f, Until):
        return f"({_smv(f.left, ids)} U {_smv(f.right, ids)})"
    if isinstance(f, Ctl):
        return f"({f.op} {_smv(f.arg, ids)})"
    if isinstance(f, CtlUntil):
        return f"{f.quant} [ {_smv(f.left, ids)} U {_smv(f.right, ids)} ]"
    raise TypeError(f)


def ltl_as_ctl(f):
    """The CTL or invariant form of an LTL formula when one is known to be equivalent, else None.

    With a total transition relation: ``G p`` ≡ ``AG p`` (an invariant), ``F p`` ≡ ``AF p``,
    ``G F p`` ≡ ``AG AF p`` and ``G (p -> F q)`` ≡ ``AG (p -> AF q)`` for propositional p, q.
    """
    if isinstance(f, Temporal) and f.op == "G" and is_propositional(f.arg):
        return ("invar", f.arg)
    if isinstance(f, Temporal) and f.op == "F" and is_propositional(f.arg):
        return ("ctl", Ctl("AF", f.arg))
    if isinstance(f, Temporal) and f.op == "G" and isinstance(f.arg, Temporal) and f.arg.op == "F" and is_propositional(f.arg.arg):
        return ("ctl", Ctl("AG", Ctl("AF", f.arg.arg)))
    if (
        isinstance(f, Temporal) and f.op == "G" and isinstance(f.arg, Bin) and f.arg.op == "->"
        and is_propositional(f.arg.left) and isinstance(f.arg.right, Temporal) and f.arg.right.op == "F"
        and is_propositional(f.arg.right.arg)
    ):
        return ("ctl", Ctl("AG", Bin("->", f.arg.left, Ctl("AF", f.arg.right.arg))))
    return None


def to_nusmv(prop: Property, ids: IdentifierMap, translate: bool = True) -> tuple[str, str]:
    """(section, formula) for the .smv file: section is INVARSPEC, CTLSPEC or LTLSPEC."""
    kind, formula = prop.kind, prop.formula
    if kind == "ltl" and translate:
        alt = ltl_as_ctl(formula)
        if alt is not None:
            kind, formula = alt
    if kind == "ctl" and isinstance(formula, Ctl) and formula.op == "AG" and is_propositional(formula.arg) and translate:
        kind, formula = "invar", formula.arg
    section = {"invar": "INVARSPEC", "ctl": "CTLSPEC", "ltl": "LTLSPEC"}[kind]
    return section, _strip(_smv(formula, ids))


def prism_syntax(f, ids: IdentifierMap, storm: bool) -> str:
    """PRISM (storm=False) or Storm (storm=True) syntax of a formula; labels are quoted."""
    r = lambda g: prism_syntax(g, ids, storm)
    if isinstance(f, Prop):
        return f'"{ids[f.name]}"'
    if isinstance(f, Const):
        return "true" if f.value else "false"
    if isinstance(f, Not):
        return f"!{r(f.arg)}"
    if isinstance(f, Bin):
        if f.op in ("&", "|"):
            return f"({r(f.left)} {f.op} {r(f.right)})"
        if f.op == "->":
            return f"({r(f.left)} => {r(f.right)})" if not storm else f"(!{r(f.left)} | {r(f.right)})"
        a, b = r(f.left), r(f.right)
        return f"({a} <=> {b})" if not storm else f"(({a} & {b}) | (!{a} & !{b}))"
    if isinstance(f, Temporal):
        return f"{f.op} {r(f.arg)}"
    if isinstance(f, Until):
        return f"({r(f.left)} U {r(f.right)})"
    if isinstance(f, Ctl):
        q, op = f.op[0], f.op[1]
        return f"({_quant(q, storm)} [ {op} {r(f.arg)} ])"
    if isinstance(f, CtlUntil):
        return f"({_quant(f.quant, storm)} [ {r(f.left)} U {r(f.right)} ])"
    raise TypeError(f)


def _strip(text: str) -> str:
    """Drop one pair of outer parentheses when they enclose the whole text."""
    if not (text.startswith("(") and text.endswith(")")):
        return text
    depth = 0
    for i, ch in enumerate(text):
        depth += ch == "("
        depth -= ch == ")"
        if depth == 0 and i < len(text) - 1:
            return text
    return text[1:-1]


def _quant(q: str, storm: bool) -> str:
    if not storm:
        return q
    return "Pmax>0" if q == "E" else "Pmin>=1"


def to_prism(prop: Property, ids: IdentifierMap) -> str:
    """PRISM property: CTL as written with ``E [ ]``/``A [ ]``, LTL and invariants under ``A [ ]``."""
    if prop.kind == "ctl":
        return _strip(prism_syntax(prop.formula, ids, storm=False))
    body = prop.formula if prop.kind == "ltl" else Temporal("G", prop.formula)
    return f"A [ {prism_syntax(body, ids, storm=False)} ]"


def to_storm(prop: Property, ids: IdentifierMap) -> str:
    """Storm property: ``Pmax>0 [ φ ]`` for exists and ``Pmin>=1 [ φ ]`` for all paths."""
    if prop.kind == "ctl":
        return _strip(prism_syntax(prop.formula, ids, storm=True))
    body = prop.formula if prop.kind == "ltl" else Temporal("G", prop.formula)
    return f"Pmin>=1 [ {prism_syntax(body, ids, storm=True)} ]"
