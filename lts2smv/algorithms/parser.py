"""Reading an algorithm file (TOML or JSON, schema lts2smv-algorithm/1) into checked value types.

No code runs: the file is data. Every mistake raises InputError with one line naming the file,
the item (controller, mode, rule number), the column in the rule and the fix.
"""
from __future__ import annotations

import json
import re
import tomllib
from fractions import Fraction
from pathlib import Path

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from lts2smv.errors import InputError
from lts2smv.algorithms.model import (KINDS, SCHEDULERS, SCHEMA, Algorithm, Bin, Choice, Const, Controller, Not,
                    Obs, Rule, atoms)

_GRAMMAR = r"""
?start: rule
rule: "when" g_or "->" choices
choices: choice ("|" choice)*
choice: ROBOTREF? MOVE PROB? goto?   -> move
      | "halt"                       -> halt
goto: "goto" NAME
?g_or: g_and | g_or "|" g_and        -> or_op
?g_and: g_not | g_and "&" g_not      -> and_op
?g_not: "!" g_not                    -> not_
      | g_atom
?g_atom: "true"                      -> true_
       | "false"                     -> false_
       | "(" i_iff ")"
       | obs
?i_iff: i_imp | i_iff "<->" i_imp    -> iff_
?i_imp: g_or | g_or "->" i_imp       -> imp_
obs: NAME? SEES NAME                 -> sees
   | (NAME ".")? ATTR "=" (INT | NAME) -> attr
   | (NAME ".")? SIDE (KIND | NAME)  -> side
   | "mode" "=" NAME                 -> mode
   | "at" ESCAPED_STRING             -> at
   | NAME                            -> label
SEES.2: /(sees|seen_by)(?![A-Za-z0-9_])/
ATTR.2: /(edge|interval)(?![A-Za-z0-9_])/
SIDE.2: /(next_is|prev_is)(?![A-Za-z0-9_])/
KIND.2: /(vertex|projection|robot)(?![A-Za-z0-9_])/
MOVE.2: /(cw|ccw|stay)(?![A-Za-z0-9_])/
ROBOTREF.3: /[A-Za-z][A-Za-z0-9_]*(?=\s+(cw|ccw|stay)(?![A-Za-z0-9_]))/
PROB: /[0-9]+(\/[0-9]+|\.[0-9]+)?/
INT: /[0-9]+/
NAME: /[A-Za-z][A-Za-z0-9_]*/
%import common.ESCAPED_STRING
%import common.WS
%ignore WS
"""

_PARSER = Lark(_GRAMMAR, parser="lalr", lexer="contextual")
KEYWORDS = frozenset("when halt goto true false sees seen_by edge interval next_is prev_is mode at vertex projection robot cw ccw stay default central".split())
_IDENT = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
TOP_KEYS = {"schema", "name", "description", "kind", "scheduler", "robots", "central"}
CONTROLLER_KEYS = {"initial", "modes"}
GLOBAL_LABELS = ("connectivity", "covering")


class _RuleError(Exception):
    def __init__(self, message: str, column: int):
        super().__init__(message)
        self.column = column


@v_args(inline=True)
class _Build(Transformer):
    def rule(self, guard, choices):
        return guard, choices

    def choices(self, *items):
        return tuple(items)

    def move(self, *parts):
        robot = prob = goto = None
        move = None
        for p in parts:
            if isinstance(p, Token) and p.type == "ROBOTREF":
                robot = (str(p), p.column)
            elif isinstance(p, Token) and p.type == "MOVE":
                move = (str(p), p.column)
            elif isinstance(p, Token) and p.type == "PROB":
                prob = (str(p), p.column)
            else:
                goto = p
        return ("move", robot, move, prob, goto)

    def halt(self):
        return ("halt",)

    def goto(self, name):
        return (str(name), name.column)

    def or_op(self, a, b):
        return Bin("|", a, b)

    def and_op(self, a, b):
        return Bin("&", a, b)

    def iff_(self, a, b):
        return Bin("<->", a, b)

    def imp_(self, a, b):
        return Bin("->", a, b)

    def not_(self, a):
        return Not(a)

    def true_(self):
        return Const(True)

    def false_(self):
        return Const(False)

    def sees(self, *parts):
        subject = str(parts[0]) if len(parts) == 3 else None
        first = parts[0]
        return Obs("sees", subject, str(parts[-1]), first.column)

    def attr(self, *parts):
        subject = str(parts[0]) if len(parts) == 3 else None
        value = parts[-1]
        if value.type != "INT":
            raise _RuleError(f"{parts[-2]} = needs a number, got {str(value)!r}", value.column)
        return Obs(str(parts[-2]), subject, int(value), parts[0].column)

    def side(self, *parts):
        subject = str(parts[0]) if len(parts) == 3 else None
        return Obs(str(parts[-2]), subject, str(parts[-1]), parts[0].column)

    def mode(self, name):
        return Obs("mode", None, str(name), name.column)

    def at(self, text):
        seq = tuple(json.loads(str(text)).split())
        return Obs("at", None, seq, text.column)

    def label(self, name):
        return Obs("label", None, str(name), name.column)


