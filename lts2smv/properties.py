"""Temporal-logic properties: one small syntax, parsed with lark (exporting.formulas writes them for the checkers).

Syntax (binding from loosest to tightest): ``<->``, ``->`` (right-associative), ``|``, ``&``,
``U`` (right-associative), then the prefix operators ``!``, ``X F G`` and ``EX EF EG AX AF AG``.
``E[ φ U ψ ]`` and ``A[ φ U ψ ]`` are CTL until. Atoms: a proposition name, a proposition in double
quotes (for names that are not plain identifiers), ``true``, ``false``, ``( φ )``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

import numpy as np
from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from lts2smv.errors import PropertyError

KINDS = ("ltl", "ctl", "invar")

_GRAMMAR = r"""
?start: iff
?iff: imp | iff "<->" imp -> iff_
?imp: or_ | or_ "->" imp -> imp_
?or_: and_ | or_ "|" and_ -> or_op
?and_: until | and_ "&" until -> and_op
?until: unary | unary "U" until -> until_
?unary: "!" unary -> not_
      | TEMP unary -> temporal
      | CTLOP unary -> ctl
      | QUANT "[" b_iff "U" b_iff "]" -> ctl_until
      | atom
?atom: NAME -> prop
     | ESCAPED_STRING -> qprop
     | "true" -> true_
     | "false" -> false_
     | "(" iff ")"
