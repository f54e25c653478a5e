"""``export --open``: checks of the option combination, then lts2smv.open_world."""
from __future__ import annotations

from pathlib import Path

import typer

from lts2smv.errors import InputError


def export_open_cmd(source: Path, fmt: str, out: Path, policy: str, has_properties: bool, fair: bool, encoding, algorithm=None) -> None:
    from lts2smv.cli.models import _load
    from lts2smv.exporting.open_world import OPEN_FORMATS, export_open

    if fmt not in OPEN_FORMATS:
        raise InputError(f"--open writes --format {' or '.join(OPEN_FORMATS)}, not {fmt!r}")
    if has_properties:
        raise InputError("--open writes a module without a main model; put the properties into your own main module")
    if algorithm is not None:
        raise InputError("--open writes the geometry for your own controller; it takes no --algorithm (drop one of them)")
    if fair or encoding is not None:
        raise InputError("--open takes neither --fair nor --encoding (the world module has one state variable); drop them")
    lts = _load(source, policy)
    for path, size in export_open(lts, fmt, out).items():
        typer.echo(f"wrote {path} ({size} bytes)")
