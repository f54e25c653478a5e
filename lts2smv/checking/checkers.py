"""Run NuSMV, Storm (stormpy) and PRISM on an LTS; verdicts and counterexamples as LTS states."""
from __future__ import annotations

import dataclasses
import json
import os
import re
import shutil
import subprocess
import tempfile
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from lts2smv.errors import CheckerError
from lts2smv.choices import DEFAULT_ENCODING, Backend, choose
from lts2smv.exporting.common import names_for
from lts2smv.exporting.storm import storm_labeling
from lts2smv.exporting.formats import export
from lts2smv.exporting.nusmv import nusmv_specs
from lts2smv.exporting.nusmv_factored import factoring, resolve_encoding
from lts2smv.lts import LTS
from lts2smv.lts_writers import _atomic_write
from lts2smv.exporting.formulas import ltl_as_ctl, to_storm
from lts2smv.properties import Property, display

TRACE_SCHEMA = "lts2smv-trace/1"
_RESULT = re.compile(r"^-- (?:specification|invariant) (.*) is (true|false)\s*$")
_WORD = re.compile(r"^0[us]?[dD](\d+)_(\d+)$")
_CHECK = {"INVARSPEC": "check_invar", "CTLSPEC": "check_ctlspec", "LTLSPEC": "check_ltlspec"}


@dataclass(frozen=True, slots=True)
class Step:
    """One trace step: the LTS state reached and the action that led there (None for the first)."""

    state: int
    action: str | None


@dataclass(frozen=True, slots=True)
class Trace:
    """A finite path; when ``loop`` is set, the last state equals ``steps[loop]`` (a lasso)."""

    steps: tuple[Step, ...]
    loop: int | None


@dataclass(frozen=True, slots=True)
class Result:
    prop: Property
    backend: str
    holds: bool
    seconds: float
    trace: Trace | None = None


# ---------------------------------------------------------------- NuSMV

def find_nusmv() -> str | None:
    """``$NUSMV``, else ``NuSMV`` on PATH, else the binary scripts/install-nusmv.sh caches."""
    env = os.environ.get("NUSMV")
    if env:
        return env if os.access(env, os.X_OK) else None
    found = shutil.which("NuSMV")
    if found:
        return found
    cached = Path(os.environ.get("LTS2SMV_CACHE", Path.home() / ".cache" / "lts2smv")) / "nusmv-2.5.4" / "bin" / "NuSMV"
    return str(cached) if os.access(cached, os.X_OK) else None


def _unlimited_stack() -> None:  # runs in the child before exec
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_STACK)
    try:
        resource.setrlimit(resource.RLIMIT_STACK, (hard, hard))
    except (ValueError, OSError):
        pass


def nusmv_commands(specs: Sequence[dict]) -> str:
    """The batch script: quit on failure, build, check each property by name, dump traces as XML."""
    lines = ["set on_failure_script_quits 1", "go"]
    lines += [f"{_CHECK[s['section']]} -P {s['name']}" for s in specs]
    lines += ["show_traces -a -p 4 -o traces.xml", "quit"]
    return "\n".join(lines) + "\n"


def _parse_word(text: str, what: str) -> int:
    m = _WORD.match(text.strip())
    if not m:
        raise CheckerError(f"NuSMV trace: unexpected value {text!r} for {what}")
    return int(m.group(2))


def _flat_decoder(values: dict[str, str]) -> int | None:
    return _parse_word(values["state"], "state") if "state" in values else None


def factored_decoder(lts: LTS) -> Callable[[dict[str, str]], int | None]:
    """Map a trace step's variable values (factored encoding) back to the LTS state."""
    fact = factoring(lts, names_for(lts, "nusmv"))
    state_of = fact.state_of()
    variables = fact.variables

    def decode(values: dict[str, str]) -> int | None:
        if not any(v in values for v in variables):
            return None
        try:
            key = tuple(int(values.get(v, "0").strip()) for v in variables)
        except ValueError as err:
            raise CheckerError(f"NuSMV trace: unexpected value in {values!r}") from err
        if key not in state_of:
            raise CheckerError(f"NuSMV trace: {dict(zip(variables, key))} is not an LTS state")
        return state_of[key]

    return decode


