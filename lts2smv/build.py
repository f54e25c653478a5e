"""From a robot system to its LTS: initial state, free state space, policy, reachable part."""
from __future__ import annotations

import json
from collections import deque
from fractions import Fraction
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from .errors import InputError, NotGenericError
from .events import Events, boundary_pos, compute_events
from .exact import format_number
from .labels import configuration_labels
from .lts import LTS, read_lts
from .policy import StateView, resolve_policy
from .sequence import configuration_sequence
from .statespace import Space, Walker
from .system import RobotSystem, fmt_point, load_system, parse_system


def propositions(names: Sequence[str]) -> tuple[str, ...]:
    k = len(names)
    see = [f"see_{names[i]}_{names[j]}" for i in range(k) for j in range(i + 1, k)]
    return ("connectivity", "covering", *see, "deadlock")


def actions(names: Sequence[str]) -> tuple[str, ...]:
    return tuple(f"{r}_{d}" for r in names for d in ("cw", "ccw"))


def _coincidence(ev: Events, names, intervals, params, i: int, j: int) -> str | None:
    """Description of two movers of robots i and j at one point, or None."""
    a, b = intervals[i], intervals[j]
    for comp in ev.comparisons.get((a, b), ()):
        A, B = ev.movers[a][comp.first], ev.movers[b][comp.second]
        if A.map(params[i]) == B.map(params[j]):
            where = ev.point_at(A.edge, A.map(params[i]))
            return f"{names[i]}{A.suffix} and {names[j]}{B.suffix} coincide at {fmt_point(where)}"
    return None


def initial_configuration(system: RobotSystem, ev: Events, nudge: bool = False, warn: Callable[[str], None] | None = None) -> tuple[list[int], list[Fraction]]:
    """Each robot's interval and edge parameter; a non-generic start is an error unless nudged."""
    intervals: list[int] = []
    params: list[Fraction] = []
    for i, r in enumerate(system.robots):
        e, t = boundary_pos(r, system.vertices)
        a = ev.interval_of((e, t))
        problem = None
        if a is None:
            problem = f"stands exactly on the event point {ev.event_name((e, t))}"
        else:
            for j in range(i):
                clash = _coincidence(ev, system.names, intervals + [a], params + [t], j, i)
                if clash:
                    problem = f"is not in general position: {clash}"
                    break
        if problem and not nudge:
            raise NotGenericError(
                f"{system.source}: robots[{i}] {fmt_point(r)} {problem}; move it slightly along the boundary or pass --nudge"
            )
        if problem:
            a, t = _nudged(system, ev, intervals, params, e, t)
            if warn:
                warn(f"robots[{i}] {fmt_point(r)} {problem}; nudged to {fmt_point(ev.point_at(ev.intervals[a].edge, t))}")
        intervals.append(a)
        params.append(t)
    return intervals, params


def _nudged(system, ev: Events, intervals, params, e: int, t: Fraction) -> tuple[int, Fraction]:
    """A generic position just clockwise of (e, t), inside the next open interval."""
    a = ev.interval_of((e, t))
    if a is None:
        a = ev.events.index((e, t))
    iv = ev.intervals[a]
    lo = max(t, iv.lo)
    step = (iv.hi - lo) / 2
    i = len(intervals)
    while True:
        cand = lo + step
        if all(_coincidence(ev, system.names, intervals + [a], params + [cand], j, i) is None for j in range(i)):
            return a, cand
        step /= 2


def free_space(ev: Events, k: int, progress: Callable[[int], None] | None = None) -> Space:
    """All states and transitions of k robots moving freely."""
    return Walker(ev, k).run(progress=progress)


def _view(names, order, intervals, ev: Events, labels_now) -> StateView:
    k = len(names)
    sees = {}
    for (i, j), v in labels_now.see.items():
        sees[(names[i], names[j])] = v
        sees[(names[j], names[i])] = v
    active = set()
    if labels_now.connectivity:
        active.add("connectivity")
    if labels_now.covering:
        active.add("covering")
    active.update(f"see_{names[i]}_{names[j]}" for (i, j), v in labels_now.see.items() if v)
    return StateView(
        names=tuple(names),
        order=tuple(order),
        edges={names[r]: ev.intervals[intervals[r]].edge + 1 for r in range(k)},
        intervals={names[r]: intervals[r] for r in range(k)},
        sees=sees,
        labels=frozenset(active),
    )


