"""Output files are whole or absent: checked before any work, written to temporaries, renamed at the end.

A temporary is ``.NAME.PID-RANDOM.lts2smv-tmp.SUFFIX`` next to its target (the suffix kept for
writers that choose the format by it): hidden, never a name the
tool reads, and removed by the next run that writes the same target once process PID is gone
(what a SIGKILL leaves behind). Files are created with mode 0666 minus the umask.
"""
from __future__ import annotations

import errno
import glob
import os
import re
import secrets
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterable, Iterator, Sequence

from lts2smv.errors import InputError, Lts2SmvError

TMP_TAG = ".lts2smv-tmp"


def check_writable(paths: Iterable[Path | str], option: str = "-o", error: type[Lts2SmvError] = InputError) -> None:
    """Raise one ``error`` line unless every path can be created or replaced as a file."""
    for path in map(Path, paths):
        folder = path.parent
        if path.is_dir():
            raise error(f"{option} {path}: is a folder; give a file name")
        if not folder.exists():
            raise error(f"{option} {path}: folder {folder} does not exist; create it first")
        if not folder.is_dir():
            raise error(f"{option} {path}: {folder} is not a folder; fix the path")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise error(f"{option} {path}: folder {folder} is not writable; choose another output folder")
        if path.exists() and not path.is_file():
            raise error(f"{option} {path}: exists and is not a regular file; choose another name")


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clean_stale(path: Path) -> None:
    """Remove temporaries of ``path`` left by runs that no longer exist (a SIGKILL)."""
    path = Path(path)
    tail = TMP_TAG + path.suffix
    pattern = str(path.parent / f".{glob.escape(path.name)}.*{glob.escape(tail)}")
    for leftover in glob.glob(pattern):
        token = Path(leftover).name[len(path.name) + 2 : -len(tail)]
        pid = token.split("-", 1)[0]
        if pid.isdigit() and int(pid) != os.getpid() and not _pid_alive(int(pid)):
            try:
                os.unlink(leftover)
            except OSError:
                pass


def temporary_for(path: Path) -> Path:
    path = Path(path)
    return path.parent / f".{path.name}.{os.getpid()}-{secrets.token_hex(4)}{TMP_TAG}{path.suffix}"


@contextmanager
def file_set(paths: Sequence[Path | str]) -> Iterator[dict[Path, Path]]:
    """Yield {target: temporary}; the temporaries replace the targets only if the block completes.

    The temporaries exist (empty, mode 0666 & ~umask) when the block starts. On any exception,
    SIGTERM and SIGINT included (the CLI turns them into exceptions), all are removed.
    """
    targets = [Path(p) for p in paths]
    temps: dict[Path, Path] = {}
    try:
        for target in targets:
            clean_stale(target)
            tmp = temporary_for(target)
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            temps[target] = tmp
        yield temps
        for target in targets:
            os.replace(temps[target], target)
            del temps[target]
    finally:
        for tmp in temps.values():
            try:
                os.unlink(tmp)
            except OSError:
                pass


def atomic_write(path: Path | str, write: Callable) -> None:
    """Call ``write(binary handle)``; the file appears at ``path`` only when it is complete."""
    path = Path(path)
    with file_set([path]) as temps:
        with open(temps[path], "wb") as handle:
            write(handle)


def atomic_save(path: Path | str, save: Callable[[str], None]) -> None:
    """Like atomic_write for writers that take a file name (``save(temporary name)``)."""
    path = Path(path)
    with file_set([path]) as temps:
        save(str(temps[path]))


def out_of_space(err: OSError) -> bool:
    """Whether an OSError says the disk (or the user's quota) is full: ENOSPC, EDQUOT, or numpy's short write
    (``tofile``: "N requested and M written", with no errno)."""
    if err.errno in (errno.ENOSPC, errno.EDQUOT):
        return True
    return err.errno is None and re.fullmatch(r"\d+ requested and \d+ written", str(err)) is not None
