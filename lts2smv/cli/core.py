"""Commands info, build and count."""
from __future__ import annotations

import json
import os
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from lts2smv.cli.app import app, user_errors, warn
from lts2smv.abstraction.build import build_lts, initial_configuration, progress_steps, propositions
from lts2smv.errors import InputError
from lts2smv.abstraction.events import compute_events
from lts2smv.abstraction.labels import configuration_labels
from lts2smv.lts_writers import write_json, write_npz
from lts2smv.abstraction.sequence import configuration_sequence
from lts2smv.system import load_system
from lts2smv.outputs import check_writable
from lts2smv.abstraction.limits import check_event_work
from lts2smv.abstraction.budget import DEFAULT_MAX_STATES, check_state_budget

_stderr = Console(stderr=True)


@contextmanager
def progress_bar(label: str, total: int):
    """A rich progress bar on stderr; yields a callback advancing it."""
    with Progress(TextColumn(label), BarColumn(), TextColumn("{task.completed}/{task.total}"), TimeElapsedColumn(), console=_stderr, transient=True, disable=not _stderr.is_terminal) as bar:
        task = bar.add_task(label, total=total)
        yield lambda n=1: bar.advance(task, n)


@app.command()
@user_errors
def info(system_file: Path = typer.Argument(..., help="robot system JSON"), nudge: bool = typer.Option(False, help="move robots standing on event points into the next open interval")) -> None:
    """Vertices, reflex vertices, |I|, the initial state and its labels."""
    system = load_system(system_file)
    check_event_work(system)
    ev = compute_events(system)
    intervals, params = initial_configuration(system, ev, nudge, warn)
    labels = configuration_labels(ev, intervals, params)
    seq = configuration_sequence(ev, system.names, intervals, params)
    names = system.names
    active = [p for p, v in zip(propositions(names), [labels.connectivity, labels.covering, *[labels.see[s] for s in sorted(labels.see)], False]) if v]
    typer.echo(f"vertices: {system.n}")
    typer.echo(f"reflex vertices: {', '.join(f'p{i + 1}' for i in ev.reflex) or 'none'}")
    typer.echo(f"one-robot event points |I|: {len(ev.events)}")
    typer.echo(f"robots: {', '.join(names)}")
    typer.echo(f"initial state: {' '.join(seq)}")
    typer.echo(f"labels: {', '.join(active) or 'none'}")


