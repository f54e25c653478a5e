"""The typer application object and the one place where user errors become exit code 2."""
from __future__ import annotations

import functools

import typer

from lts2smv.errors import Lts2SmvError

app = typer.Typer(add_completion=False, no_args_is_help=True, help="Exact LTSs of robots on a polygon boundary, for NuSMV, PRISM and Storm.")


def user_errors(func):
    """Print a project error as one line on stderr and exit 2, never a traceback."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except Lts2SmvError as err:
            typer.echo(f"error: {err}", err=True)
            raise typer.Exit(2) from err

    return wrapper


def warn(message: str) -> None:
    typer.echo(f"warning: {message}", err=True)
