"""The value types of a navigation algorithm: controllers, modes, guarded rules, choices, guards."""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

from lts2smv.properties import Bin, Const, Not  # noqa: F401  (guards share the property language's connectives)

SCHEMA = "lts2smv-algorithm/1"
MOVES = ("cw", "ccw", "stay")
KINDS = ("robots", "central")
SCHEDULERS = ("nondeterministic", "uniform")
TOKEN_KINDS = ("vertex", "projection", "robot")


# ---------------------------------------------------------------- guards

@dataclass(frozen=True, slots=True)
class Obs:
    """One observation atom.

    ``what`` is ``sees``, ``edge``, ``interval``, ``next_is``, ``prev_is``, ``mode``, ``label``
    (a global label such as ``covering``) or ``at`` (the whole boundary sequence). ``subject`` is
    the observing robot (None: the controller's own robot; always set in a central controller
    except for ``mode``, ``label`` and ``at``). ``arg`` is the robot, number, kind, mode, label or
    sequence the atom compares with. ``column`` is 1-based in the rule text.
    """

    what: str
    subject: str | None
    arg: object
    column: int = field(default=0, compare=False)


GLOBAL_OBS = ("label", "at")


def atoms(guard) -> list[Obs]:
    """Every observation atom of a guard, left to right."""
    if isinstance(guard, Obs):
        return [guard]
    if isinstance(guard, Not):
        return atoms(guard.arg)
    if isinstance(guard, Bin):
        return atoms(guard.left) + atoms(guard.right)
    return []


# ---------------------------------------------------------------- controllers

@dataclass(frozen=True, slots=True)
class Choice:
    """A move (of ``robot`` in a central controller, else of the controller's robot), its
    probability (None: nondeterministic) and the next mode (None: unchanged)."""

    robot: str | None
    move: str
    prob: Fraction | None
    goto: str | None


@dataclass(frozen=True, slots=True)
class Rule:
    """``when guard -> choices``; an empty ``choices`` is ``halt`` (the robot is blocked)."""

    guard: object
    choices: tuple[Choice, ...]
    text: str
    where: str  # e.g. "robots.default.modes.sweep[1]"

    @property
    def probabilistic(self) -> bool:
        return bool(self.choices) and self.choices[0].prob is not None


@dataclass(frozen=True, slots=True)
class Controller:
    """A finite-memory controller: modes in file order, each with its ordered rules."""

    initial: str
    modes: tuple[str, ...]
    rules: tuple[tuple[Rule, ...], ...]  # rules[i] are the rules of modes[i]
    where: str  # "robots.default", "robots.r2" or "central"

    def mode_index(self, mode: str) -> int:
        return self.modes.index(mode)


@dataclass(frozen=True, slots=True)
class Algorithm:
    """A parsed algorithm file; ``controllers`` maps a robot name, ``default`` or ``central``."""

    source: str
    name: str
    description: str
    kind: str
    scheduler: str
    controllers: tuple[tuple[str, Controller], ...]

    def controller_for(self, robot: str) -> Controller | None:
        table = dict(self.controllers)
        return table.get(robot, table.get("default"))
