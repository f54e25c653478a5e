"""Command: ``lts2smv validate`` checks an LTS against the geometry, independently of the builder."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer

from lts2smv.cli.app import app, user_errors
from lts2smv.errors import InputError


@app.command("validate")
@user_errors
def validate_command(
    source: Path = typer.Argument(..., help="A system JSON (built first) or an LTS file."),
    samples: int = typer.Option(10_000, "--samples", "-n", help="Random configurations to check."),
    steps: int = typer.Option(10_000, "--steps", "-m", help="Exact motion steps to check."),
    seed: int = typer.Option(0, "--seed", help="Seed of the random configurations."),
    witness_states: int = typer.Option(1000, "--witness-states", help="Also check the LTS's own witness configuration of this many states (0: none)."),
    as_json: bool = typer.Option(False, "--json", help="Print the report as JSON."),
    workers: Optional[int] = typer.Option(None, "--workers", "-j", help="Worker processes (default: all cores)."),
    witness_dir: Optional[Path] = typer.Option(None, "--witness-dir", help="Where to write witness systems (default ./validate-witnesses, only on violations)."),
    policy: str = typer.Option("free", "--policy", help="Policy used when SOURCE is a system file."),
    batch: int = typer.Option(1, "--batch", help="Draw samples in batches: one random robot takes this many positions, the others stay (faster; every sample still uniform)."),
    certificates: bool = typer.Option(False, "--certificates", help="Replay every transition certificate (from 'lts2smv build --witnesses') instead of sampling."),
) -> None:
    """Check that random configurations map to states with the right labels, and motions to transitions."""
    if certificates:
        return certificates_command(source, policy, workers, as_json)
    from lts2smv.abstraction.build import load_lts
    from lts2smv.validating.sampling import validate, write_witnesses

    if samples < 0 or steps < 0:
        raise InputError("--samples and --steps must be 0 or more")
    if batch < 1:
        raise InputError(f"--batch {batch}: give at least 1")
    if workers is not None and workers < 1:
        raise InputError(f"--workers {workers}: give at least 1")
    if source.suffix == ".npz":
        from lts2smv.validating.lean import read_lean

        lts = read_lean(source)[0]  # big files: interned strings, certificates not kept
    else:
        lts = load_lts(source, policy=policy)
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    console = Console(stderr=True)
    with Progress(TextColumn("validate"), BarColumn(), TextColumn("{task.completed}/{task.total} chunks"), TimeElapsedColumn(), console=console, transient=True, disable=not console.is_terminal) as bar:
        task = bar.add_task("validate", total=None)

        def progress(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total)

        report = validate(lts, samples=samples, steps=steps, seed=seed, workers=workers, progress=progress, witness_states=witness_states, batch=batch)
    written: list[Path] = []
    if report.violations:
        written = write_witnesses(lts, report, witness_dir or Path("validate-witnesses"))
    data = report.to_dict()
    data["witness_files"] = [str(p) for p in written]
    if as_json:
        typer.echo(json.dumps(data, indent=1, sort_keys=True))
    else:
        fraction = data["states_hit_fraction"]
        typer.echo(f"configurations: {report.samples} (random and state witnesses; +{report.nongeneric} non-generic draws skipped)")
        typer.echo(f"motion: {report.steps} steps, {report.events} sequence changes" + ("" if report.transitions_checked else f" (transitions not checked: policy {lts.policy!r})"))
        typer.echo(f"states hit: {report.states_hit} of {report.num_states} ({fraction:.1%})")
        typer.echo(f"checked: {', '.join(report.checked)}")
        typer.echo(f"violations: {report.violations}" + "".join(f", {k} {v}" for k, v in report.counts.items() if v))
        if written:
            typer.echo(f"witnesses: {len(written)} files in {written[0].parent} (load one with 'lts2smv info')")
        typer.echo(f"time: {report.seconds:.1f} s on {report.workers} workers")
    if report.violations:
        raise typer.Exit(1)


def certificates_command(source: Path, policy: str, workers: Optional[int], as_json: bool) -> None:
    """``validate --certificates``: every transition's certificate replayed exactly; exit 1 if any fails."""
    from lts2smv.validating.certificates import check_certificates

    if workers is not None and workers < 1:
        raise InputError(f"--workers {workers}: give at least 1")
    lts, table = _certified_lts(source, policy)
    if table is None:
        raise InputError(f"{source}: the LTS has no transition certificates; rebuild it with 'lts2smv build --witnesses'")
    report = check_certificates(lts, workers=workers, certificates=table)
    if as_json:
        typer.echo(json.dumps(report.to_dict(), indent=1, sort_keys=True))
    else:
        typer.echo(f"certificates: {report.confirmed} of {report.transitions} transitions confirmed")
        typer.echo(f"violations: {report.violations}" + "".join(f", {k} {v}" for k, v in report.counts.items() if v))
        for kind, examples in report.examples.items():
            first = examples[0]
            typer.echo(f"  e.g. {kind}: {first['transition']}: {first.get('reason', 'no certificate stored')}")
        typer.echo(f"time: {report.seconds:.2f} s on {report.workers} workers ({report.rate:,.0f} transitions/s)")
    if report.violations:
        raise typer.Exit(1)


def _certified_lts(source: Path, policy: str):
    """(LTS, certificates): an LTS file as it is (an NPZ file read lean); a system file built with certificates."""
    from lts2smv.abstraction.build import build_lts, load_lts
    from lts2smv.system import parse_system, read_json
    from lts2smv.validating.lean import read_lean

    if source.suffix != ".npz":
        head = read_json(source)
        if isinstance(head, dict) and "schema" not in head:
            lts = build_lts(parse_system(head, str(source)), policy=policy, certify=True)
            return lts, lts.certificates
        lts = load_lts(source, policy=policy)
        return lts, lts.certificates
    return read_lean(source)