?b_iff: b_imp | b_iff "<->" b_imp -> iff_
?b_imp: b_or | b_or "->" b_imp -> imp_
?b_or: b_and | b_or "|" b_and -> or_op
?b_and: unary | b_and "&" unary -> and_op
TEMP.2: /[XFG](?![A-Za-z0-9_])/
CTLOP.2: /[EA][XFG](?![A-Za-z0-9_])/
QUANT.2: /[EA](?=\s*\[)/
NAME: /[A-Za-z_][A-Za-z0-9_]*/
%import common.ESCAPED_STRING
%import common.WS
%ignore WS
"""


@dataclass(frozen=True, slots=True)
class Prop:
    name: str
    column: int = field(default=0, compare=False)


@dataclass(frozen=True, slots=True)
class Const:
    value: bool


@dataclass(frozen=True, slots=True)
class Not:
    arg: object


@dataclass(frozen=True, slots=True)
class Bin:
    """``op`` is one of ``& | -> <->``."""

    op: str
    left: object
    right: object


@dataclass(frozen=True, slots=True)
class Temporal:
    """LTL ``X F G`` (op) on one argument."""

    op: str
    arg: object


@dataclass(frozen=True, slots=True)
class Until:
    left: object
    right: object


@dataclass(frozen=True, slots=True)
class Ctl:
    """CTL ``EX EF EG AX AF AG`` (op is two letters) on one argument."""

    op: str
    arg: object


@dataclass(frozen=True, slots=True)
class CtlUntil:
    """``E[ left U right ]`` or ``A[ left U right ]``."""

    quant: str
    left: object
    right: object


@v_args(inline=True)
class _Build(Transformer):
    def prop(self, tok: Token):
        return Prop(str(tok), tok.column)

    def qprop(self, tok: Token):
        return Prop(str(tok)[1:-1].replace('\\"', '"').replace("\\\\", "\\"), tok.column)

    def true_(self):
        return Const(True)

    def false_(self):
        return Const(False)

    def not_(self, a):
        return Not(a)

    def temporal(self, op, a):
        return Temporal(str(op), a)

    def ctl(self, op, a):
        return Ctl(str(op), a)

    def ctl_until(self, q, a, b):
        return CtlUntil(str(q), a, b)

    def until_(self, a, b):
        return Until(a, b)

    def and_op(self, a, b):
        return Bin("&", a, b)

    def or_op(self, a, b):
        return Bin("|", a, b)

    def imp_(self, a, b):
        return Bin("->", a, b)

    def iff_(self, a, b):
        return Bin("<->", a, b)


# The transformer runs inside the LALR parser (no recursion over the tree), so any depth parses;
# the translators (exporting.formulas) recurse, hence the explicit limit on the formula's nesting depth.
_PARSER = Lark(_GRAMMAR, parser="lalr", lexer="contextual", propagate_positions=False, transformer=_Build())
MAX_DEPTH = 250
MAX_LENGTH = 100_000


@dataclass(frozen=True, slots=True)
class Property:
    """A parsed property: its kind (ltl, ctl, invar), the source text and the formula tree."""

    kind: str
    text: str
    formula: object


def _children(f) -> tuple:
    if isinstance(f, (Not, Temporal, Ctl)):
        return (f.arg,)
    if isinstance(f, (Bin, Until, CtlUntil)):
        return (f.left, f.right)
    return ()


def walk(f) -> Iterable:
    """Every node of a formula, parents before children."""
    stack = [f]
    while stack:
        node = stack.pop()
        yield node
        stack.extend(reversed(_children(node)))


def depth(f) -> int:
    """Nesting depth of a formula (an atom has depth 1), computed without recursion."""
    best, stack = 0, [(f, 1)]
    while stack:
        node, d = stack.pop()
        best = max(best, d)
        stack.extend((c, d + 1) for c in _children(node))
    return best


def _short(text: str, limit: int = 80) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def is_propositional(f) -> bool:
    return all(isinstance(n, (Prop, Const, Not, Bin)) for n in walk(f))


def _is_state_formula(f) -> bool:
    """CTL: every LTL operator must sit directly under a path quantifier (here: none allowed)."""
    if isinstance(f, (Prop, Const)):
        return True
    if isinstance(f, (Temporal, Until)):
        return False
    return all(_is_state_formula(c) for c in _children(f))


def parse_property(text: str, kind: str, propositions: Iterable[str], where: str | None = None) -> Property:
    """Parse one property of ``kind``; raise PropertyError with the column on any problem."""
    where = where or f"--{kind} {_short(text)!r}"
    if kind not in KINDS:
        raise PropertyError(f"{where}: unknown property kind {kind!r}; use one of {', '.join(KINDS)}")
    if len(text) > MAX_LENGTH:
        raise PropertyError(f"{where}: the formula has {len(text)} characters, more than {MAX_LENGTH}; split it into several properties")
    try:
        formula = _PARSER.parse(text)
    except UnexpectedEOF as err:
        raise PropertyError(f"{where}: syntax error at column {len(text) + 1}: the formula ends too early") from err
    except UnexpectedCharacters as err:
        raise PropertyError(f"{where}: syntax error at column {err.column}: unexpected character {text[err.pos_in_stream]!r}") from err
    except UnexpectedToken as err:
        if err.token.type == "$END":
            raise PropertyError(f"{where}: syntax error at column {len(text) + 1}: the formula ends too early") from err
        raise PropertyError(f"{where}: syntax error at column {err.column}: unexpected {str(err.token)!r}") from err
    except UnexpectedInput as err:  # pragma: no cover - other lark input errors
        raise PropertyError(f"{where}: syntax error at column {getattr(err, 'column', '?')}") from err
    deep = depth(formula)
    if deep > MAX_DEPTH:
        raise PropertyError(f"{where}: the formula nests {deep} operators deep, more than {MAX_DEPTH}; split it into several properties")
    known = set(propositions)
    for node in walk(formula):
        if isinstance(node, Prop) and node.name not in known:
            raise PropertyError(
                f"{where}: unknown proposition {node.name!r} at column {node.column}; known: {', '.join(sorted(known))}"
            )
    has_ctl = any(isinstance(n, (Ctl, CtlUntil)) for n in walk(formula))
    if kind == "ltl" and has_ctl:
        raise PropertyError(f"{where}: an LTL property cannot use the path quantifiers E/A; pass it with --ctl")
    if kind == "ctl" and not _is_state_formula(formula):
        raise PropertyError(f"{where}: in CTL every X, F, G, U needs a path quantifier (EX, AF, E[ U ], …); or pass it with --ltl")
    if kind == "invar" and not is_propositional(formula):
        raise PropertyError(f"{where}: an invariant is a formula without temporal operators, e.g. 'covering | connectivity'")
    return Property(kind, text, formula)


def parse_spec_file(text: str, propositions: Iterable[str], path: str) -> list[Property]:
    """Lines ``ltl: φ``, ``ctl: φ``, ``invar: φ``; ``#`` starts a comment, blank lines are skipped."""
    props = list(propositions)
    out = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip() if '"' not in raw else raw.strip()
        if not line or line.startswith("#"):
            continue
        kind, sep, body = line.partition(":")
        kind = kind.strip().lower()
        if not sep or kind not in KINDS:
            raise PropertyError(f"{path}:{number}: expected 'ltl: …', 'ctl: …' or 'invar: …', got {raw.strip()!r}")
        out.append(parse_property(body.strip(), kind, props, where=f"{path}:{number}"))
    return out


def display(f) -> str:
    """The formula in this module's own syntax, fully parenthesised (names as in the LTS)."""
    if isinstance(f, Prop):
        return f.name if _plain(f.name) else '"' + f.name.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(f, Const):
        return "true" if f.value else "false"
    if isinstance(f, Not):
        return f"!{display(f.arg)}"
    if isinstance(f, Bin):
        return f"({display(f.left)} {f.op} {display(f.right)})"
    if isinstance(f, Temporal):
        return f"{f.op} {display(f.arg)}"
    if isinstance(f, Until):
        return f"({display(f.left)} U {display(f.right)})"
    if isinstance(f, Ctl):
        return f"{f.op} {display(f.arg)}"
    return f"{f.quant}[ {display(f.left)} U {display(f.right)} ]"


_OPERATOR_WORDS = {"X", "F", "G", "U", "E", "A", "EX", "EF", "EG", "AX", "AF", "AG", "true", "false"}


def _plain(name: str) -> bool:
    import re

    return bool(re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name)) and name not in _OPERATOR_WORDS


def evaluate(f, lts):
    """Boolean vector over the states of an LTS: where the propositional formula ``f`` holds."""
    if isinstance(f, Prop):
        return lts.holds(f.name).copy()
    if isinstance(f, Const):
        return np.full(lts.num_states, f.value, dtype=bool)
    if isinstance(f, Not):
        return ~evaluate(f.arg, lts)
    if isinstance(f, Bin):
        a, b = evaluate(f.left, lts), evaluate(f.right, lts)
        return {"&": a & b, "|": a | b, "->": ~a | b, "<->": a == b}[f.op]
    raise TypeError(f"not propositional: {f!r}")
