"""The one place where the fixed option sets are named: export formats, NuSMV encodings, checkers.

Each set is an enum; ``choose`` checks a value against it once, with the one message every
command uses.
"""
from __future__ import annotations

from enum import StrEnum

from lts2smv.errors import InputError


class Format(StrEnum):
    NUSMV = "nusmv"
    PRISM = "prism"
    PRISM_LANG = "prism-lang"
    DRN = "drn"
    AUT = "aut"
    DOT = "dot"


class Encoding(StrEnum):
    AUTO = "auto"  # factored when it pays
    FACTORED = "factored"
    FLAT = "flat"


class Backend(StrEnum):
    NUSMV = "nusmv"
    STORM = "storm"
    PRISM = "prism"


FORMATS = tuple(f.value for f in Format)
ENCODINGS = tuple(e.value for e in Encoding)
BACKENDS = tuple(b.value for b in Backend)
DEFAULT_ENCODING = Encoding.AUTO.value
DOT_MAX_STATES = 1000


def choose(kind: type[StrEnum], value: str, what: str, error: type[Exception] = InputError, also: str = "") -> str:
    """``value`` if it names a member of ``kind``; otherwise ``error`` with the valid values."""
    if value in {m.value for m in kind}:
        return value
    raise error(f"{what} {value!r} is unknown; use one of {', '.join(m.value for m in kind)}{also}")
