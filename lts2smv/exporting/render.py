"""The one Jinja environment: templates from package data, StrictUndefined, streamed to disk."""
from __future__ import annotations

from importlib import resources
from pathlib import Path

import jinja2

from lts2smv.errors import ExportError
from lts2smv.lts_writers import _atomic_write


def _load(name: str):
    source = resources.files("lts2smv.templates").joinpath(name)
    if not source.is_file():
        return None
    return source.read_text(encoding="utf-8"), None, lambda: True


ENV = jinja2.Environment(
    loader=jinja2.FunctionLoader(_load),
    undefined=jinja2.StrictUndefined,
    keep_trailing_newline=True,
    trim_blocks=True,
    lstrip_blocks=True,
    autoescape=False,
    auto_reload=False,
)

_CHUNK = 1 << 16


def render(template: str, context: dict) -> str:
    """Render a template to a string (small outputs and tests)."""
    return ENV.get_template(template).render(**context)


def generate(template: str, context: dict, path: Path, shown: Path | None = None) -> int:
    """Stream a template to ``path`` atomically, 7-bit ASCII; return the number of bytes written.

    ``shown`` is the name used in messages when ``path`` is a temporary of a file set."""
    in_set = shown is not None  # path is then a file set's temporary, removed unless the whole set is written
    shown = path if shown is None else shown
    written = 0

    def write(handle) -> None:
        nonlocal written
        buffer: list[str] = []
        size = 0
        for piece in ENV.get_template(template).generate(**context):
            buffer.append(piece)
            size += len(piece)
            if size >= _CHUNK:
                data = "".join(buffer).encode("ascii")
                handle.write(data)
                written += len(data)
                buffer, size = [], 0
        data = "".join(buffer).encode("ascii")
        handle.write(data)
        written += len(data)

    try:
        if in_set:
            with open(path, "wb") as handle:
                write(handle)
        else:
            _atomic_write(Path(path), write)
    except UnicodeEncodeError as err:
        raise ExportError(f"{shown}: output would contain a non-ASCII character ({err.object[err.start:err.end]!r}); rename the item") from err
    except OSError as err:
        raise ExportError(f"{shown}: cannot write ({err.strerror}); check the folder exists and is writable") from err
    return written
