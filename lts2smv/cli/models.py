"""Commands ``export`` and ``check``: thin wrappers over lts2smv.exporting.formats and lts2smv.checking.checkers."""
from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from lts2smv.cli.app import app, user_errors
from lts2smv.errors import CheckerError, ExportError, InputError, PropertyError
from lts2smv.outputs import check_writable


def _load(path: Path, policy: str):
    from lts2smv.abstraction.build import load_lts  # lazy: building is only needed for system files

    return load_lts(path, policy)


def _load_any(path: Path, policy: str, algorithm, cache_dir, no_cache):
    """(LTS, product or None): with --algorithm, the product and its skeleton LTS."""
    if algorithm is None:
        return _load(path, policy), None
    from lts2smv.algorithms.load import load_product
    from lts2smv.cli.app import warn

    if policy != "free":
        raise InputError(f"--policy {policy} and --algorithm exclude each other; the algorithm decides the moves")
    loaded = load_product(path, algorithm, cache_dir=cache_dir, use_cache=not no_cache, warn=warn)
    return loaded.lts, loaded.product


def _properties(lts, ltl, ctl, invar, spec_file):
    from lts2smv.properties import parse_property, parse_spec_file

    props = [parse_property(t, "ltl", lts.propositions) for t in ltl]
    props += [parse_property(t, "ctl", lts.propositions) for t in ctl]
    props += [parse_property(t, "invar", lts.propositions) for t in invar]
    if spec_file is not None:
        try:
            text = spec_file.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as err:
            raise PropertyError(f"{spec_file}: cannot read the spec file ({err}); check the path") from err
        props += parse_spec_file(text, lts.propositions, str(spec_file))
    return props


_LTL = typer.Option([], "--ltl", help="LTL property over the propositions (repeatable).")
_CTL = typer.Option([], "--ctl", help="CTL property (repeatable).")
_INVAR = typer.Option([], "--invar", help="Invariant: a formula without temporal operators (repeatable).")
_SPEC = typer.Option(None, "--spec-file", help="File of lines 'ltl: φ', 'ctl: φ', 'invar: φ'.")
_POLICY = typer.Option("free", "--policy", help="Movement policy when SYSTEM is a robot system.")
_ALGORITHM = typer.Option(None, "--algorithm", help="Algorithm file (docs/algorithms.md): use the product with the robots' controllers.")
_CACHE = typer.Option(None, "--cache-dir", help="Free-LTS cache folder (default $LTS2SMV_CACHE or ~/.cache/lts2smv/lts).")
_NO_CACHE = typer.Option(False, "--no-cache", help="Do not read or write the free-LTS cache.")
_ENCODING = typer.Option(None, "--encoding", help="NuSMV state encoding: auto (default: factored when it pays), factored (interval per robot + residual) or flat (one word).")


def _encoding(encoding):
    from lts2smv.choices import DEFAULT_ENCODING, Encoding, choose

    return DEFAULT_ENCODING if encoding is None else choose(Encoding, encoding, "--encoding")


