"""From a robot system to its LTS: initial state, free state space, policy, reachable part."""
from __future__ import annotations

from fractions import Fraction
from pathlib import Path
from typing import Callable

import numpy as np

from lts2smv.errors import InputError, NotGenericError
from lts2smv.abstraction.events import Events, compute_events
from lts2smv.geometry.boundary import locate
from lts2smv.abstraction.certificates import Recorder, for_rows as certificates_for_rows
from lts2smv.geometry.exact import format_number
from lts2smv.abstraction.labelarray import label_matrix
from lts2smv.abstraction.labels import StateLabeler
from lts2smv.lts import LTS, TextRows, read_lts
from lts2smv.abstraction.policy import StateView, enabled_moves, resolve_policy
from lts2smv.abstraction.reach import reachable, sort_rows_in_place
from lts2smv.abstraction.statetext import StateText
from lts2smv.abstraction.textarray import sequence_rows, witness_rows
from lts2smv.abstraction.space import Space, pair_slots
from lts2smv.abstraction.statespace import Walker
from lts2smv.collector import paused
from lts2smv.naming import actions, propositions  # noqa: F401  (re-exported: build.propositions)
from lts2smv.system import MAX_ROBOTS, RobotSystem, fmt_point, parse_system, read_json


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
        e, t = locate(r, system.vertices)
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


def _view(names, intervals, params, ev: Events, labels_now) -> StateView:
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
    order = sorted(range(k), key=lambda r: ev.intervals[intervals[r]].edge + params[r])
    return StateView(
        names=tuple(names),
        order=tuple(names[r] for r in order),
        edges={names[r]: ev.intervals[intervals[r]].edge + 1 for r in range(k)},
        intervals={names[r]: intervals[r] for r in range(k)},
        sees=sees,
        labels=frozenset(active),
    )


def _label_rows(shared: tuple, task: tuple[int, int]) -> tuple[np.ndarray, list]:
    """Label rows for states order[lo:hi] (run in a worker sharing the space)."""
    lo, hi = task
    space, ev, k, order = shared
    labeler = StateLabeler(ev, k)
    slots = pair_slots(k)
    rows = np.zeros((hi - lo, 3 + len(slots)), dtype=bool)
    unsure = []
    for i in range(lo, hi):
        old = int(order[i])
        key = space.keys[old]
        lab = labeler.labels(key[:k], space.witness[old], key[k:])
        if lab.unsure:
            unsure.append((i, lab.unsure[0]))
        rows[i - lo, 0] = lab.connectivity
        rows[i - lo, 1] = lab.covering
        for p, slot in enumerate(slots):
            rows[i - lo, 2 + p] = lab.see[slot]
    return rows, unsure


def state_labels(space: Space, ev: Events, k: int, order: np.ndarray) -> tuple[np.ndarray, list]:
    """Label matrix in BFS order (last column, deadlock, left False) and the undecided states.

    Pair facts once per distinct pair cell (``labelarray``); ``_label_rows`` is the per-state form.
    """
    old_of = order.tolist()
    matrix = space.key_matrix()[order]
    witness = space.witness
    return label_matrix(ev, k, matrix, lambda r: witness[old_of[r]])


BUILTIN_MOVES = {"free": ("cw", "ccw"), "cw": ("cw",), "ccw": ("ccw",)}


def _bfs(start: int, rows: np.ndarray, offsets: np.ndarray, allowed: Callable[[int, np.ndarray], np.ndarray]) -> tuple[np.ndarray, list[np.ndarray]]:
    """Queue order of breadth-first search; ``allowed(state, its rows)`` filters rows."""
    order = [start]
    seen = {start}
    kept: list[np.ndarray] = []
    head = 0
    while head < len(order):
        s = order[head]
        head += 1
        mine = allowed(s, rows[offsets[s]:offsets[s + 1]])
        kept.append(mine)
        for d in mine[:, 2].tolist():
            if d not in seen:
                seen.add(d)
                order.append(d)
    return np.array(order, dtype=np.int64), kept


