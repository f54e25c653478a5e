"""The public Python API: each verb of the command line as one function.

The command line calls these same library functions, so a script and a shell session get the
same LTSs, files and verdicts.
"""
from __future__ import annotations

from pathlib import Path
from typing import Iterable, Sequence

from lts2smv.abstraction.build import build_lts
from lts2smv.abstraction.count import count_states as _count_with_events
from lts2smv.abstraction.events import compute_events
from lts2smv.checking.checkers import Result
from lts2smv.checking.checkers import check as _check
from lts2smv.choices import DEFAULT_ENCODING, DOT_MAX_STATES
from lts2smv.exporting.formats import export as _export
from lts2smv.lts import LTS
from lts2smv.properties import Property, parse_property
from lts2smv.system import RobotSystem, load_system
from lts2smv.validating.sampling import Report
from lts2smv.validating.sampling import validate as _validate

__all__ = ["build_lts", "check", "count_states", "draw", "export", "load_system", "properties_of", "validate"]


def _system(system: RobotSystem | str | Path) -> RobotSystem:
    return system if isinstance(system, RobotSystem) else load_system(system, require_robots=False)


def count_states(system: RobotSystem | str | Path, k: int, *, workers: int = 1) -> int:
    """Number of states of the free system of ``system``'s polygon with ``k`` labelled robots."""
    return _count_with_events(compute_events(_system(system)), k, workers=workers)


def properties_of(lts: LTS, *, ltl: Iterable[str] = (), ctl: Iterable[str] = (), invar: Iterable[str] = ()) -> list[Property]:
    """Parse property texts against the propositions of ``lts`` (LTL, CTL, invariants, in that order)."""
    kinds = (("ltl", ltl), ("ctl", ctl), ("invar", invar))
    return [parse_property(text, kind, lts.propositions) for kind, texts in kinds for text in texts]


def export(lts: LTS, fmt: str, out: str | Path, *, ltl: Iterable[str] = (), ctl: Iterable[str] = (), invar: Iterable[str] = (),
           fair: bool = False, encoding: str = DEFAULT_ENCODING, max_states: int = DOT_MAX_STATES) -> dict[Path, int]:
    """Write ``lts`` as ``fmt`` (nusmv, prism, prism-lang, drn, aut, dot); return {path: bytes written}."""
    props = properties_of(lts, ltl=ltl, ctl=ctl, invar=invar)
    return _export(lts, fmt, Path(out), props, fair=fair, max_states=max_states, encoding=encoding)


def check(lts: LTS, *, ltl: Iterable[str] = (), ctl: Iterable[str] = (), invar: Iterable[str] = (),
          backends: Sequence[str] = ("storm",), fair: bool = False, timeout: float | None = None) -> list[Result]:
    """Model-check properties of ``lts`` with the real checkers; one Result per property and backend."""
    return _check(lts, properties_of(lts, ltl=ltl, ctl=ctl, invar=invar), backends, fair=fair, timeout=timeout)


def validate(lts: LTS, *, samples: int = 10_000, steps: int = 10_000, seed: int = 0, workers: int | None = None) -> Report:
    """Check ``lts`` against independent exact geometry on random configurations and motions."""
    return _validate(lts, samples=samples, steps=steps, seed=seed, workers=workers)


def draw(system: RobotSystem | str | Path, out: str | Path, *, lts: LTS | None = None, state: int = 0,
         size: tuple[int, int] | None = None) -> None:
    """Draw the system (or one state of ``lts``) to a PNG, SVG or PDF file."""
    from lts2smv.pictures import draw as drawing, picture  # lazy: matplotlib only when drawing

    system = _system(system)
    pic = picture.picture(system) if lts is None else picture.state_picture(system, lts, state)
    drawing.render(pic, out, size)
