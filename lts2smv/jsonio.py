"""The one strict JSON reader of input files: UTF-8, no duplicate keys, bounded numbers and nesting."""
from __future__ import annotations

import json
from pathlib import Path

from lts2smv.errors import InputError
from lts2smv.geometry.exact import MAX_DIGITS


class _JsonLimit(ValueError):
    """A JSON document breaks one of the reader's limits (duplicate key, huge integer)."""


def _no_duplicates(pairs: list[tuple[str, object]]) -> dict:
    out: dict = {}
    for key, value in pairs:
        if key in out:
            raise _JsonLimit(f"the key {json.dumps(key)} appears twice in one object; keep one")
        out[key] = value
    return out


def _bounded_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_DIGITS:
        raise _JsonLimit(f"an integer of {len(text.lstrip('-'))} digits; numbers have at most {MAX_DIGITS} digits")
    return int(text)


def decode_json(data: bytes, source: str) -> object:
    """Decode JSON bytes strictly: UTF-8 (a leading BOM is allowed), no duplicate keys,
    integers of at most MAX_DIGITS digits, bounded nesting; any problem is one InputError."""
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        hint = "it looks like UTF-16" if data[:2] in (b"\xff\xfe", b"\xfe\xff") or b"\x00" in data[:4] else f"byte {data[err.start]:#04x} at offset {err.start}"
        raise InputError(f"{source}: not UTF-8 text ({hint}); save the file as UTF-8") from None
    try:
        return json.loads(text, object_pairs_hook=_no_duplicates, parse_int=_bounded_int)
    except json.JSONDecodeError as err:
        raise InputError(f"{source}: not valid JSON at line {err.lineno} column {err.colno} ({err.msg})") from None
    except _JsonLimit as err:
        raise InputError(f"{source}: {err}") from None
    except RecursionError:
        raise InputError(f"{source}: JSON nested too deeply; a system or LTS file nests a few levels only") from None


def read_json(path: Path | str) -> object:
    """A JSON file's content; an unreadable or malformed file is one InputError line."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as err:
        raise InputError(f"{path}: cannot read the file ({err.strerror}); check the path") from None
    return decode_json(data, str(path))