@app.command()
@user_errors
def build(
    system_file: Path = typer.Argument(..., help="robot system JSON"),
    output: Path = typer.Option(..., "-o", "--output", help="LTS file to write (.json, or .npz for the compact binary form)"),
    policy: str = typer.Option("free", help="free, cw, ccw or package.module:function"),
    nudge: bool = typer.Option(False, help="move robots standing on event points into the next open interval"),
    max_states: int = typer.Option(DEFAULT_MAX_STATES, "--max-states", help="refuse to build when the free system (lts2smv count) has more states, with or without --algorithm; 0: no limit"),
    algorithm: Optional[Path] = typer.Option(None, "--algorithm", help="algorithm file (docs/algorithms.md): build the product with the robots' controllers"),
    cache_dir: Optional[Path] = typer.Option(None, "--cache-dir", help="free-LTS cache folder (default $LTS2SMV_CACHE or ~/.cache/lts2smv/lts)"),
    no_cache: bool = typer.Option(False, "--no-cache", help="do not read or write the free-LTS cache"),
    witnesses: bool = typer.Option(False, "--witnesses", help="store a certificate for every transition (checked by 'lts2smv validate --certificates')"),
    shards: Optional[int] = typer.Option(None, "--shards", help="split the walks into N shards run on Dask (docs/scale.md)"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="with --shards: address of an existing Dask scheduler (default: a local cluster)"),
    shard_dir: Optional[Path] = typer.Option(None, "--shard-dir", help="with --shards: folder for the shard files, kept and reused to resume (default: a temporary folder)"),
    workers: Optional[int] = typer.Option(None, "--workers", help="with --shards: worker processes of the local cluster (default: the cores)"),
) -> None:
    """Build the LTS reachable from the system's robots and write it."""
    if output.suffix not in (".json", ".npz"):
        raise InputError(f"-o {output}: unknown output type; name the file *.json or *.npz")
    sharded = any(x is not None for x in (shards, scheduler, shard_dir, workers))
    if sharded:
        from lts2smv.cli.shards import check_options, sharded_lts

        check_options(shards, scheduler, shard_dir, workers)
    check_writable([output])
    system = load_system(system_file)
    check_event_work(system)
    ev = compute_events(system)
    check_state_budget(ev, len(system.robots), max_states, str(system_file))  # the free LTS, also under an algorithm
    if algorithm is not None:
        from lts2smv.algorithms.load import load_product

        if policy != "free":
            raise InputError(f"--policy {policy} and --algorithm exclude each other; the algorithm decides the moves")
        if witnesses:
            raise InputError("--witnesses is not available with --algorithm yet; build the free LTS with --witnesses instead")
        free = (lambda: sharded_lts(system, ev, output, shards, scheduler, shard_dir, workers, "free", nudge)) if sharded else None
        loaded = load_product(system_file, algorithm, nudge=nudge, cache_dir=cache_dir, use_cache=not no_cache, warn=warn,
                              free=free)
        (write_npz if output.suffix == ".npz" else write_json)(loaded.lts, output)
        p = loaded.product
        typer.echo(f"{output}: {p.num_states} product states, {len(p.act_src)} choices, {len(loaded.lts.transitions)} transitions "
                   f"({'DTMC' if p.is_dtmc else 'MDP'}; algorithm {p.algorithm.name}, {p.free.num_states} free states)")
        return
    if sharded:
        lts = sharded_lts(system, ev, output, shards, scheduler, shard_dir, workers, policy, nudge, witnesses)
    else:
        with progress_bar("building", progress_steps(ev, len(system.robots))) as advance:
            lts = build_lts(system, policy=policy, nudge=nudge, warn=warn, progress=advance, events=ev, certify=witnesses)
    (write_npz if output.suffix == ".npz" else write_json)(lts, output)
    typer.echo(f"{output}: {lts.num_states} states, {len(lts.transitions)} transitions")


@app.command()
@user_errors
def count(
    system_file: Path = typer.Argument(..., help="robot system JSON (only the polygon is used)"),
    k: int = typer.Option(..., "-k", help="number of robots"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
    refined: bool = typer.Option(False, "--refined", help="also count the refined states (k <= 4; walks the whole free system, as build does)"),
) -> None:
    """Number of states of the free system with K labelled robots."""
    from lts2smv.abstraction.count import count_states, progress_total

    from lts2smv.system import MAX_ROBOTS

    if not 1 <= k <= MAX_ROBOTS:
        raise InputError(f"-k {k}: exact counting is implemented for 1 to {MAX_ROBOTS} robots; give -k between 1 and {MAX_ROBOTS}")
    system = load_system(system_file, require_robots=False)
    check_event_work(system)
    start = time.perf_counter()
    ev = compute_events(system)
    workers = 1 if k == 1 else min(2, os.cpu_count() or 1)
    if refined and k > 4:
        raise InputError(f"-k {k}: --refined counts refined states for 1 to 4 robots; drop --refined or give -k 4 or less")
    with progress_bar(f"counting k={k}", progress_total(ev, k)) as advance:
        states = count_states(ev, k, workers=workers, progress=advance)
    extra = {}
    if refined:
        from lts2smv.abstraction.refined_count import count_refined

        with progress_bar(f"walking k={k} for refined states", len(ev.intervals) if k in (3, 4) else 0) as advance:
            walked, extra["refined_states"] = count_refined(ev, k, progress=advance)
        if walked != states:
            raise AssertionError(f"the walk found {walked} sequences, the cluster count {states}")
    seconds = time.perf_counter() - start
    if as_json:
        typer.echo(json.dumps({"states": states, "robots": k, "event_points": len(ev.events), "seconds": round(seconds, 3), **extra}, sort_keys=True))
    elif refined:
        typer.echo(f"{states} sequences, {extra['refined_states']} refined states ({k} robots, |I| = {len(ev.events)}, {seconds:.2f} s)")
    else:
        typer.echo(f"{states} states ({k} robots, |I| = {len(ev.events)}, {seconds:.2f} s)")
