"""Where `lts2smv build` spends its time: CPU time per stage of one build and write.

    python benchmarks/profile_build.py SYSTEM.json OUT.lts.npz [--cprofile N]

Each stage's function is wrapped with a CPU-time counter ("sequence id rows" and "witness point
rows" are the NPZ's id tables, made inside "assemble"; "write" is the zip of the arrays).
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
    from lts2smv.abstraction import labelarray
    from lts2smv import workers

    real_chunks = workers.run_chunks
    labelarray.run_chunks = lambda fn, chunks, ctx, n=1, progress=None: real_chunks(fn, chunks, ctx, 1, progress)  # CPU seen here
    _wrap(build, "sequence_rows", "  sequence id rows", spent)
    _wrap(build, "witness_rows", "  witness point rows", spent)
    _wrap(build, "_assemble", "assemble", spent)
    _wrap(lts_module, "write_npz", "write", spent)
    _wrap(lts_module, "write_json", "write", spent)
    system = load_system(system_file)
    prof = cProfile.Profile(time.process_time) if top else None
    start = time.process_time()
    if prof:
        prof.enable()
    lts = build.build_lts(system, nudge=True)
    (lts_module.write_npz if out.suffix == ".npz" else lts_module.write_json)(lts, out)
    if prof:
        prof.disable()
    total = time.process_time() - start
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
