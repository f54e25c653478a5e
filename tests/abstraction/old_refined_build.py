"""The refined build's assembly as it was before it worked on plain arrays: every refined state a
Python record, sequences as token tuples, and the role exchange computing every value from the
geometry (the oracle of test_refined.py's ``test_refined_assembly_equals_the_per_state_one``)."""
from __future__ import annotations

import json
import sys

import numpy as np

from lts2smv.abstraction.refined_build import _allowed_for, _certificates, _covering, bracket
from lts2smv.abstraction.build import actions, bfs_transitions, propositions, with_idle
from lts2smv.abstraction.events import Events
from lts2smv.abstraction.labelarray import label_matrix
from lts2smv.abstraction.labels import StateLabeler
from lts2smv.abstraction.refined_walks import Hook
from lts2smv.abstraction.statespace import Walker
from lts2smv.abstraction.certificates import Recorder
from lts2smv.abstraction.refined import RefineRecorder
from lts2smv.abstraction.statetext import StateText
from lts2smv.abstraction.textarray import sequence_rows
from lts2smv.abstraction.space import pair_slots, unique_rows as _unique_rows
from lts2smv.geometry.exact import format_number
from lts2smv.lts import LTS


def _walk_refined(ev: Events, k: int, config0, certify: bool, progress, complete: bool = True, walked=None):
    """Walk with the refinement hook; the recorder, the plain space, the refined start state and rows.

    ``complete`` adds the walks from every cell of the refined arrangement (``refined_walks``);
    without them (tests only) refined transitions that need such a cell are missing. ``walked``:
    the (walker, recorder) of those walks when they were made elsewhere (``refined_shards``).
    """
    walker, rec = _refined_walk(ev, k, certify)
    space = walker.space
    plain = space.transitions()
    # Every plain state gets its refined identity; unsplit ones keep values ().
    split = np.zeros(len(space.keys), dtype=bool)
    plain_id = np.full(len(space.keys), -1, dtype=np.int64)
    for x in range(len(space.keys)):
        if rec.triples_of(x):
            split[x] = True
        else:
            plain_id[x] = rec.state(x, tuple(zip(space.keys[x][:k], space.witness[x])))
    start_plain = space.index[walker.key_of([a for a, _ in config0], [t for _, t in config0])]
    start = rec.state(start_plain, tuple(config0))
    rec.configs[start] = tuple(config0)  # the LTS's initial configuration is the system's
    keep = ~split[plain[:, 0]] & ~split[plain[:, 2]]
    simple = np.stack([plain_id[plain[keep, 0]], plain[keep, 1], plain_id[plain[keep, 2]]], axis=1)
    found = np.array(list(rec.found), dtype=np.int64).reshape(-1, 3)
    rows = _unique_rows(np.concatenate([simple, found]), len(rec.keys))
    return rec, space, start, rows


def _label_rows(space, ev: Events, k: int, xs: np.ndarray, matrix: np.ndarray, old_of: list[int], labels_of,
                dead: np.ndarray) -> np.ndarray:
    """The label matrix of the reachable refined states, in BFS order: a state's labels are its plain
    state's (``label_matrix``, once per pair cell) unless the sequence leaves its covering open, and
    those states (split ones among them) are labelled one by one from their values (``labels_of``)."""
    labels, unsure = label_matrix(ev, k, matrix, lambda r: space.witness[int(xs[r])])
    slots = pair_slots(k)
    for i in sorted({r for r, _ in unsure}):
        lab = labels_of(old_of[i])
        labels[i, 0], labels[i, 1] = lab.connectivity, lab.covering
        for p, slot in enumerate(slots):
            labels[i, 2 + p] = lab.see[slot]
    labels[:, -1] = dead
    return labels


