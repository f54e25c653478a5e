"""Command ``synthesize``: a central controller forcing a goal on the free LTS, as an algorithm file."""
from __future__ import annotations

import re
from pathlib import Path
from typing import Optional

import typer

from lts2smv.cli.app import app, user_errors
from lts2smv.errors import InputError

_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*")


def _write_text(path: Path, text: str) -> None:
    from lts2smv.lts_writers import _atomic_write

    if not path.parent.is_dir():
        raise InputError(f"{path}: folder {path.parent} does not exist; create it first")
    try:
        _atomic_write(path, lambda handle: handle.write(text.encode("ascii")))
    except OSError as err:
        raise InputError(f"{path}: cannot write ({err.strerror}); check the folder is writable") from err


@app.command("synthesize")
@user_errors
def synthesize_cmd(
    source: Path = typer.Argument(..., help="Robot system JSON (or the LTS file of its free system)."),
    goal: str = typer.Option(..., "--goal", "-g", help="G p, F q, G p & F q, G F q or G p & G F q over the labels."),
    out: Path = typer.Option(..., "--output", "-o", help="Algorithm file to write (*.toml)."),
    winning: Optional[Path] = typer.Option(None, "--winning", help="Also write the winning states as JSON (default when the goal cannot be forced: OUT with .winning.json)."),
    name: str = typer.Option("synthesised", "--name", help="The algorithm's name in the file."),
    fair: bool = typer.Option(False, "--fair", help="Also make every robot move infinitely often (goals G p, G F q, G p & G F q)."),
    cache_dir: Optional[Path] = typer.Option(None, "--cache-dir", help="Free-LTS cache folder (default $LTS2SMV_CACHE or ~/.cache/lts2smv/lts)."),
    no_cache: bool = typer.Option(False, "--no-cache", help="Do not read or write the free-LTS cache."),
) -> None:
    """Synthesise a central controller that forces GOAL whatever first exit the geometry takes.

    Exit 0 with the file written; exit 1 when no controller wins from the initial state (the
    winning states are written as JSON instead); exit 2 on bad input.
    """
    from lts2smv.algorithms.load import free_observations
    from lts2smv.cli.app import warn
    from lts2smv.synthesis.algorithm_file import algorithm_text, fair_algorithm_text, winning_json
    from lts2smv.synthesis.fair import solve_fair
    from lts2smv.synthesis.goals import parse_goal
    from lts2smv.synthesis.strategy import solve

    if out.suffix != ".toml":
        raise InputError(f"-o {out}: the algorithm file is TOML; name it *.toml")
    if not _NAME.fullmatch(name):
        raise InputError(f"--name {name!r}: not an identifier; use letters, digits and _ (starting with a letter)")
    if not out.parent.is_dir():
        raise InputError(f"{out}: folder {out.parent} does not exist; create it first")
    lts = free_observations(source, cache_dir=cache_dir, use_cache=not no_cache, warn=warn).lts
    parsed = parse_goal(goal, lts.propositions)
    if fair and parsed.reach is not None:
        raise InputError(f"--goal {goal!r} with --fair: fairness is about infinite plays; use G p, G F q or G p & G F q "
                         "(or drop --fair: reaching q needs no robot to move forever)")
    strategy = solve_fair(lts, parsed) if fair else solve(lts, parsed)
    count = int((strategy.free_winning() if fair else strategy.winning).sum())
    if winning is None and not strategy.wins:
        winning = out.with_name(out.stem + ".winning.json")
    if winning is not None:
        _write_text(winning, winning_json(lts, strategy, str(source), fair))
    if not strategy.wins:
        where = f"; wrote them to {winning}" if count else f"; wrote the empty list to {winning}"
        typer.echo(f"synthesize: no {'fair ' if fair else ''}central controller can force {goal!r} from the initial state of {source}; "
                   f"{count} of {lts.num_states} states can still win{where}; {out} not written", err=True)
        raise typer.Exit(1)
    text = (fair_algorithm_text if fair else algorithm_text)(lts, strategy, name, str(source))
    _write_text(out, text)
    rules = text.count("'when at ")
    kind = "fair central controller" if fair else "central controller"
    typer.echo(f"wrote {out}: {kind} with {rules} state rules; the goal can be forced from {count} of {lts.num_states} states")
    if winning is not None:
        typer.echo(f"wrote {winning}")
