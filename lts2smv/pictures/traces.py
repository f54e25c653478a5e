"""Counterexample traces as pictures: reading a trace file against its system, one frame per step."""
from __future__ import annotations

import re
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Sequence

from lts2smv.errors import InputError
from lts2smv.geometry.boundary import position
from lts2smv.geometry.predicates import Point, on_segment
from lts2smv.pictures.picture import (CCW, CW, Motion, Picture, check_on_boundary, heading, picture, retitled, same_polygon, ticks,
                                      witness_points)
from lts2smv.system import RobotSystem, fmt_point, read_json


@dataclass(frozen=True, slots=True)
class TraceStep:
    state: int
    action: str | None
    robots: tuple[Point, ...]
    labels: tuple[str, ...]
    modes: tuple[tuple[str, str], ...] = ()  # (robot or "central", mode) in a product's trace


@dataclass(frozen=True, slots=True)
class Trace:
    names: tuple[str, ...]
    property: str
    steps: tuple[TraceStep, ...]
    loop: int | None = None  # a lasso: the last step equals steps[loop]
    kind: str = ""  # ltl, ctl, invar when the checker says

    @property
    def heading(self) -> str:
        lasso = f"   (lasso: the last step equals step {self.loop})" if self.loop is not None else ""
        prop = f"{self.kind.lower()}: {self.property}" if self.kind else self.property
        return f"counterexample to {prop}{lasso}" if self.kind else f"{prop}{lasso}"


def parse_trace(data: object, source: str, system: RobotSystem, index: int = 0) -> Trace:
    """Validate a trace document from ``lts2smv check --trace-out`` against ``system``.

    Two shapes are read: one trace ``{"system", "property", "steps"}``, or the checker's file
    ``{"schema": "lts2smv-trace/1", "robots", "traces": [{"property", "loop_start", "steps"}, ...]}``
    of which trace number ``index`` is taken. The polygon is compared with the system's when the
    document carries one (top level or per trace); every robot position is checked either way.
    """
    record, meta, names = _trace_record(data, source, system, index)
    if not record["steps"]:
        raise InputError(f"{source}: the trace has no steps")
    steps = [_trace_step(raw, i, source, system, meta is None) for i, raw in enumerate(record["steps"])]
    k = len(steps[0].robots)
    if any(len(s.robots) != k for s in steps):
        raise InputError(f"{source}: steps have different numbers of robots")
    if not isinstance(names, list) or len(names) != k:
        names = [f"r{i + 1}" for i in range(k)]
    loop = record.get("loop_start")
    kind = record.get("kind") if isinstance(record.get("kind"), str) else ""
    return Trace(tuple(str(x) for x in names), str(record.get("property", "")), tuple(steps), loop if isinstance(loop, int) else None, kind)


def _trace_record(data: object, source: str, system: RobotSystem, index: int) -> tuple[dict, object, object]:
    """(the trace record, its system block or None, the robot names if given), the polygon checked."""
    if not isinstance(data, dict):
        raise InputError(f"{source}: not a trace file (expected a JSON object); write one with 'lts2smv check --trace-out'")
    meta = data.get("system")
    names = data.get("robots") if isinstance(data.get("robots"), list) and all(isinstance(x, str) for x in data["robots"]) else None
    record: object = data
    if isinstance(data.get("traces"), list):
        traces = data["traces"]
        if not traces:
            raise InputError(f"{source}: the file holds no counterexample (every property held)")
        if not 0 <= index < len(traces):
            raise InputError(f"{source}: no trace {index}; the file holds traces 0..{len(traces) - 1}")
        record = traces[index]
    if not isinstance(record, dict) or not isinstance(record.get("steps"), list):
        raise InputError(f"{source}: not a trace file (expected \"steps\"); write one with 'lts2smv check --trace-out'")
    if isinstance(record.get("system"), dict):
        meta = record["system"]
    if meta is not None:
        if not isinstance(meta, dict) or not same_polygon(meta.get("polygon"), system):
            raise InputError(f"{source} was made for another system (its polygon differs from {system.source}'s)")
        if isinstance(meta.get("names"), list):
            names = meta["names"]
    return record, meta, names


