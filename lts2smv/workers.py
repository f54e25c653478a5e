"""Pool helpers: a function over chunks with a shared context, one task in the background, the next item ahead.

Workers are forked where the platform allows, so they see the context copy-on-write instead
of receiving a pickled copy; elsewhere the context is pickled once per worker. A worker that
dies (killed, out of memory) makes the call raise ``BrokenProcessPool`` instead of hanging.
"""
from __future__ import annotations

import multiprocessing
import os
import signal
from collections import deque
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor, as_completed
from itertools import islice
from typing import Callable, Iterable, Iterator, Sequence, TypeVar

C = TypeVar("C")
R = TypeVar("R")

_context: object = None


def worker_count() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def _install(context: object) -> None:
    global _context
    _context = context


def _start_worker(context: object, install: bool) -> None:
    """In a worker: default signal handling (the command's own handlers are the parent's), the context."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the parent, which stops the pool
    if install:
        _install(context)


def _call_one(fn: Callable, chunk: object) -> object:
    return fn(_context, chunk)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel the chunks not started and end the workers still running (this pool's own children)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        if proc.is_alive():
            proc.terminate()
    for proc in processes:
        proc.join()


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
    forked = method == "fork"
    _install(context)
    try:
        with ProcessPoolExecutor(workers, multiprocessing.get_context(method), initializer=_start_worker,
                                 initargs=(None if forked else context, not forked)) as pool:
            futures = {pool.submit(_call_one, fn, chunk): i for i, chunk in enumerate(chunks)}
            try:
                for done, future in enumerate(as_completed(futures), 1):
                    i = futures[future]
                    results[i] = future.result()  # a worker's exception (or BrokenProcessPool if it died) is raised here
                    if progress:
                        progress(done, chunks[i])
            except BaseException:
                _stop(pool)
                raise
    finally:
        _install(None)
    return results


def ahead(fn: Callable[[C], R], items: Iterable[C], depth: int = 1) -> Iterator[R]:
    """fn(item) for each item, in order, the next ``depth`` ones made in threads while the caller uses this one.

    For numpy work that lets go of the GIL (copies, sorts, arithmetic on large arrays): at most
    depth + 1 results are held. An exception is raised where its result would be.
    """
    items = iter(items)
    with ThreadPoolExecutor(depth) as pool:
        pending = deque(pool.submit(fn, item) for item in islice(items, depth))
        while pending:
            value = pending.popleft().result()
            for item in islice(items, 1):
                pending.append(pool.submit(fn, item))
            yield value


class Background:
    """``fn(context, task)`` in one forked process while the caller goes on (``result()`` waits for it);
    run at once, here, when ``fork`` is False or the platform cannot fork."""

    def __init__(self, fn: Callable[[C, object], R], task: object, context: C, fork: bool = True):
        self._pool = None
        if not fork or "fork" not in multiprocessing.get_all_start_methods():
            self._value = fn(context, task)
            return
        _install(context)
        try:
            self._pool = ProcessPoolExecutor(1, multiprocessing.get_context("fork"), initializer=_start_worker,
                                             initargs=(None, False))
            self._future = self._pool.submit(_call_one, fn, task)
        finally:
            _install(None)

    def result(self) -> R:
        """The value (a worker's exception, or ``BrokenProcessPool`` if it died, is raised here)."""
        if self._pool is None:
            return self._value
        try:
            return self._future.result()
        finally:
            _stop(self._pool)
