"""The NPZ LTS header read one list element at a time: small fields decoded, big lists handed over.

An ``.npz`` LTS keeps its sequences and witnesses (and certificates) as one JSON text, about
330 bytes per state; decoding it whole into Python lists needs about ten times that (the
fig1a, k = 3 LTS did not fit 8 GiB). Here the text is walked with ``json.JSONDecoder.raw_decode``
and every element of a big list goes to a callback with its span in the text, so a reader keeps
only what it needs: the spans (``LazyRows``: decoded again when asked, the text kept once) or
interned values (the validator's lean reader).
"""
from __future__ import annotations

import json
import re
from array import array
from typing import Callable

_SPACE = re.compile(r"[ \t\n\r]*")
_PLAIN = re.compile(r"[^\s]*")  # no whitespace: a compact element is its own json.dumps text

OnItem = Callable[[object, int, int], None]


def header_text(raw) -> str:
    """The header's JSON text from the header array's buffer (one copy, as a str)."""
    return str(memoryview(raw), "utf-8")


def walk_header(text: str, on_item: dict[str, OnItem], out: dict) -> dict:
    """The top-level JSON object of ``text``, filled into ``out`` as it is read; lists under the
    keys of ``on_item`` are handed over one element at a time, ``on_item[key](item, start, end)``
    with the element's span in ``text``, instead of being kept (``out`` gets their length)."""
    dec = json.JSONDecoder()
    i = _SPACE.match(text, 0).end()
    if text[i:i + 1] != "{":
        raise ValueError("the header must hold a JSON object")
    i += 1
    while True:
        i = _SPACE.match(text, i).end()
        if text[i:i + 1] == "}":
            return out
        key, i = dec.raw_decode(text, i)
        i = _SPACE.match(text, i).end()
        if text[i:i + 1] != ":":
            raise ValueError("malformed header")
        i = _SPACE.match(text, i + 1).end()
        if key in on_item and text[i:i + 1] == "[":
            i = _SPACE.match(text, i + 1).end()
            count = 0
            call = on_item[key]
            while text[i:i + 1] != "]":
                item, end = dec.raw_decode(text, i)
                call(item, i, end)
                count += 1
                i = _SPACE.match(text, end).end()
                if text[i:i + 1] == ",":
                    i = _SPACE.match(text, i + 1).end()
                elif text[i:i + 1] != "]":
                    raise ValueError(f"malformed list {key!r}")
            out[key] = count
            i += 1
        else:
            out[key], i = dec.raw_decode(text, i)
        i = _SPACE.match(text, i).end()
        if text[i:i + 1] == ",":
            i += 1
        elif text[i:i + 1] != "}":
            raise ValueError("malformed header")


class Spans:
    """Where each element of one header list is: ``record`` is the ``walk_header`` callback."""

    def __init__(self, check: Callable[[object, int], None]):
        self.check = check
        self.starts, self.ends = array("q"), array("q")

    def record(self, item, start: int, end: int) -> None:
        self.check(item, len(self.starts))
        self.starts.append(start)
        self.ends.append(end)

    def __len__(self) -> int:
        return len(self.starts)


class LazyRows:
    """Per-state values decoded from their span of the header text when asked (``TextRows`` parts)."""

    def __init__(self, text: str, spans: Spans, convert: Callable[[object], object]):
        self.text, self.convert = text, convert
        self.starts, self.ends = spans.starts, spans.ends

    def __len__(self) -> int:
        return len(self.starts)

    def value(self, i: int):
        return self.convert(json.loads(self.text[self.starts[i]:self.ends[i]]))

    def json(self, i: int) -> str:
        piece = self.text[self.starts[i]:self.ends[i]]
        if _PLAIN.fullmatch(piece) and piece.isascii():
            return piece
        return json.dumps(json.loads(piece), separators=(",", ":"), ensure_ascii=True)

    def batch(self, lo: int, hi: int) -> list[str]:
        return [self.json(i) for i in range(lo, hi)]


_SEQUENCES = b',"sequences":['
_CERTIFICATES = b'"certificates":'


def header_prefix(member, chunk: int = 1 << 24) -> tuple[dict | None, bool]:
    """One streaming pass over the header member (a file object past the .npy header): the small
    fields before the sequences (as lts2smv writes them first), decoded, and whether the header
    holds certificates. (None, True) when the text is not laid out that way: read it whole."""
    prefix = b""
    head = None
    tail = b""
    found = False
    while True:
        piece = member.read(chunk)
        if not piece:
            break
        if head is None:
            prefix += piece
            at = prefix.find(_SEQUENCES)
            if at >= 0:
                try:
                    head = json.loads(prefix[:at].decode("ascii") + "}")
                except (ValueError, UnicodeDecodeError):
                    return None, True
                if not isinstance(head, dict) or "witnesses" in head or "sequences" in head:
                    return None, True
                found = _CERTIFICATES in prefix[at:]
                prefix = b""
            elif len(prefix) > 1 << 26:
                return None, True
        elif not found:
            found = _CERTIFICATES in tail + piece
        tail = piece[-len(_CERTIFICATES):]
    return head, found


class Deferred:
    """A value computed on first use (the full header walk of a lazily read LTS), then kept."""

    def __init__(self, make: Callable[[], object]):
        self._make, self._value = make, None

    def get(self):
        if self._make is not None:
            self._value = self._make()
            self._make = None
        return self._value
