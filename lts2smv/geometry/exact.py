"""Exact numbers: parsing coordinates into Fractions and printing them back."""
from __future__ import annotations

import re
from fractions import Fraction

_DECIMAL = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$")
_RATIO = re.compile(r"^[+-]?\d+\s*/\s*[+-]?\d+$")


def parse_number(value: object) -> Fraction:
    """Read a JSON integer, decimal string, fraction string or float as an exact Fraction.

    A float is taken as the exact decimal it prints as (``0.1`` is 1/10), never as its
    binary value. Raises ValueError with a short reason on anything else.
    """
    if isinstance(value, bool):
        raise ValueError("a boolean is not a coordinate")
    if isinstance(value, int):
        return Fraction(value)
    if isinstance(value, float):
        if value != value or value in (float("inf"), float("-inf")):
            raise ValueError("not a finite number")
        return Fraction(repr(value))
    if isinstance(value, str):
        text = value.strip()
        if _DECIMAL.match(text):
            return Fraction(text)
        if _RATIO.match(text):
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