def build_lts(
    system: RobotSystem,
    policy: str = "free",
    nudge: bool = False,
    warn: Callable[[str], None] | None = None,
    progress: Callable[[int], None] | None = None,
    events: Events | None = None,
) -> LTS:
    """The part of the LTS reachable from the initial configuration under ``policy``."""
    ev = events or compute_events(system)
    k = len(system.robots)
    if not 1 <= k <= 3:
        raise InputError(f"{system.source}: {k} robots; the exact LTS builder handles 1 to 3 robots (use 'lts2smv count' for more)")
    decide = resolve_policy(policy)
    intervals0, params0 = initial_configuration(system, ev, nudge, warn)
    space = free_space(ev, k, progress)
    walker_key = Walker(ev, k).key_of(intervals0, params0)
    start = space.index.get(walker_key)
    if start is None:
        raise AssertionError("the initial configuration's state was not enumerated")
    rows = space.transitions()
    order = np.argsort(rows[:, 0], kind="stable")
    rows = rows[order]
    offsets = np.searchsorted(rows[:, 0], np.arange(len(space.keys) + 1))
    names = system.names
    acts = actions(names)
    act_index = {a: i for i, a in enumerate(acts)}
    props = propositions(names)
    new_id = {start: 0}
    queue = deque([start])
    seq_out, lab_out, edges_out, ivs_out, wit_out, trans = [], [], [], [], [], []
    deadlocks = 0
    while queue:
        old = queue.popleft()
        key = space.keys[old]
        ivs = list(key[:k])
        params = space.witness[old] if old != start else tuple(params0)
        labels_now = configuration_labels(ev, ivs, params)
        seq = configuration_sequence(ev, names, ivs, params)
        order_names = [tok for tok in seq if tok in names]
        enabled = decide(_view(names, order_names, ivs, ev, labels_now))
        unknown = sorted(set(enabled) - set(acts))
        if unknown:
            raise InputError(f"--policy {policy}: returned unknown move {unknown[0]!r}; moves are {', '.join(acts)}")
        src = new_id[old]
        chosen = {act_index[a] for a in enabled}
        lo, hi = offsets[old], offsets[old + 1]
        any_move = False
        for _, a, dst in rows[lo:hi]:
            if int(a) not in chosen:
                continue
            any_move = True
            if dst not in new_id:
                new_id[int(dst)] = len(new_id)
                queue.append(int(dst))
            trans.append((src, int(a), new_id[int(dst)]))
        flags = [labels_now.connectivity, labels_now.covering, *[labels_now.see[p] for p in sorted(labels_now.see)], not any_move]
        if not any_move:
            deadlocks += 1
            trans.append((src, len(acts), src))
        seq_out.append(seq)
        lab_out.append(flags)
        edges_out.append([ev.intervals[a].edge for a in ivs])
        ivs_out.append(ivs)
        wit_out.append(tuple(tuple(format_number(c) for c in ev.point_at(ev.intervals[a].edge, t)) for a, t in zip(ivs, params)))
    if deadlocks and warn:
        warn(f"{deadlocks} reachable state(s) enable no move under policy {policy!r}; they are labelled 'deadlock' and loop on 'idle'")
    return LTS(
        polygon=tuple(tuple(format_number(c) for c in v) for v in system.vertices),
        robots=wit_out[0],
        names=tuple(names),
        policy=policy,
        actions=acts + (("idle",) if deadlocks else ()),
        propositions=props,
        sequences=tuple(seq_out),
        labels=np.array(lab_out, dtype=bool).reshape(len(seq_out), len(props)),
        robot_edges=np.array(edges_out, dtype=np.int32),
        robot_intervals=np.array(ivs_out, dtype=np.int32),
        witnesses=tuple(wit_out),
        initial=0,
        transitions=np.array(trans, dtype=np.int64).reshape(-1, 3),
    )


def load_lts(path: Path | str, policy: str = "free", nudge: bool = False, warn: Callable[[str], None] | None = None) -> LTS:
    """An LTS file as it is, or the LTS built from a robot-system file."""
    path = Path(path)
    if path.suffix == ".npz":
        return read_lts(path)
    try:
        head = json.loads(path.read_text())
    except OSError as err:
        raise InputError(f"{path}: cannot read the file ({err.strerror}); check the path") from err
    except json.JSONDecodeError as err:
        raise InputError(f"{path}: not valid JSON at line {err.lineno} column {err.colno} ({err.msg})") from err
    if isinstance(head, dict) and "schema" in head:
        return read_lts(path)
    return build_lts(parse_system(head, str(path)), policy=policy, nudge=nudge, warn=warn)