def _prob(text: str, column: int) -> Fraction:
    value = Fraction(text)
    if not 0 < value <= 1:
        raise _RuleError(f"probability {text} is not in (0, 1]", column)
    return value


def parse_rule(text: str, kind: str, modes: tuple[str, ...]) -> tuple[object, tuple[Choice, ...]]:
    """Parse one rule string; raise _RuleError(message, column) on any problem."""
    try:
        guard, raw = _Build().transform(_PARSER.parse(text))
    except UnexpectedEOF:
        raise _RuleError("the rule ends too early (expected 'when GUARD -> CHOICE | …')", len(text) + 1) from None
    except UnexpectedCharacters as err:
        raise _RuleError(f"unexpected character {text[err.pos_in_stream]!r}", err.column) from None
    except UnexpectedToken as err:
        if err.token.type == "$END":
            raise _RuleError("the rule ends too early (expected 'when GUARD -> CHOICE | …')", len(text) + 1) from None
        raise _RuleError(f"unexpected {str(err.token)!r}", err.column) from None
    except UnexpectedInput as err:  # pragma: no cover - other lark input errors
        raise _RuleError("syntax error", getattr(err, "column", 0)) from None
    except Exception as err:  # lark wraps errors raised in the transformer
        inner = getattr(err, "orig_exc", None)
        if isinstance(inner, _RuleError):
            raise inner from None
        raise
    for atom in atoms(guard):
        if kind == "robots" and atom.subject is not None:
            raise _RuleError(f"'{atom.subject}' names a robot, but observations of a per-robot controller are its own "
                             f"(write '{atom.what} …' without the robot, or use kind = \"central\")", atom.column)
        if kind == "central" and atom.subject is None and atom.what not in ("mode", "label", "at"):
            raise _RuleError(f"a central controller must say whose observation '{atom.what}' is (e.g. 'r1 {atom.what} …' "
                             f"or 'r1.{atom.what} …')", atom.column)
        if atom.what == "mode" and atom.arg not in modes:
            raise _RuleError(f"unknown mode {atom.arg!r}; modes: {', '.join(modes)}", atom.column)
        if atom.what == "label" and atom.arg in KEYWORDS:
            raise _RuleError(f"{atom.arg!r} is a keyword, not an observation", atom.column)
        if atom.what == "label" and atom.arg not in GLOBAL_LABELS and not atom.arg.startswith("see_"):
            raise _RuleError(f"unknown observation {atom.arg!r}; observations: sees R, seen_by R, edge = N, interval = N, "
                             f"next_is K, prev_is K, mode = M, at \"SEQUENCE\", connectivity, covering, see_R_S", atom.column)
    if len(raw) == 1 and raw[0][0] == "halt":
        return guard, ()
    choices = []
    for item in raw:
        if item[0] == "halt":
            raise _RuleError("'halt' must be the only choice of its rule", 0)
        _, robot, (move, mcol), prob, goto = item
        if kind == "central" and robot is None:
            raise _RuleError(f"a central controller's choice names the robot that moves (e.g. 'r1 {move}')", mcol)
        if kind == "robots" and robot is not None:
            raise _RuleError(f"'{robot[0]}' names a robot; a per-robot controller moves its own robot ('{move}')", robot[1])
        if goto is not None and goto[0] not in modes:
            raise _RuleError(f"unknown mode {goto[0]!r} after goto; modes: {', '.join(modes)}", goto[1])
        choices.append(Choice(robot[0] if robot else None, move,
                              _prob(*prob) if prob else None, goto[0] if goto else None))
    given = [c.prob is not None for c in choices]
    if any(given) and not all(given):
        raise _RuleError("give a probability to every choice of the rule or to none (none: nondeterministic)", 0)
    if all(given):
        total = sum(c.prob for c in choices)
        if total != 1:
            raise _RuleError(f"the probabilities sum to {total}, not exactly 1", 0)
    return guard, tuple(choices)


def _fail(source: str, item: str, message: str) -> InputError:
    return InputError(f"{source}: {item}: {message}")


