"""The process-pool helper: chunk order, the shared context, and serial and forked runs agreeing."""
from __future__ import annotations

import os

import pytest

from lts2smv.workers import run_chunks


def _scaled_sum(context: dict, chunk: tuple[int, int]) -> tuple[int, int]:
    lo, hi = chunk
    return lo, context["factor"] * sum(range(lo, hi)) + (os.getpid() != context["parent"])


def _fails(context, chunk):
    raise ValueError(f"chunk {chunk}")


@pytest.mark.parametrize("workers", [1, 2])
def test_results_come_back_in_chunk_order_with_the_context(workers):
    chunks = [(lo, lo + 7) for lo in range(0, 70, 7)]
    seen = []
    results = run_chunks(_scaled_sum, chunks, {"factor": 3, "parent": os.getpid()}, workers,
                         progress=lambda done, chunk: seen.append((done, chunk)))
    assert [lo for lo, _ in results] == [lo for lo, _ in chunks]
    # 3 * (lo + ... + lo+6) = 21 lo + 63, plus 1 iff the chunk ran in another process
    ran_elsewhere = [value - (21 * lo + 63) for lo, value in results]
    assert set(ran_elsewhere) == ({0} if workers == 1 else {1})
    assert [done for done, _ in seen] == list(range(1, len(chunks) + 1))
    assert sorted(chunk for _, chunk in seen) == chunks


def test_a_worker_error_reaches_the_caller():
    with pytest.raises(ValueError, match="chunk"):
        run_chunks(_fails, [1, 2, 3], None, 2)


def test_count_with_two_workers_equals_one(tmp_path):
    """Four robots is where count_states uses the pool: the forked sum must equal the serial one."""
    from lts2smv.abstraction.count import count_states
    from lts2smv.abstraction.events import compute_events
    from lts2smv.system import parse_system

    system = parse_system({"polygon": [[0, 0], [0, 2], [1, 2], [1, 1], [2, 1], [2, 0]]}, "lshape", require_robots=False)
    ev = compute_events(system)
    assert count_states(ev, 4, workers=2) == count_states(ev, 4, workers=1)


def test_labels_in_chunks_equal_labels_in_one_piece(monkeypatch):
    """state_labels' pooled path (forced with a tiny threshold) gives the same matrix as one chunk."""
    import numpy as np

    from lts2smv.abstraction import build
    from lts2smv.abstraction.events import compute_events
    from lts2smv.abstraction.statespace import Walker
    from lts2smv.system import parse_system

    system = parse_system({"polygon": [[0, 0], [0, 2], [1, 2], [1, 1], [2, 1], [2, 0]]}, "lshape", require_robots=False)
    ev = compute_events(system)
    space = Walker(ev, 2).run()
    order = np.arange(len(space.keys), dtype=np.int64)
    whole, unsure = build._label_rows((space, ev, 2, order), (0, len(order)))
    pieces = run_chunks(build._label_rows, [(lo, min(len(order), lo + 5)) for lo in range(0, len(order), 5)],
                        (space, ev, 2, order), 2)
    assert np.array_equal(np.concatenate([r for r, _ in pieces]), whole)
    assert [u for _, us in pieces for u in us] == unsure


def test_a_command_with_worker_processes_leaves_stderr_clean(tmp_path):
    """The command's SIGTERM handler is not inherited by the pool's workers: ending the pool
    prints nothing (a worker once raised the command's Interrupted and printed a traceback)."""
    import subprocess
    import sys

    from repo_paths import EXAMPLES

    done = subprocess.run([sys.executable, "-m", "lts2smv", "validate", str(EXAMPLES / "lshape.json"), "--samples", "400",
                           "--steps", "100", "--workers", "2"], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""


def test_ahead_gives_every_result_in_order_computed_in_another_thread():
    import threading

    from lts2smv.workers import ahead

    threads = set()

    def square(x):
        threads.add(threading.get_ident())
        return x * x

    assert list(ahead(square, range(7))) == [x * x for x in range(7)]
    assert threading.get_ident() not in threads
    assert list(ahead(square, [])) == []


def test_ahead_raises_where_the_failing_result_would_be():
    from lts2smv.workers import ahead

    def parse(text):
        return int(text)

    got = []
    with pytest.raises(ValueError):
        for value in ahead(parse, ["1", "2", "x", "4"]):
            got.append(value)
    assert got == [1, 2]


def test_ahead_computes_at_most_one_item_beyond_the_one_in_use():
    from lts2smv.workers import ahead

    started = []

    def record(x):
        started.append(x)
        return x

    for value in ahead(record, range(10)):
        assert max(started) <= value + 1


def test_ahead_with_depth_two_keeps_order_and_makes_at_most_two_beyond():
    import time

    from lts2smv.workers import ahead

    started = []

    def slow_first(x):
        started.append(x)
        time.sleep(0.05 if x % 3 == 0 else 0.0)  # later items may finish first: the order must not change
        return x

    out = []
    for value in ahead(slow_first, range(12), 2):
        assert max(started) <= value + 2
        out.append(value)
    assert out == list(range(12))