def _trace_step(raw: object, i: int, source: str, system: RobotSystem, unchecked_polygon: bool) -> TraceStep:
    """Step ``i`` of a trace; without a stored polygon an off-boundary robot means another system."""
    where = f"{source}: steps[{i}]"
    if not isinstance(raw, dict) or "robots" not in raw:
        raise InputError(f"{where} has no \"robots\"")
    robots = witness_points(raw["robots"], where)
    if unchecked_polygon:
        for j, r in enumerate(robots):
            if not any(on_segment(r, *system.edge(e)) for e in range(system.n)):
                raise InputError(f"{source} was made for another system (steps[{i}] robot {j + 1} at {fmt_point(r)} is off {system.source}'s boundary)")
    check_on_boundary(robots, system, where)
    action = raw.get("action")
    labels = raw.get("labels", [])
    state = raw.get("state", -1)
    if (action is not None and not isinstance(action, str)) or not isinstance(labels, list) or not isinstance(state, int):
        raise InputError(f"{where}: \"state\" must be an integer, \"action\" a string or null and \"labels\" a list")
    modes = raw.get("modes", {})
    if not isinstance(modes, dict) or not all(isinstance(v, str) for v in modes.values()):
        raise InputError(f"{where}: \"modes\" must map each robot to its mode name")
    return TraceStep(state, action, robots, tuple(str(x) for x in labels), tuple((str(k), v) for k, v in modes.items()))


def load_trace(path: Path | str, system: RobotSystem, index: int = 0) -> Trace:
    """parse_trace of a trace file."""
    return parse_trace(read_json(path), str(path), system, index)


def _direction(action: str | None, name: str, before: Point, after: Point, vertices: Sequence[Point]) -> str:
    """cw/ccw from the action's name when it says so, else from the shorter way round."""
    if action:
        tokens = re.split(r"[^a-z0-9]+", action.lower())
        if CCW in tokens:
            return CCW
        if CW in tokens:
            return CW
    n = len(vertices)
    forward = (position(after, vertices) - position(before, vertices)) % n
    return CW if forward <= Fraction(n, 2) else CCW


def _mover(step: TraceStep, before: TraceStep, names: Sequence[str], action: str | None) -> int | None:
    """The robot the action names; else the only robot whose witness position changed."""
    if action:
        tokens = set(re.split(r"[^A-Za-z0-9_]+", action)) | set(re.split(r"[^A-Za-z0-9]+", action))
        tokens |= {t.rsplit("_", 1)[0] for t in list(tokens) if "_" in t}
        hits = [i for i, name in enumerate(names) if name in tokens]
        if len(hits) == 1:
            return hits[0]
    moved = [i for i, (a, b) in enumerate(zip(before.robots, step.robots)) if a != b]
    return moved[0] if len(moved) == 1 else None


def trace_frames(system: RobotSystem, trace: Trace) -> tuple[Picture, ...]:
    """One frame per step; from the second on, the robot that moved to get there is highlighted.

    A trace whose first step carries an action records the action taken *from* each step;
    one whose first step has ``action: null`` records the action that *led to* each step.
    """
    event = ticks(system)
    steps = trace.steps
    leads_to = steps[0].action is None
    frames = []
    for i, step in enumerate(steps):
        arriving = steps[i].action if leads_to else (steps[i - 1].action if i else None)
        motion = None
        if i:
            mover = _mover(step, steps[i - 1], trace.names, arriving)
            if mover is not None:
                d = _direction(arriving, trace.names[mover], steps[i - 1].robots[mover], step.robots[mover], system.vertices)
                motion = Motion(mover, d, heading(step.robots[mover], d, system.vertices))
        base = picture(system, step.robots, trace.names, motion=motion, event_ticks=event)
        head = f"step {i}" + (f" (state {step.state})" if step.state >= 0 else "") + (f": {arriving}" if arriving else "")
        if step.modes:
            head += "\nmodes " + " ".join(f"{who}={mode}" for who, mode in step.modes)
        dead = "  deadlock" if "deadlock" in step.labels else ""
        frames.append(retitled(base, head + "\n" + _wrap(base.title + dead)))
    return tuple(frames)


def _wrap(text: str, width: int = 44) -> str:
    """Break a label line at its double spaces into lines of about ``width`` characters."""
    lines, line = [], ""
    for word in text.split("  "):
        if line and len(line) + 2 + len(word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line}  {word}" if line else word
    lines.append(line)
    return "\n".join(lines)