@app.command("export")
@user_errors
def export_cmd(
    source: Path = typer.Argument(..., help="Robot system JSON or LTS JSON."),
    fmt: str = typer.Option(..., "--format", "-f", help="nusmv, prism, prism-lang, drn (Storm), aut or dot."),
    out: Path = typer.Option(..., "--output", "-o", help="Output file (for prism: the stem of .tra/.sta/.lab/.props)."),
    ltl: List[str] = _LTL,
    ctl: List[str] = _CTL,
    invar: List[str] = _INVAR,
    spec_file: Optional[Path] = _SPEC,
    fair: bool = typer.Option(False, "--fair", help="NuSMV: a JUSTICE constraint per robot (it moves infinitely often)."),
    no_translate: bool = typer.Option(False, "--no-translate", help="NuSMV: keep LTL as LTLSPEC (no G p -> INVARSPEC etc.)."),
    max_states: int = typer.Option(1000, "--max-states", help="dot: refuse LTSs with more states."),
    encoding: Optional[str] = _ENCODING,
    policy: str = _POLICY,
    algorithm: Optional[Path] = _ALGORITHM,
    cache_dir: Optional[Path] = _CACHE,
    no_cache: bool = _NO_CACHE,
    open_world: bool = typer.Option(False, "--open", help="nusmv/prism-lang: the geometry as a module 'world' driven by a move input, for your own controller."),
) -> None:
    """Write the LTS as a NuSMV / PRISM / Storm DRN / Aldebaran / dot model."""
    from lts2smv.choices import Format, choose
    from lts2smv.exporting.formats import export

    choose(Format, fmt, "--format")
    if open_world:
        from lts2smv.cli.open import export_open_cmd

        return export_open_cmd(source, fmt, out, policy, bool(ltl or ctl or invar or spec_file), fair, encoding, algorithm)
    encoding = _encoding(encoding)
    lts = product = None
    if fmt in ("prism", "drn") and algorithm is None and source.suffix == ".npz":
        from lts2smv.exporting.npz_stream import streamed_lts

        lts = streamed_lts(source)  # the arrays read block by block (docs/scale.md)
    if lts is None:
        lts, product = _load_any(source, policy, algorithm, cache_dir, no_cache)
    props = _properties(lts, ltl, ctl, invar, spec_file)
    if product is not None and fmt == "drn":
        raise ExportError("drn: an algorithm's product is written with its probabilities by -f prism or -f prism-lang "
                          "(Storm reads both); use one of those")
    if product is not None and fmt in ("prism", "prism-lang"):
        from lts2smv.algorithms.mdp import export_prism, export_prism_lang

        written = (export_prism if fmt == "prism" else export_prism_lang)(product, out, props, lts)
    else:
        written = export(lts, fmt, out, props, fair=fair, translate=not no_translate, max_states=max_states, encoding=encoding)
    for path, size in written.items():
        typer.echo(f"wrote {path} ({size} bytes)")


def _verdict(holds: bool) -> str:
    return "holds" if holds else "FAILS"


def _backends(backend: str) -> list:
    """The backends named by --backend; ``all`` means every installed checker (at least one)."""
    from lts2smv.checking.checkers import available_backends
    from lts2smv.choices import Backend, choose

    if backend != "all":
        return [choose(Backend, backend, "--backend", CheckerError, " or all")]
    backends = available_backends()
    if not backends:
        raise CheckerError("no model checker found: install NuSMV (scripts/install-nusmv.sh) or stormpy")
    return backends


def _check_rows(results, answers) -> list[tuple[str, str, str]]:
    """(property, backend, verdict or value) for the table, properties before queries."""
    from lts2smv.properties import display

    rows = [(f"{r.prop.kind}: {display(r.prop.formula)}", r.backend, _verdict(r.holds)) for r in results]
    if answers:
        from lts2smv.algorithms.queries import format_value

        rows += [(f"query: {a.query.text}", a.backend, format_value(a.value)) for a in answers]
    return rows


def _check_json(results, answers, records, product) -> str:
    """The results, query values, traces (and the product's size) as one JSON document."""
    import json

    from lts2smv.properties import display

    if answers:
        from lts2smv.algorithms.queries import format_value
    doc = {"results": [{"property": display(r.prop.formula), "kind": r.prop.kind, "backend": r.backend,
                        "holds": r.holds, "seconds": round(r.seconds, 3)} for r in results],
           "queries": [{"query": a.query.text, "backend": a.backend,
                        "value": a.value if isinstance(a.value, bool) else format_value(a.value),
                        "seconds": round(a.seconds, 3)} for a in answers],
           "traces": records}
    if product is not None:
        doc["product"] = {"states": product.num_states, "choices": int(len(product.act_src)),
                          "model": "dtmc" if product.is_dtmc else "mdp", "algorithm": product.algorithm.name}
    return json.dumps(doc, indent=1, ensure_ascii=True)


def _print_table(rows) -> None:
    width = max(len("property"), *(len(r[0]) for r in rows))
    typer.echo(f"{'property':<{width}}  {'backend':<7}  verdict")
    for text, name, verdict in rows:
        typer.echo(f"{text:<{width}}  {name:<7}  {verdict}")