def parse_nusmv_traces(xml_text: str, action_of: dict[str, str],
                       decode: Callable[[dict[str, str]], int | None] = _flat_decoder) -> list[Trace]:
    """Traces of ``show_traces -p 4`` (one XML document per trace) as LTS states and actions.

    Values missing from a step keep their previous value (``-a`` prints them all anyway).
    """
    traces = []
    for doc in xml_text.split("<?xml")[1:]:
        root = ET.fromstring("<?xml" + doc)
        steps: list[Step] = []
        pending: str | None = None
        known: dict[str, str] = {}
        for node in root.findall("node"):
            state = node.find("state")
            values = {v.get("variable"): (v.text or "") for v in state.findall("value")} if state is not None else {}
            known.update(values)
            s = decode(known) if state is not None else None
            if s is not None:
                steps.append(Step(s, pending))
            inputs = node.find("input")
            pending = None
            if inputs is not None:
                for v in inputs.findall("value"):
                    if v.get("variable") == "move":
                        pending = action_of.get((v.text or "").strip())
        loops = (root.findtext("loops") or "").split()
        loop = None
        if loops:
            loop = int(loops[0].split(".")[-1]) - 1
        traces.append(Trace(tuple(steps), loop))
    return traces


def run_nusmv(lts: LTS, properties: Sequence[Property], *, fair: bool = False, translate: bool = True,
              timeout: float | None = None, binary: str | None = None, keep: Path | None = None,
              encoding: str = DEFAULT_ENCODING) -> list[Result]:
    """Check all properties with one NuSMV run; failing ones come with a counterexample trace."""
    binary = binary or find_nusmv()
    if not binary:
        raise CheckerError("NuSMV not found: set $NUSMV or put NuSMV on PATH (bash scripts/install-nusmv.sh builds it)")
    if not properties:
        return []
    names = names_for(lts, "nusmv")
    action_of = {names.ids[a]: a for a in lts.actions}
    specs = nusmv_specs(properties, names, translate)
    with tempfile.TemporaryDirectory(prefix="lts2smv-nusmv-") as tmp:
        work = Path(keep) if keep else Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        encoding = resolve_encoding(lts, encoding)
        export(lts, "nusmv", work / "model.smv", properties, fair=fair, translate=translate, encoding=encoding)
        (work / "cmds").write_text(nusmv_commands(specs))
        start = time.perf_counter()
        try:
            proc = subprocess.run(
                [binary, "-source", "cmds", "model.smv"], cwd=work, stdin=subprocess.DEVNULL,
                capture_output=True, text=True, timeout=timeout, preexec_fn=_unlimited_stack,
            )
        except subprocess.TimeoutExpired as err:
            raise CheckerError(f"NuSMV did not finish within {timeout:g} s; raise --timeout or use --backend storm") from err
        except OSError as err:
            raise CheckerError(f"cannot run NuSMV at {binary} ({err.strerror}); fix $NUSMV") from err
        seconds = time.perf_counter() - start
        verdicts = [m.group(2) == "true" for m in map(_RESULT.match, proc.stdout.splitlines()) if m]
        if proc.returncode != 0 or len(verdicts) != len(specs):
            tail = " | ".join(line.strip() for line in (proc.stderr + proc.stdout).strip().splitlines()[-3:])
            raise CheckerError(f"NuSMV failed (exit {proc.returncode}) on {work / 'model.smv'}: {tail}")
        traces_file = work / "traces.xml"
        decode = factored_decoder(lts) if encoding == "factored" else _flat_decoder
        traces = parse_nusmv_traces(traces_file.read_text(), action_of, decode) if traces_file.exists() else []
    results, k = [], 0
    for prop, holds in zip(properties, verdicts):
        trace = None
        if not holds and k < len(traces):
            trace, k = traces[k], k + 1
        results.append(Result(prop, "nusmv", holds, seconds, trace))
    return results


# ---------------------------------------------------------------- Storm

def _stormpy():
    try:
        import stormpy  # noqa: F401
    except ImportError as err:
        raise CheckerError("Storm backend needs stormpy: pip install 'lts2smv[storm]'") from err
    return stormpy


