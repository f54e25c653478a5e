"""``build --shards``: the option checks, the progress bars and the call of the sharded walk."""
from __future__ import annotations

import tempfile
from pathlib import Path

from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from lts2smv.abstraction.build import BUILTIN_MOVES, build_lts
from lts2smv.abstraction.dask_shards import check_shard_count, sharded_build, sharded_walk
from lts2smv.abstraction.events import Events
from lts2smv.cli.app import warn
from lts2smv.cli.core import _stderr
from lts2smv.errors import ShardError
from lts2smv.lts import LTS
from lts2smv.system import RobotSystem


def check_options(shards: int | None, scheduler: str | None, shard_dir: Path | None, workers: int | None) -> None:
    """One error line for options that do not fit a sharded build, before any work."""
    if shards is None:
        used = "--scheduler" if scheduler is not None else "--shard-dir" if shard_dir is not None else "--workers"
        raise ShardError(f"{used} needs --shards N; add --shards or drop {used}")
    if workers is not None and workers < 1:
        raise ShardError(f"--workers {workers}: give at least 1 worker")
    if workers is not None and scheduler is not None:
        raise ShardError("--workers sizes the local cluster only; drop it with --scheduler (the cluster has its own workers)")


def sharded_lts(system: RobotSystem, ev: Events, output: Path, shards: int, scheduler: str | None,
                shard_dir: Path | None, workers: int | None, policy: str, nudge: bool, witnesses: bool = False) -> LTS:
    """The LTS built with its walks split into ``shards`` shards run on Dask (``witnesses``: with certificates,
    merged in memory)."""
    check_shard_count(shards, len(ev.intervals), len(system.robots))
    folder = shard_dir if shard_dir is not None else Path(tempfile.mkdtemp(prefix=f".{output.name}.shards-", dir=output.parent))
    columns = (TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
               TextColumn("{task.fields[states]}"), TimeElapsedColumn())
    with Progress(*columns, console=_stderr, transient=True, disable=not _stderr.is_terminal) as bar:
        walked = bar.add_task("shards", total=shards, states="")
        merged = bar.add_task("merging", total=len(ev.intervals), states="", visible=False)
        refined = bar.add_task("refined shards", total=shards, states="", visible=False)
        found, split = [0], [0]

        def on_plan(total: int, todo: int) -> None:
            bar.update(walked, completed=total - todo, states="(resumed)" if todo < total else "")

        def on_shard(figures: dict) -> None:
            found[0] += figures["states"]
            bar.update(walked, advance=1, states=f"{found[0]:,} states found")

        def on_merge(n: int) -> None:
            bar.update(merged, advance=n, visible=True)

        def on_refined(figures: dict) -> None:
            split[0] += figures["refined"]
            bar.update(refined, advance=1, visible=True, states=f"{split[0]:,} refined states")

        keep = shard_dir is not None
        if policy in BUILTIN_MOVES and not witnesses:  # the low-memory merge (docs/scale.md)
            return sharded_build(system, ev, shards, folder, keep=keep, scheduler=scheduler, workers=workers, policy=policy,
                                 nudge=nudge, warn=warn, on_shard=on_shard, on_merge=on_merge, on_plan=on_plan,
                                 on_refined=on_refined)
        walk = sharded_walk(system, shards, folder, keep=keep, scheduler=scheduler, workers=workers,
                            on_shard=on_shard, on_merge=on_merge, on_plan=on_plan, certify=witnesses)
        return build_lts(system, policy=policy, nudge=nudge, warn=warn, events=ev, walk=walk, certify=witnesses)
