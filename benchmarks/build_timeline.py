"""Wall-clock timeline of one `lts2smv build` of a big system: when each stage starts and how long it takes.

    python benchmarks/build_timeline.py SYSTEM.json OUT.lts.npz

The CLI's steps in order (events, the state budget's count, the build on local walk workers and
its merge, the write), each stage's function wrapped with a wall-clock timer. CPU per stage is
``profile_build.py``'s job; this shows what runs while a core waits (docs/scale.md).
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

T0 = time.perf_counter()


def main(argv: list[str]) -> None:
    import lts2smv.abstraction.build as build
    from lts2smv import lts_writers
    from lts2smv.abstraction import local_shards, shard_merge
    from lts2smv.abstraction.budget import DEFAULT_MAX_STATES, check_state_budget
    from lts2smv.system import load_system

    marks: list[tuple[str, float, float]] = []

    def wrap(owner, name: str, label: str) -> None:
        real = getattr(owner, name)

        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return real(*args, **kwargs)
            finally:
                marks.append((label, start - T0, time.perf_counter() - start))

        setattr(owner, name, timed)

    wrap(build, "compute_events", "events")
    wrap(local_shards, "plan_shards", "shard plan")
    wrap(local_shards, "run_chunks", "walks and labels (workers)")
    wrap(shard_merge.Merged, "__init__", "merge")
    wrap(shard_merge.Merged, "_transitions", "  rows and role images (workers)")
    wrap(shard_merge, "reachable", "reachable part")
    wrap(shard_merge, "_renumbered", "renumbered rows (sequences beside)")
    wrap(shard_merge, "witness_points", "witness points")
    wrap(shard_merge.Background, "result", "wait for the sequence ids")
    wrap(shard_merge, "_assembled", "assemble")
    wrap(lts_writers, "write_npz", "write")
    system = load_system(Path(argv[0]))
    ev = build.compute_events(system)
    start = time.perf_counter()
    check_state_budget(ev, len(system.robots), DEFAULT_MAX_STATES, argv[0])
    marks.append(("state budget (count)", start - T0, time.perf_counter() - start))
    lts = build.build_lts(system, nudge=True, events=ev)
    (lts_writers.write_npz if argv[1].endswith(".npz") else lts_writers.write_json)(lts, Path(argv[1]))
    total = time.perf_counter() - T0
    print(f"{argv[0]}: {lts.num_states} states, {len(lts.transitions)} transitions, {total:.2f} s wall (imports included)")
    for label, at, took in sorted(marks, key=lambda m: m[1]):
        print(f"  {label:<36} at {at:6.2f} s  took {took:6.2f} s")


if __name__ == "__main__":
    main(sys.argv[1:])