STORM_CHUNK = 1 << 20  # transition rows handed to stormpy's matrix builder at once


def storm_model(lts: LTS):
    """The LTS as a stormpy sparse MDP: one row (choice) per transition, probability 1."""
    _stormpy()
    from stormpy.datastructures import SparseMatrixBuilder
    from stormpy.models import SparseMdp, SparseModelComponents

    n, trans = lts.num_states, lts.transitions
    starts = np.searchsorted(trans[:, 0], np.arange(n))
    has_successor = np.zeros(n, dtype=bool)
    has_successor[trans[:, 0]] = True
    if not has_successor.all():
        raise CheckerError("LTS has a state without successor; Storm would add a self-loop silently; rebuild the LTS")
    builder = SparseMatrixBuilder[float](rows=len(trans), columns=n, entries=len(trans), force_dimensions=True,
                                         has_custom_row_grouping=True, row_groups=n)
    for lo in range(0, len(trans), STORM_CHUNK):  # Python lists of one chunk at a time (about 100 bytes per entry)
        hi = min(len(trans), lo + STORM_CHUNK)
        groups = starts[(starts >= lo) & (starts < hi)]
        builder.add_next_values(list(range(lo, hi)), trans[lo:hi, 2].tolist(), [1.0] * (hi - lo), groups.tolist())
    labeling = storm_labeling(lts)
    return SparseMdp[float](SparseModelComponents[float](transition_matrix=builder.build(), state_labeling=labeling))


def storm_formula(prop: Property, ids, translate: bool = True) -> str:
    """Storm syntax; with ``translate``, LTL that has an equivalent CTL form is checked as CTL
    (``G F p`` as ``AG AF p``: graph algorithms instead of Storm's LTL-to-automaton product)."""
    if translate and prop.kind == "ltl":
        alt = ltl_as_ctl(prop.formula)
        if alt is not None:
            prop = dataclasses.replace(prop, kind=alt[0], formula=alt[1])
    return to_storm(prop, ids)


def run_storm(lts: LTS, properties: Sequence[Property], *, via: str = "memory", prism_file: Path | None = None,
              translate: bool = True) -> list[Result]:
    """Check with Storm on a model built in memory (``via='memory'``) or from the PRISM-language export."""
    stormpy = _stormpy()
    names = names_for(lts, "prism")
    formulas = [storm_formula(p, names.ids, translate) for p in properties]
    start = time.perf_counter()
    try:
        if via == "memory":
            model = storm_model(lts)
            initial = lts.initial
            parsed = [stormpy.parse_properties(f)[0] for f in formulas]
        else:
            with tempfile.TemporaryDirectory(prefix="lts2smv-storm-") as tmp:
                path = prism_file or Path(tmp) / "model.prism"
                if prism_file is None:
                    export(lts, "prism-lang", path)
                program = stormpy.parse_prism_program(str(path))
                parsed = [stormpy.parse_properties(f, program)[0] for f in formulas]
                model = stormpy.build_model(program, parsed)
            initial = model.initial_states[0]
        results = []
        for prop, formula in zip(properties, parsed):
            t = time.perf_counter()
            value = stormpy.model_checking(model, formula, only_initial_states=True)[initial]
            results.append(Result(prop, "storm", bool(value), time.perf_counter() - t))
    except (RuntimeError, ValueError) as err:
        raise CheckerError(f"Storm failed: {str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__}") from err
    build = time.perf_counter() - start - sum(r.seconds for r in results)
    return [Result(r.prop, r.backend, r.holds, r.seconds + build / max(1, len(results))) for r in results]


# ---------------------------------------------------------------- PRISM

def find_prism() -> str | None:
    return shutil.which("prism")


