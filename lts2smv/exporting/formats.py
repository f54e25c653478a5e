"""LTS → plain, sorted context data per format → template files (NuSMV, PRISM, Storm DRN, Aldebaran, dot)."""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

from lts2smv.errors import ExportError
from lts2smv.lts import LTS
from lts2smv.properties import Property
from lts2smv.exporting.render import generate
from lts2smv.outputs import check_writable, file_set
from lts2smv.choices import DEFAULT_ENCODING, DOT_MAX_STATES, Encoding, Format, choose
from lts2smv.exporting.drn import drn_context
from lts2smv.exporting.graphs import aut_context, dot_context
from lts2smv.exporting.nusmv import nusmv_context
from lts2smv.exporting.nusmv_factored import nusmv_factored_context, resolve_encoding
from lts2smv.exporting.prism import prism_context, prism_lang_context


def output_paths(fmt: str, out: Path) -> list[Path]:
    """Files a format writes for ``-o out`` (PRISM explicit: out.tra, .sta, .lab, .props)."""
    out = Path(out)
    if fmt == "prism":
        stem = out.with_suffix("") if out.suffix in (".tra", ".sta", ".lab", ".props") else out
        return [stem.with_name(stem.name + ext) for ext in (".tra", ".sta", ".lab", ".props")]
    return [out]


def export(lts: LTS, fmt: str, out: Path, properties: Sequence[Property] = (), *, fair: bool = False,
           translate: bool = True, max_states: int = DOT_MAX_STATES, encoding: str = DEFAULT_ENCODING) -> dict[Path, int]:
    """Write ``lts`` in ``fmt`` to ``out``; return {path: bytes written}. ``encoding``: NuSMV only."""
    choose(Format, fmt, "format", ExportError)
    choose(Encoding, encoding, "NuSMV encoding", ExportError)
    if fmt == "nusmv":
        encoding = resolve_encoding(lts, encoding)
    paths = output_paths(fmt, out)
    check_writable(paths, "-o", ExportError)
    if fmt == "nusmv" and encoding == "factored":
        return {paths[0]: generate("nusmv_factored.smv.j2", nusmv_factored_context(lts, properties, fair, translate), paths[0])}
    if fmt == "nusmv":
        return {paths[0]: generate("nusmv.smv.j2", nusmv_context(lts, properties, fair, translate), paths[0])}
    if fmt == "prism":  # the four files appear together or not at all
        written = {}
        context = prism_context(lts, properties)  # each template reads its own rows
        with file_set(paths) as temps:
            for path, template in zip(paths, ("prism.tra.j2", "prism.sta.j2", "prism.lab.j2", "prism.props.j2")):
                written[path] = generate(template, context, temps[path], shown=path)
        return written
    if fmt == "prism-lang":
        return {paths[0]: generate("prism_lang.prism.j2", prism_lang_context(lts, properties), paths[0])}
    if fmt == "drn":
        return {paths[0]: generate("drn.drn.j2", drn_context(lts), paths[0])}
    if fmt == "aut":
        return {paths[0]: generate("aut.aut.j2", aut_context(lts), paths[0])}
    return {paths[0]: generate("dot.dot.j2", dot_context(lts, max_states), paths[0])}
