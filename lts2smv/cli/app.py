"""The typer application object and the one error boundary: input errors exit 2, bugs exit 70.

Every failure caused by the user's input (files, numbers, properties, LTS files, plugin code,
output paths, command-line syntax, signals) becomes one line ``error: …`` on stderr and exit 2
(130 / 143 for SIGINT / SIGTERM). Anything else is a bug: one line saying so, the traceback in
a file, exit 70. ``lts2smv --debug …`` (or ``LTS2SMV_DEBUG=1``) shows tracebacks instead.
"""
from __future__ import annotations

import datetime
import functools
import os
import signal
import sys
import tempfile
import traceback
from pathlib import Path

import typer
from typer.core import TyperGroup
from typer._click import exceptions as click_exceptions

from lts2smv.errors import Lts2SmvError
from lts2smv.outputs import out_of_space

EXIT_INPUT = 2
EXIT_BUG = 70
EXIT_RESOURCE = 3
_SIGNAL_EXIT = {signal.SIGINT: 130, signal.SIGTERM: 143}


class Interrupted(BaseException):
    """Raised from a signal handler so that every ``finally`` (temporary files) runs."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _raise_interrupted(signum, _frame):
    raise Interrupted(signum)


_DEBUG = {"on": False}  # set by the --debug option at the start of every invocation


def _debug_enabled() -> bool:
    return _DEBUG["on"] or os.environ.get("LTS2SMV_DEBUG", "") not in ("", "0")


def one_line(text: object) -> str:
    """A message squeezed onto one line (newlines and control characters escaped)."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


def _error(message: object) -> None:
    typer.echo(f"error: {one_line(message)}", err=True)


def crash_report(err: BaseException) -> Path | None:
    """Write the traceback of an internal error to a file; its path, or None when impossible."""
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    try:
        fd, name = tempfile.mkstemp(prefix=f"lts2smv-crash-{stamp}-", suffix=".txt")
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(f"lts2smv {' '.join(sys.argv[1:])}\n")
            handle.write("".join(traceback.format_exception(type(err), err, err.__traceback__)))
        return Path(name)
    except OSError:
        return None


def user_errors(func):
    """The error boundary of one command (see the module docstring)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        previous = {}
        for signum in _SIGNAL_EXIT:
            try:
                previous[signum] = signal.signal(signum, _raise_interrupted)
            except ValueError:  # not the main thread (tests): keep the default handlers
                pass
        try:
            return func(*args, **kwargs)
        except Lts2SmvError as err:
            if _debug_enabled():
                raise
            _error(err)
            raise typer.Exit(EXIT_INPUT) from err
        except (typer.Exit, click_exceptions.ClickException, typer.Abort):
            raise
        except Interrupted as err:
            name = signal.Signals(err.signum).name
            _error(f"interrupted by {name}; no output file was left behind")
            raise typer.Exit(_SIGNAL_EXIT[err.signum]) from None
        except KeyboardInterrupt:
            _error("interrupted by SIGINT; no output file was left behind")
            raise typer.Exit(130) from None
        except MemoryError:
            if _debug_enabled():
                raise
            _error("out of memory; no output file was left behind; free memory, or use a smaller system "
                   "(an .npz LTS, fewer robots, a policy)")
            raise typer.Exit(EXIT_RESOURCE) from None
        except Exception as err:  # noqa: BLE001 - the boundary: anything else is a bug
            if _debug_enabled():
                raise
            if isinstance(err, OSError) and out_of_space(err):
                _error(f"no space left on the disk ({err}); no output file was left behind; free some disk space, or put "
                       "the output (-o), the shard files (--shard-dir) or the temporary files (TMPDIR) on a larger disk")
                raise typer.Exit(EXIT_RESOURCE) from None
            report = crash_report(err)
            where = f"traceback written to {report}" if report else "no traceback file could be written"
            _error(f"internal error {type(err).__name__}: {str(err)[:200]}; this is a bug in lts2smv, please report it ({where}; rerun with --debug to see it)")
            raise typer.Exit(EXIT_BUG) from None
        finally:
            for signum, handler in previous.items():
                signal.signal(signum, handler)

    return wrapper


class OneLineGroup(TyperGroup):
    """Command-line syntax errors as one ``error:`` line and exit 2, not a usage box."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        try:
            code = super().main(args=args, prog_name=prog_name, complete_var=complete_var, standalone_mode=False, **extra)
        except click_exceptions.NoArgsIsHelpError as err:
            typer.echo(err.ctx.get_help())
            sys.exit(0)
        except click_exceptions.UsageError as err:
            command = err.ctx.command_path if err.ctx is not None else "lts2smv"
            _error(f"{command}: {err.format_message()}; see '{command} --help'")
            sys.exit(EXIT_INPUT)
        except click_exceptions.ClickException as err:
            _error(err.format_message())
            sys.exit(err.exit_code)
        except typer.Abort:
            _error("aborted")
            sys.exit(130)
        if not standalone_mode:
            return code
        sys.exit(code if isinstance(code, int) else 0)


app = typer.Typer(
    cls=OneLineGroup,
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Exact LTSs of robots on a polygon boundary, for NuSMV, PRISM and Storm.",
)


@app.callback()
def _global_options(debug: bool = typer.Option(False, "--debug", help="Show Python tracebacks instead of one-line errors.")) -> None:
    """Exact LTSs of robots on a polygon boundary, for NuSMV, PRISM and Storm."""
    _DEBUG["on"] = debug


def warn(message: str) -> None:
    typer.echo(f"warning: {one_line(message)}", err=True)