def _controller(source: str, where: str, table, kind: str) -> Controller:
    if not isinstance(table, dict):
        raise _fail(source, where, "must be a table with 'initial' and 'modes'")
    extra = sorted(set(table) - CONTROLLER_KEYS)
    if extra:
        raise _fail(source, where, f"unknown key {extra[0]!r}; allowed: initial, modes")
    modes_table = table.get("modes")
    if not isinstance(modes_table, dict) or not modes_table:
        raise _fail(source, f"{where}.modes", "missing or empty; give a table mode name -> list of rules")
    modes = tuple(modes_table)
    for m in modes:
        if not _IDENT.match(m) or m in KEYWORDS:
            raise _fail(source, f"{where}.modes.{m}", "a mode name is an identifier [A-Za-z][A-Za-z0-9_]* and not a keyword; rename it")
    initial = table.get("initial")
    if initial not in modes:
        raise _fail(source, f"{where}.initial", f"{initial!r} is not one of the modes {', '.join(modes)}; name the initial mode")
    all_rules = []
    for m in modes:
        texts = modes_table[m]
        if not isinstance(texts, list) or not texts or not all(isinstance(t, str) for t in texts):
            raise _fail(source, f"{where}.modes.{m}", "must be a non-empty list of rule strings 'when GUARD -> CHOICE | …'")
        rules = []
        for i, text in enumerate(texts, start=1):
            item = f"{where}.modes.{m} rule {i}"
            try:
                guard, choices = parse_rule(text, kind, modes)
            except _RuleError as err:
                col = f" at column {err.column}" if err.column else ""
                raise _fail(source, item, f"{err}{col} in {text!r}") from None
            rules.append(Rule(guard, choices, text, item))
        all_rules.append(tuple(rules))
    return Controller(initial, modes, tuple(all_rules), where)


def parse_algorithm(data, source: str) -> Algorithm:
    """Check the structure of a decoded algorithm file and parse every rule."""
    if not isinstance(data, dict):
        raise InputError(f"{source}: an algorithm file is a table (TOML) or an object (JSON)")
    if data.get("schema") != SCHEMA:
        raise _fail(source, "schema", f"is {data.get('schema')!r}; write schema = \"{SCHEMA}\"")
    extra = sorted(set(data) - TOP_KEYS)
    if extra:
        raise _fail(source, extra[0], f"unknown key; allowed: {', '.join(sorted(TOP_KEYS))}")
    name = data.get("name")
    if not isinstance(name, str) or not _IDENT.match(name):
        raise _fail(source, "name", "missing or not an identifier [A-Za-z][A-Za-z0-9_]*")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise _fail(source, "description", "must be a string")
    kind = data.get("kind", "robots")
    if kind not in KINDS:
        raise _fail(source, "kind", f"{kind!r}; use \"robots\" or \"central\"")
    scheduler = data.get("scheduler", "nondeterministic")
    if scheduler not in SCHEDULERS:
        raise _fail(source, "scheduler", f"{scheduler!r}; use \"nondeterministic\" or \"uniform\"")
    if kind == "central":
        if "robots" in data:
            raise _fail(source, "robots", "a central controller has one [central] table, no [robots.*] tables")
        if "scheduler" in data:
            raise _fail(source, "scheduler", "a central controller picks the robot itself; remove the scheduler")
        controllers = (("central", _controller(source, "central", data.get("central"), kind)),)
    else:
        if "central" in data:
            raise _fail(source, "central", "only for kind = \"central\"")
        robots = data.get("robots")
        if not isinstance(robots, dict) or not robots:
            raise _fail(source, "robots", "missing; give [robots.default] or one [robots.NAME] table per robot")
        controllers = []
        for key, table in robots.items():
            if not _IDENT.match(key):
                raise _fail(source, f"robots.{key}", "a robot name is an identifier")
            controllers.append((key, _controller(source, f"robots.{key}", table, kind)))
        controllers = tuple(controllers)
    return Algorithm(source, name, description, kind, scheduler, controllers)


def load_algorithm(path: Path | str) -> Algorithm:
    """Read and parse an algorithm file (``.json`` as JSON, anything else as TOML)."""
    path = Path(path)
    source = str(path)
    try:
        raw = path.read_bytes()
    except OSError as err:
        raise InputError(f"{source}: cannot read the algorithm file ({err.strerror}); check the path") from err
    try:
        if path.suffix == ".json":
            data = json.loads(raw.decode("utf-8"))
        else:
            data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as err:
        raise InputError(f"{source}: not UTF-8 text at byte {err.start}; save the file as UTF-8") from err
    except json.JSONDecodeError as err:
        raise InputError(f"{source}: line {err.lineno} column {err.colno}: invalid JSON ({err.msg}); fix the syntax") from err
    except tomllib.TOMLDecodeError as err:
        raise InputError(f"{source}: invalid TOML ({err}); fix the syntax") from err
    return parse_algorithm(data, source)