def build_lts(
    system: RobotSystem,
    policy: str = "free",
    nudge: bool = False,
    warn: Callable[[str], None] | None = None,
    progress: Callable[[int], None] | None = None,
    events: Events | None = None,
    certify: bool = False,
    walk: Callable[[Events, int, Callable | None], Walker] | None = None,
) -> LTS:
    """The part of the LTS reachable from the initial configuration under ``policy``.

    ``certify`` also stores a certificate for every transition (``lts2smv.certificates``).
    ``walk(events, k, progress)``, if given, supplies the walked free space (a sharded build's merge).
    Without it, big systems walk on all cores (``local_shards``); the LTS is the same.
    """
    ev = events or compute_events(system)
    k = len(system.robots)
    if not 1 <= k <= MAX_ROBOTS:
        raise InputError(f"{system.source}: {k} robots; the exact LTS builder handles 1 to {MAX_ROBOTS} robots (use 'lts2smv count' for more)")
    decide = resolve_policy(policy)
    if walk is None:
        from lts2smv.abstraction.local_shards import local_build, parallel_walks

        workers = parallel_walks(ev, k, policy, certify, policy in BUILTIN_MOVES)
        if workers > 1:
            initial_configuration(system, ev, nudge)  # a start that is not generic fails before the walks
            return local_build(system, ev, workers, policy, nudge, warn, progress)
    intervals0, params0 = initial_configuration(system, ev, nudge, warn)
    walker, start = _walked_space(ev, k, intervals0, params0, certify, progress, walk)
    with paused():
        return _reached_lts(system, ev, walker, start, policy, decide, intervals0, params0, certify, warn, progress)


def _reached_lts(system: RobotSystem, ev: Events, walker: Walker, start: int, policy: str, decide, intervals0, params0,
                 certify: bool, warn, progress) -> LTS:
    """The LTS from the walked free space: the reachable part, its labels, or the refined build if some are unsure."""
    k = len(system.robots)
    space = walker.space
    acts = actions(system.names)
    order, parts, dead = _reach(space, start, system.names, ev, k, policy, decide, acts)
    space.drop_transitions()  # the reachable rows are in ``parts``
    idle = len(acts)
    trans, dead_ids = with_idle(parts, dead, idle, policy, warn)
    labels, unsure = state_labels(space, ev, k, order)
    labels[:, -1] = dead
    if unsure:  # some covering is not decided by the sequence (k = 3, 4): split those states
        from lts2smv.abstraction.refined_build import build_refined

        return build_refined(system, ev, policy, tuple(zip(intervals0, params0)), certify, warn, progress)
    certificates = certificates_for_rows(ev, walker.recorder, trans, order.tolist(), idle) if certify else None
    if not certify:  # sorted here in place, so the LTS keeps the rows without another sorted copy
        trans = sort_rows_in_place(trans)
    acts_out = acts + (("idle",) if len(dead_ids) else ())
    return _assemble(system, ev, space, order, policy, acts_out, labels, trans, certificates)


def _walked_space(ev: Events, k: int, intervals0, params0, certify: bool, progress, walk=None) -> tuple[Walker, int]:
    """The free state space walked (with a certificate recorder if asked) and the initial state's id."""
    if walk is not None:
        walker = walk(ev, k, progress)
        space = walker.space
    else:
        walker = Walker(ev, k)
        if certify:
            walker.recorder = Recorder()
        with paused():
            space = walker.run(progress=progress)
    start = space.index[walker.key_of(intervals0, params0)]
    space.witness[start] = tuple(params0)
    return walker, start


def _reach(space: Space, start: int, names, ev: Events, k: int, policy: str, decide, acts) -> tuple[np.ndarray, list, np.ndarray]:
    """States reachable under ``policy`` in BFS order, their kept transitions (new ids), the dead ones."""
    rows = space.transitions()
    if policy in BUILTIN_MOVES:
        ok = np.array([a.rsplit("_", 1)[1] in BUILTIN_MOVES[policy] for a in acts], dtype=bool)
        order, trans, dead = reachable(start, rows, len(space.keys), ok)
        return order, [trans], dead
    offsets = np.searchsorted(rows[:, 0], np.arange(len(space.keys) + 1))
    allowed = policy_filter(policy, decide, names, ev, acts, _state_view_of(space, ev, k))
    return bfs_transitions(start, rows, offsets, allowed, len(space.keys))


def bfs_transitions(start: int, rows: np.ndarray, offsets: np.ndarray, allowed, num_states: int) -> tuple[np.ndarray, list, np.ndarray]:
    """BFS order under ``allowed``, the kept transitions renumbered in that order, and the dead states."""
    order, kept = _bfs(start, rows, offsets, allowed)
    new_id = np.full(num_states, -1, dtype=np.int64)
    new_id[order] = np.arange(len(order))
    dead = np.array([len(m) == 0 for m in kept], dtype=bool)
    parts = [np.stack([np.full(len(m), i), m[:, 1], new_id[m[:, 2]]], axis=1) for i, m in enumerate(kept) if len(m)]
    return order, parts, dead


