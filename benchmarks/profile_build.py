"""Where `lts2smv build` spends its time: CPU time per stage of one build and write.

    python benchmarks/profile_build.py SYSTEM.json OUT.lts.npz [--cprofile N] [--one-process]

Each stage's function is wrapped with a CPU-time counter ("sequence id rows" and "witness point
rows" are the NPZ's id tables, made inside "assemble"; "write" is the zip of the arrays). The
sequence id rows of a big system are made in a second process while the driver renumbers (their
line is that process's CPU), and the merge's row codes on the walk workers (counted in its line).
A big system walks in forked workers (``local_shards``): their stage is the workers' CPU (user +
system of the waited-for children) plus the driver's; ``--one-process`` forces the one-process path.
(cProfile's per-call overhead
distorts Python-heavy stages several times, so it is only an option, for the N top functions).
"""
from __future__ import annotations

import cProfile
import pstats
import resource
import sys
import time
from pathlib import Path


_PEAKS: dict[str, float] = {}  # peak RSS (MiB) when each stage last ended


def _wrap(owner, name: str, label: str, spent: dict) -> None:
    real = getattr(owner, name)

    def timed(*args, **kwargs):
        start = time.process_time()
        try:
            return real(*args, **kwargs)
        finally:
            spent[label] = spent.get(label, 0.0) + time.process_time() - start
            peaks[label] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024

    peaks = _PEAKS

    setattr(owner, name, timed)


def _wrap_children(owner, name: str, label: str, spent: dict) -> None:
    """Like ``_wrap``, counting the CPU of the worker processes the call waited for too."""
    real = getattr(owner, name)

    def cpu() -> float:
        own = time.process_time()
        kids = resource.getrusage(resource.RUSAGE_CHILDREN)
        return own + kids.ru_utime + kids.ru_stime

    def timed(*args, **kwargs):
        start = cpu()
        try:
            return real(*args, **kwargs)
        finally:
            spent[label] = spent.get(label, 0.0) + cpu() - start
            _PEAKS[label] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024

    setattr(owner, name, timed)


def main(argv: list[str]) -> None:
    import lts2smv.abstraction.build as build
    from lts2smv.abstraction import space, statespace, symmetry
    from lts2smv import lts_writers as lts_module
    from lts2smv.system import load_system

    system_file, out = Path(argv[0]), Path(argv[1])
    top = int(argv[argv.index("--cprofile") + 1]) if "--cprofile" in argv else 0
    spent: dict[str, float] = {}
    _wrap(statespace.Walker, "run", "walks and role exchange", spent)
    _wrap(symmetry.Roles, "exchange", "  role exchange", spent)
    _wrap(space.Space, "transitions", "transition dedupe", spent)
    _wrap(build, "reachable", "reachable part", spent)
    _wrap(build, "state_labels", "labels", spent)
    _wrap(build, "sequence_rows", "  sequence id rows", spent)
    _wrap(build, "witness_rows", "  witness point rows", spent)
    _wrap(build, "_assemble", "assemble", spent)
    from lts2smv.abstraction import local_shards, shard_merge

    if "--one-process" in argv:
        local_shards.MIN_CELLS = float("inf")
    _wrap_children(local_shards, "run_chunks", "walks and labels (2 workers)", spent)
    _wrap_children(shard_merge.Merged, "__init__", "merge: shards read, rows coded (+ workers)", spent)
    _wrap(shard_merge, "reachable", "reachable part", spent)
    _wrap(shard_merge, "_renumbered", "renumbered rows", spent)
    _wrap_children(shard_merge.Background, "result", "  sequence id rows (2nd process)", spent)
    _wrap(shard_merge, "witness_points", "  witness point rows", spent)
    _wrap(shard_merge, "_assembled", "assemble", spent)
    _wrap(lts_module, "write_npz", "write", spent)
    _wrap(lts_module, "write_json", "write", spent)
    system = load_system(system_file)
    prof = cProfile.Profile(time.process_time) if top else None
    start = time.process_time()
    kids0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if prof:
        prof.enable()
    lts = build.build_lts(system, nudge=True)
    (lts_module.write_npz if out.suffix == ".npz" else lts_module.write_json)(lts, out)
    if prof:
        prof.disable()
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    total = time.process_time() - start + kids.ru_utime + kids.ru_stime - kids0.ru_utime - kids0.ru_stime
    n = lts.num_states
    print(f"{system_file}: {n} states, {len(lts.transitions)} transitions, {total:.1f} s CPU"
          f" ({1e6 * total / max(1, n):.1f} us/state)")
    for label, sec in spent.items():
        peak = f"  peak {_PEAKS[label]:7.0f} MiB at its end" if label in _PEAKS else ""
        print(f"  {label:<26} {sec:8.2f} s  {1e6 * sec / max(1, n):7.1f} us/state{peak}")
    if prof:
        pstats.Stats(prof).sort_stats("tottime").print_stats(top)


if __name__ == "__main__":
    main(sys.argv[1:])