def build_refined(system, ev: Events, policy: str, config0, certify: bool = False, warn=None, progress=None,
                  complete: bool = True, walked=None) -> LTS:
    """Walk again with the refinement hook, assemble refined states and transitions, BFS, labels."""
    k = len(system.robots)
    names = system.names
    rec, space, start, rows = _walk_refined(ev, k, config0, certify, progress, complete, walked)
    n_ref = len(rec.keys)
    offsets = np.searchsorted(rows[:, 0], np.arange(n_ref + 1))
    labeler = StateLabeler(ev, k)

    def labels_of(rid: int):
        x, values = rec.keys[rid]
        cfg = rec.configs[rid]
        lab = labeler.labels([a for a, _ in cfg], [t for _, t in cfg], space.keys[x][k:])
        if values or lab.unsure:
            lab = lab._replace(covering=_covering(labeler, cfg, space.keys[x][k:], rec.triples_of(x), values), unsure=())
        return lab

    def view_of(rid: int):
        cfg = rec.configs[rid]
        return [a for a, _ in cfg], [t for _, t in cfg], labels_of(rid)

    text = StateText(ev, names)

    def sequences(old_of: list[int], matrix: np.ndarray) -> tuple[tuple[str, ...], ...]:
        """Each refined state's tokens: its plain state's (the configuration lies in plain state x,
        whose key, a row of ``matrix``, gives them: ``sequence_rows``), then one bracket per split triple."""
        plain = sequence_rows(text, matrix)
        out = []
        for i, rid in enumerate(old_of):
            x, values = rec.keys[rid]
            seq = tuple(map(sys.intern, json.loads(plain.text(i))))  # tokens shared, as the states share them
            if values:
                cfg = rec.configs[rid]
                seq += tuple(bracket(ev, names, cfg, trio, v) for trio, v in zip(rec.triples_of(x), values))
            out.append(seq)
        return tuple(out)

    def witness(rid: int):
        cfg = rec.configs[rid]
        return text.witness([a for a, _ in cfg], [t for _, t in cfg])

    acts = actions(names)
    order, parts, dead = bfs_transitions(start, rows, offsets, _allowed_for(policy, names, ev, acts, view_of), n_ref)
    idle = len(acts)
    trans, dead_ids = with_idle(parts, dead, idle, policy, warn)
    trans = LTS.sorted_rows(trans)  # the LTS keeps its rows sorted; the certificates follow them
    props = propositions(names)
    old_of = order.tolist()
    xs = np.array([rec.keys[rid][0] for rid in old_of], dtype=np.int64)  # each refined state's plain state
    matrix = space.key_matrix()[xs]
    intervals = np.array([[a for a, _ in rec.configs[rid]] for rid in old_of], dtype=np.int32).reshape(len(old_of), k)
    edge_of = np.array([iv.edge for iv in ev.intervals], dtype=np.int32)
    return LTS(
        polygon=tuple(tuple(format_number(c) for c in v) for v in system.vertices),
        robots=witness(old_of[0]),
        names=tuple(names),
        policy=policy,
        actions=acts + (("idle",) if len(dead_ids) else ()),
        propositions=props,
        sequences=sequences(old_of, matrix),
        labels=_label_rows(space, ev, k, xs, matrix, old_of, labels_of, dead),
        robot_edges=edge_of[intervals],
        robot_intervals=intervals,
        witnesses=tuple(witness(rid) for rid in old_of),
        initial=0,
        transitions=trans,
        certificates=_certificates(rec, ev, trans, old_of, np.array([x for x, _ in rec.keys]), idle) if certify else None,
    )


class _OldHook(Hook):
    def add_permuted(self, k: int, m: int, mapped) -> None:
        if self.rec.certificates is not None:
            self.rec.certificates.add_permuted(k, m, mapped)
        permuted(self.rec, k, m, mapped)


def _refined_walk(ev: Events, k: int, certify: bool):
    from lts2smv.abstraction.refined_walks import walk_refined_cells

    walker = Walker(ev, k)
    rec = RefineRecorder(ev, k, walker.space, Recorder() if certify else None)
    walker.recorder = _OldHook(rec)
    walker.run(movers=[0])
    walk_refined_cells(walker, rec, k)
    walker.roles.exchange(walker.space, walker.recorder)
    return walker, rec


def permuted(rec: RefineRecorder, k: int, m: int, mapped: np.ndarray) -> None:
    """Refined rows of robot m: robot 0's, with the roles of robots 0 and m exchanged."""
    mine = [(key, v) for key, v in rec.found.items() if key[1] < 2]
    for (src, a, dst), (config, crossing) in mine:
        new = []
        for rid, cfg in ((src, config), (dst, None)):
            x, _ = rec.keys[rid]
            new.append(int(mapped[x]))
        swapped = list(config)
        swapped[0], swapped[m] = swapped[m], swapped[0]
        swapped = tuple(swapped)
        s2 = rec.state(new[0], swapped)
        # The destination's configuration: the source's own, past the crossing, is not stored;
        # its refined identity follows from the destination's values with the roles exchanged.
        d2 = _mapped_state(rec, dst, m, new[1])
        rec._add((s2, a + 2 * m, d2), swapped, crossing)


def _mapped_state(rec: RefineRecorder, rid: int, m: int, x2: int) -> int:
    """The refined state with robot m's role exchanged with robot 0's, of refined state rid."""
    x, values = rec.keys[rid]
    cfg = list(rec.configs[rid])
    cfg[0], cfg[m] = cfg[m], cfg[0]
    return rec.state(x2, tuple(cfg))
