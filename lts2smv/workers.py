"""One process-pool helper: run a function over chunks with a shared read-only context.

Workers are forked where the platform allows, so they see the context copy-on-write instead
of receiving a pickled copy; elsewhere the context is pickled once per worker.
"""
from __future__ import annotations

import multiprocessing
from typing import Callable, Iterable, Sequence, TypeVar

C = TypeVar("C")
R = TypeVar("R")

_context: object = None


def _install(context: object) -> None:
    global _context
    _context = context


def _call(job: tuple[int, Callable, object]) -> tuple[int, object]:
    i, fn, chunk = job
    return i, fn(_context, chunk)


def run_chunks(fn: Callable[[C, object], R], chunks: Sequence, context: C, workers: int = 1,
               progress: Callable[[int, object], None] | None = None) -> list[R]:
    """[fn(context, chunk) for chunk in chunks], on up to ``workers`` processes, in chunk order.

    ``progress(done, chunk)`` is called as each chunk finishes (in finishing order). ``fn`` must
    be a module-level function so that workers can find it.
    """
    results: list = [None] * len(chunks)
    if workers <= 1 or len(chunks) <= 1:
        for done, chunk in enumerate(chunks, 1):
            results[done - 1] = fn(context, chunk)
            if progress:
                progress(done, chunk)
        return results
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    # Forked workers inherit the installed context; spawned ones install their pickled copy.
    init = {} if method == "fork" else {"initializer": _install, "initargs": (context,)}
    _install(context)
    try:
        with multiprocessing.get_context(method).Pool(workers, **init) as pool:
            jobs: Iterable = ((i, fn, chunk) for i, chunk in enumerate(chunks))
            for done, (i, result) in enumerate(pool.imap_unordered(_call, jobs), 1):
                results[i] = result
                if progress:
                    progress(done, chunks[i])
    finally:
        _install(None)
    return results