def run_prism(lts: LTS, properties: Sequence[Property], *, timeout: float | None = None) -> list[Result]:
    """Check with PRISM on the explicit export (``-importtrans … -mdp``); needs ``prism`` on PATH."""
    binary = find_prism()
    if not binary:
        raise CheckerError("PRISM not found: put 'prism' on PATH, or use --backend nusmv/storm")
    with tempfile.TemporaryDirectory(prefix="lts2smv-prism-") as tmp:
        base = Path(tmp) / "model"
        export(lts, "prism", base, properties)
        cmd = [binary, "-importtrans", f"{base}.tra", "-importstates", f"{base}.sta", "-importlabels", f"{base}.lab", "-mdp", f"{base}.props"]
        start = time.perf_counter()
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired as err:
            raise CheckerError(f"PRISM did not finish within {timeout:g} s") from err
        seconds = time.perf_counter() - start
    verdicts = [line.split()[1] == "true" for line in proc.stdout.splitlines() if line.startswith("Result:")]
    if proc.returncode != 0 or len(verdicts) != len(properties):
        tail = " | ".join((proc.stderr + proc.stdout).strip().splitlines()[-3:])
        raise CheckerError(f"PRISM failed (exit {proc.returncode}): {tail}")
    return [Result(p, "prism", v, seconds) for p, v in zip(properties, verdicts)]


# ---------------------------------------------------------------- all together

def available_backends() -> list[str]:
    out = []
    if find_nusmv():
        out.append("nusmv")
    try:
        _stormpy()
        out.append("storm")
    except CheckerError:
        pass
    if find_prism():
        out.append("prism")
    return out


def check(lts: LTS, properties: Sequence[Property], backends: Sequence[str], *, fair: bool = False,
          timeout: float | None = None, encoding: str = DEFAULT_ENCODING) -> list[Result]:
    """Run every requested backend; results grouped by backend, properties in the given order."""
    results = []
    for backend in backends:
        if backend == "nusmv":
            results += run_nusmv(lts, properties, fair=fair, timeout=timeout, encoding=encoding)
        elif backend == "storm":
            if fair:
                raise CheckerError("--fair is only supported by the NuSMV backend (JUSTICE constraints)")
            results += run_storm(lts, properties)
        elif backend == "prism":
            if fair:
                raise CheckerError("--fair is only supported by the NuSMV backend (JUSTICE constraints)")
            results += run_prism(lts, properties, timeout=timeout)
        else:
            choose(Backend, backend, "backend", CheckerError, " or all")
    return results


def trace_record(lts: LTS, result: Result, events) -> dict:
    """The documented JSON form of one counterexample (see docs/models.md).

    Robot positions are replayed along the path: only the acting robot moves, to its first
    exit, so robots that stand still keep their place from frame to frame.
    """
    from lts2smv.geometry.exact import format_number
    from lts2smv.checking.replay import replay

    states = [step.state for step in result.trace.steps]
    actions = [step.action for step in result.trace.steps]
    positions = replay(lts, events, states, actions)
    steps = []
    for state, action, points in zip(states, actions, positions):
        steps.append({
            "state": state,
            "action": action,
            "robots": [[format_number(c) for c in p] for p in points],
            "labels": list(lts.state_labels(state)),
        })
    return {
        "property": display(result.prop.formula),
        "kind": result.prop.kind,
        "backend": result.backend,
        "holds": result.holds,
        "loop_start": result.trace.loop,
        "steps": steps,
    }


def trace_records(lts: LTS, results: Sequence[Result]) -> list[dict]:
    """The counterexamples among ``results``, each as ``trace_record``."""
    from lts2smv.abstraction.events import compute_events
    from lts2smv.system import parse_system

    failing = [r for r in results if r.trace]
    if not failing:
        return []
    system = {k: v for k, v in lts.system_dict().items() if k != "policy"}
    events = compute_events(parse_system(system, "the LTS's system"))
    return [trace_record(lts, r, events) for r in failing]


def write_traces(lts: LTS, records: Sequence[dict], path: Path) -> None:
    """Write the counterexample ``records`` to ``path`` as JSON (schema lts2smv-trace/1)."""
    doc = {"schema": TRACE_SCHEMA, "robots": list(lts.names), "system": lts.system_dict(), "traces": list(records)}
    text = json.dumps(doc, indent=1, ensure_ascii=True) + "\n"
    _atomic_write(Path(path), lambda handle: handle.write(text.encode("ascii")))