def with_idle(parts: list, dead: np.ndarray, idle: int, policy: str, warn) -> tuple[np.ndarray, np.ndarray]:
    """All transitions, with an ``idle`` self-loop on every dead state (warned about), and the dead ids."""
    dead_ids = np.flatnonzero(dead)
    if len(dead_ids):
        parts.append(np.stack([dead_ids, np.full(len(dead_ids), idle), dead_ids], axis=1))
        if warn:
            warn(idle_warning(len(dead_ids), policy))
    if len(parts) == 1:
        return parts[0], dead_ids
    return (np.concatenate(parts) if parts else np.zeros((0, 3), np.int64)), dead_ids


def idle_warning(count: int, policy: str) -> str:
    return f"{count} reachable state(s) enable no move under policy {policy!r}; they are labelled 'deadlock' and loop on 'idle'"


def _state_view_of(space: Space, ev: Events, k: int) -> Callable:
    """view_of(state): its intervals, witness parameters and labels (labels computed once per state)."""
    labeler = StateLabeler(ev, k)
    label_cache: dict[int, object] = {}

    def view_of(s: int):
        key = space.keys[s]
        hit = label_cache.get(s)
        if hit is None:
            hit = labeler.labels(key[:k], space.witness[s], key[k:])
            label_cache[s] = hit
        return key[:k], space.witness[s], hit

    return view_of


def policy_filter(policy: str, decide, names, ev: Events, acts, view_of) -> Callable[[int, np.ndarray], np.ndarray]:
    """allowed(state, its rows): the rows of the moves the user policy ``decide`` enables in that state.

    ``view_of(state)`` gives the state's (intervals, parameters, labels); shared with the refined build.
    """
    act_index = {a: i for i, a in enumerate(acts)}

    def allowed(s: int, mine: np.ndarray) -> np.ndarray:
        intervals, params, lab = view_of(s)
        enabled = enabled_moves(decide, policy, _view(names, intervals, params, ev, lab), acts)
        chosen = np.zeros(len(acts), dtype=bool)
        chosen[[act_index[a] for a in enabled]] = True
        return mine[chosen[mine[:, 1]]]

    return allowed


def _assemble(system: RobotSystem, ev: Events, space: Space, order: np.ndarray, policy: str, acts, labels: np.ndarray,
              trans: np.ndarray, certificates) -> LTS:
    """The LTS of the reachable states: sequences and witnesses as lazily formatted text rows."""
    names = system.names
    k, n = len(names), len(order)
    old_of = order.tolist()
    matrix = space.key_matrix()[order]
    key_rows = matrix[:, :k].astype(np.int32)
    edge_of = np.array([iv.edge for iv in ev.intervals], dtype=np.int32)
    text = StateText(ev, names)
    keys, params = space.keys, space.witness

    def sequence(i: int) -> tuple[str, ...]:
        return text.sequence(keys[old_of[i]])

    def witness(i: int) -> tuple[tuple[str, str], ...]:
        old = old_of[i]
        return text.witness(keys[old][:k], params[old])

    seq_rows = sequence_rows(text, matrix)
    wit_rows = witness_rows(text, key_rows, [params[o] for o in old_of])

    return LTS(
        polygon=tuple(tuple(format_number(c) for c in v) for v in system.vertices),
        robots=witness(0),
        names=tuple(names),
        policy=policy,
        actions=acts,
        propositions=propositions(names),
        sequences=TextRows(n, sequence, seq_rows.text, seq_rows.texts, table=seq_rows),
        labels=labels,
        robot_edges=edge_of[key_rows],
        robot_intervals=key_rows,
        witnesses=TextRows(n, witness, wit_rows.text, wit_rows.texts, table=wit_rows),
        initial=0,
        transitions=trans,
        certificates=certificates,
    )


def load_lts(path: Path | str, policy: str = "free", nudge: bool = False, warn: Callable[[str], None] | None = None) -> LTS:
    """An LTS file as it is, or the LTS built from a robot-system file."""
    path = Path(path)
    if path.suffix == ".npz":
        return read_lts(path)
    head = read_json(path)
    if isinstance(head, dict) and "schema" in head:
        return read_lts(path)
    return build_lts(parse_system(head, str(path)), policy=policy, nudge=nudge, warn=warn)


def progress_steps(ev: Events, k: int) -> int:
    """How many times ``build_lts`` advances its progress callback: once per interval robot 0 starts from."""
    return len(ev.intervals) if k > 1 else 0