def _print_traces(lts, records) -> None:
    """Each counterexample step by step: move, state, robot positions, modes, labels, loop start."""
    for record in records:
        typer.echo(f"counterexample ({record['backend']}) for {record['kind']}: {record['property']}")
        for i, step in enumerate(record["steps"]):
            robots = " ".join(f"{name}=({x}, {y})" for name, (x, y) in zip(lts.names, step["robots"]))
            loop = "  <- loop starts here" if record["loop_start"] == i else ""
            move = step["action"] or "start"
            modes = f"  modes {' '.join(f'{k}={v}' for k, v in step['modes'].items())}" if "modes" in step else ""
            typer.echo(f"  {i}: {move:<8} state {step['state']}  {robots}{modes}  [{' '.join(step['labels'])}]{loop}")


@app.command("check")
@user_errors
def check_cmd(
    source: Path = typer.Argument(..., help="Robot system JSON or LTS JSON."),
    ltl: List[str] = _LTL,
    ctl: List[str] = _CTL,
    invar: List[str] = _INVAR,
    spec_file: Optional[Path] = _SPEC,
    backend: str = typer.Option("nusmv", "--backend", "-b", help="nusmv, storm, prism or all (those installed)."),
    fair: bool = typer.Option(False, "--fair", help="NuSMV only: every robot moves infinitely often."),
    trace_out: Optional[Path] = typer.Option(None, "--trace-out", help="Write counterexample traces as JSON."),
    timeout: Optional[float] = typer.Option(None, "--timeout", help="Seconds per external checker run."),
    encoding: Optional[str] = _ENCODING,
    policy: str = _POLICY,
    algorithm: Optional[Path] = _ALGORITHM,
    cache_dir: Optional[Path] = _CACHE,
    no_cache: bool = _NO_CACHE,
    query: List[str] = typer.Option([], "--query", help="With --algorithm: PRISM-style query, e.g. 'Pmax=? [F covering]' (repeatable; Storm)."),
    as_json: bool = typer.Option(False, "--json", help="Print the results as one JSON object instead of the table."),
    exact: bool = typer.Option(False, "--exact", help="Queries: exact rational arithmetic in Storm (values as fractions; slower)."),
) -> None:
    """Model-check properties; exit 0 when all hold, 1 when some fail, 2 on error."""
    from lts2smv.checking.checkers import check, trace_records, write_traces

    backends = _backends(backend)
    encoding = _encoding(encoding)
    if trace_out is not None:
        check_writable([trace_out], "--trace-out")
    if query and algorithm is None:
        raise PropertyError("--query needs --algorithm (quantitative queries are about an algorithm's product MDP)")
    lts, product = _load_any(source, policy, algorithm, cache_dir, no_cache)
    props = _properties(lts, ltl, ctl, invar, spec_file)
    queries = []
    if product is not None:
        from lts2smv.algorithms.queries import parse_query, run_queries

        queries = [parse_query(q, lts.propositions, product.is_dtmc) for q in query]
    if not props and not queries:
        extra = ", --spec-file or --query" if product is not None else " or --spec-file"
        raise PropertyError(f"no property given; pass --ltl, --ctl, --invar{extra}")
    results = check(lts, props, backends, fair=fair, timeout=timeout, encoding=encoding) if props else []
    answers = run_queries(product, queries, exact=exact, lts=lts) if queries else []
    records = trace_records(lts, results)
    if product is not None:
        from lts2smv.algorithms.traces import add_modes

        records = add_modes(product, records)
    if as_json:
        typer.echo(_check_json(results, answers, records, product))
    else:
        _print_table(_check_rows(results, answers))
        _print_traces(lts, records)
    if trace_out is not None:
        write_traces(lts, records, trace_out)
        if not as_json:
            typer.echo(f"wrote {trace_out}")
    verdicts = {r.holds for r in results} | {a.value for a in answers if isinstance(a.value, bool)}
    if len({(r.prop, r.holds) for r in results}) != len(props):
        typer.echo("warning: the backends disagree", err=True)
    raise typer.Exit(0 if verdicts <= {True} else 1)
