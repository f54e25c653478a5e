"""``lts2smv show``: pictures of a system, of one LTS state, of a trace (filmstrip or GIF), and of a
most likely path under an algorithm's optimal scheduler."""
from __future__ import annotations

import re
from pathlib import Path
from typing import Optional, Sequence

import typer

from lts2smv.cli.app import app, user_errors
from lts2smv.errors import InputError
from lts2smv.outputs import check_writable

_SIZE = re.compile(r"^\s*(\d+)\s*[xX]\s*(\d+)\s*$")


def parse_size(text: str | None) -> tuple[int, int] | None:
    if text is None:
        return None
    m = _SIZE.fullmatch(text)
    if not m:
        raise InputError(f"--size {text!r}: give the picture size in pixels as WIDTHxHEIGHT, e.g. 800x800")
    return int(m.group(1)), int(m.group(2))


def show(
    system_path: Path,
    output: Path,
    state: int | None = None,
    lts_path: Path | None = None,
    trace_path: Path | None = None,
    gif: bool = False,
    size: tuple[int, int] | None = None,
    columns: int = 4,
    index: int = 0,
) -> str:
    """Draw what is asked and write it to ``output``; returns a one-line summary."""
    from lts2smv.pictures import draw, picture, traces
    from lts2smv.system import load_system

    if trace_path is not None and (state is not None or lts_path is not None):
        raise InputError("--trace draws a whole trace; do not combine it with --state or --lts")
    if state is not None and lts_path is None:
        raise InputError("--state needs --lts LTS.json (the file written by 'lts2smv build')")
    if gif and trace_path is None:
        raise InputError("--gif animates a trace; give --trace trace.json")
    if columns < 1:
        raise InputError(f"--columns {columns}: give at least 1")
    draw.output_format(output, ("gif",) if gif else draw.FORMATS)
    check_writable([output])
    system = load_system(system_path)
    if trace_path is not None:
        trace = traces.load_trace(trace_path, system, index)
        frames = traces.trace_frames(system, trace)
        title = trace.heading
        if gif:
            draw.render_gif(frames, output, title, size)
            return f"wrote {output}: {len(frames)} frames"
        draw.render_filmstrip(frames, output, title, size, columns)
        return f"wrote {output}: {len(frames)} steps"
    if lts_path is not None:
        from lts2smv.lts import read_lts

        lts = read_lts(lts_path)
        chosen = lts.initial if state is None else state
        pic = picture.state_picture(system, lts, chosen, str(lts_path))
        draw.render(pic, output, size)
        return f"wrote {output}: state {chosen}"
    pic = picture.picture(system)
    draw.render(pic, output, size)
    return f"wrote {output}"


def show_scheduler(system_path: Path, output: Path, algorithm: Path, query: str, size: tuple[int, int] | None = None,
                   columns: int = 4, cache_dir: Path | None = None, no_cache: bool = False,
                   conflicting: Sequence[str] = ()) -> str:
    """Draw the most likely path under Storm's optimal scheduler for ``query`` on the algorithm's product."""
    from lts2smv.algorithms.likely import likely_path
    from lts2smv.algorithms.load import load_product
    from lts2smv.algorithms.queries import parse_query
    from lts2smv.cli.app import warn
    from lts2smv.pictures import draw
    from lts2smv.pictures.scheduler import path_frames
    from lts2smv.system import load_system

    if conflicting:
        raise InputError(f"--algorithm with --query draws a scheduler's path; do not combine it with {', '.join(conflicting)}")
    if columns < 1:
        raise InputError(f"--columns {columns}: give at least 1")
    fmt = draw.output_format(output, ("png", "svg", "gif"))
    check_writable([output])
    system = load_system(system_path)
    loaded = load_product(system_path, algorithm, cache_dir=cache_dir, use_cache=not no_cache, warn=warn)
    q = parse_query(query, loaded.lts.propositions, loaded.product.is_dtmc)
    path = likely_path(loaded.product, loaded.lts, q)
    frames, title = path_frames(system, loaded.product, loaded.lts, path)
    if fmt == "gif":
        draw.render_gif(frames, output, title, size)
    else:
        draw.render_filmstrip(frames, output, title, size, columns)
    return f"wrote {output}: {len(frames)} states along the most likely path ({path.end}), {q.text} = {path.value:.6g}"


@app.command("show")
@user_errors
def show_command(
    system: Path = typer.Argument(..., help="The robot system JSON file.", show_default=False),
    output: Path = typer.Option(..., "-o", "--output", help="Picture to write: .png or .svg (.gif with --gif).", show_default=False),
    state: Optional[int] = typer.Option(None, "--state", help="Draw this state's witness configuration (needs --lts)."),
    lts: Optional[Path] = typer.Option(None, "--lts", help="LTS file from 'lts2smv build'; alone it draws the initial state."),
    trace: Optional[Path] = typer.Option(None, "--trace", help="Trace from 'lts2smv check --trace-out': a filmstrip of its steps."),
    gif: bool = typer.Option(False, "--gif", help="With --trace: an animated GIF instead of a filmstrip."),
    size: Optional[str] = typer.Option(None, "--size", help="Picture size in pixels, WIDTHxHEIGHT (default: 800 wide for a frame, 400 per filmstrip column, 600 for a GIF; heights follow the polygon's shape)."),
    columns: int = typer.Option(4, "--columns", help="Frames per row of a filmstrip."),
    index: int = typer.Option(0, "--index", help="Which counterexample of a trace file holding several (0-based)."),
    algorithm: Optional[Path] = typer.Option(None, "--algorithm", help="With --query: algorithm file whose product's optimal scheduler is drawn."),
    query: Optional[str] = typer.Option(None, "--query", help="With --algorithm: reachability query, e.g. 'Pmax=? [F covering]'; draws the most likely path under Storm's optimal scheduler (.png, .svg or .gif)."),
    cache_dir: Optional[Path] = typer.Option(None, "--cache-dir", help="Free-LTS cache folder (with --algorithm)."),
    no_cache: bool = typer.Option(False, "--no-cache", help="Do not read or write the free-LTS cache (with --algorithm)."),
) -> None:
    """Draw the polygon, events, robots, windows, visibility and labels; a state; a trace; or a scheduler's path."""
    if algorithm is not None or query is not None:
        if algorithm is None or query is None:
            raise InputError("--algorithm and --query go together: the query's optimal scheduler on the algorithm's product is drawn")
        given = [name for name, v in (("--state", state), ("--lts", lts), ("--trace", trace), ("--gif", gif or None)) if v is not None]
        typer.echo(show_scheduler(system, output, algorithm, query, parse_size(size), columns, cache_dir, no_cache, given))
        return
    typer.echo(show(system, output, state, lts, trace, gif, parse_size(size), columns, index))
