"""Exact numbers: parsing coordinates into Fractions and printing them back."""
from __future__ import annotations

import re
from fractions import Fraction

_DECIMAL = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$")
_RATIO = re.compile(r"^[+-]?\d+\s*/\s*[+-]?\d+$")
# Size limits of one exact number, checked before any arithmetic: a longer number is certainly
# a mistake, and "1e100000000" would otherwise take minutes to expand.
MAX_DIGITS = 1000
MAX_EXPONENT = 1000
_TOO_BIG = f"too large: at most {MAX_DIGITS} digits and exponent at most {MAX_EXPONENT} in absolute value"


def _check_size(text: str) -> None:
    mantissa, _, exponent = text.lower().partition("e")
    if sum(c.isdigit() for c in mantissa) > MAX_DIGITS or len(exponent) > 8 or (exponent and abs(int(exponent)) > MAX_EXPONENT):
        raise ValueError(_TOO_BIG)


def parse_number(value: object) -> Fraction:
    """Read a JSON integer, decimal string, fraction string or float as an exact Fraction.

    A float is taken as the exact decimal it prints as (``0.1`` is 1/10), never as its
    binary value. Raises ValueError with a short reason on anything else.
    """
    if isinstance(value, bool):
        raise ValueError("a boolean is not a coordinate")
    if isinstance(value, int):
        if value.bit_length() > MAX_DIGITS * 10 // 3:
            raise ValueError(_TOO_BIG)
        return Fraction(value)
    if isinstance(value, float):
        if value != value or value in (float("inf"), float("-inf")):
            raise ValueError("not a finite number")
        return Fraction(repr(value))
    if isinstance(value, str):
        text = value.strip()
        if len(text) > 3 * MAX_DIGITS:
            raise ValueError(_TOO_BIG)
        if _DECIMAL.fullmatch(text):
            _check_size(text)
            return Fraction(text)
        if _RATIO.fullmatch(text):
            _check_size(text)
            num, den = (part.strip() for part in text.split("/"))
            if int(den) == 0:
                raise ValueError("zero denominator")
            return Fraction(int(num), int(den))
    raise ValueError("not a number (use an integer, a decimal string like \"0.25\" or a fraction like \"5/2\")")


def format_number(value: Fraction) -> str:
    """Print a Fraction exactly: ``3``, ``-1/2``."""
    if value.denominator == 1:
        return str(value.numerator)
    return f"{value.numerator}/{value.denominator}"
