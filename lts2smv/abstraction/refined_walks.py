"""The extra walks that make the refined transitions complete (docs/refinement.md).

After robot 0's plain walks every plain state is known, with its split triples. For each box
(b, c) of the two fixed robots that holds split states, robot 0 walks again from a sample of every
cell of the refined arrangement (``refined_cells``), quiet intervals included (the plain walker
walks those once per plain state of the others, which is enough for plain states but not for the
concurrency roots that move with the others' exact positions).
"""
from __future__ import annotations

import numpy as np

from lts2smv.abstraction.certificates import Recorder
from lts2smv.abstraction.events import Events
from lts2smv.abstraction.refined import RefineRecorder, permuted
from lts2smv.abstraction.refined_cells import refined_box_samples
from lts2smv.abstraction.statespace import Walker


class Hook:
    """The walker's recorder: refined pieces (and plain certificates), permuted roles too."""

    def __init__(self, rec: RefineRecorder):
        self.rec = rec
        self.link = rec.link  # the walker's calls go straight to the recorder

    def ignores(self, ids) -> bool:
        """Whether the moves between these states need no record: none is split (the plain move is
        the refined one) and no certificate is made."""
        rec = self.rec
        if rec.certificates is not None:
            return False
        known = rec.candidates
        if known is not None:
            if known.isdisjoint(ids):
                return True
            ids = [x for x in ids if x in known]
        return not any(rec.triples_of(x) for x in ids)

    def add_permuted(self, k: int, m: int, mapped: np.ndarray) -> None:
        if self.rec.certificates is not None:
            self.rec.certificates.add_permuted(k, m, mapped)
        permuted(self.rec, k, m, mapped)


def refined_walk(ev: Events, k: int, certify: bool = False, progress=None, complete: bool = True) -> tuple[Walker, RefineRecorder]:
    """Every plain state and every refined piece of the free system: robot 0's plain walks, the
    walks from the refined cells (unless ``complete`` is False: tests only), the other robots by
    exchanging roles."""
    walker = Walker(ev, k)
    rec = RefineRecorder(ev, k, walker.space, Recorder() if certify else None)
    walker.recorder = Hook(rec)
    walker.run(movers=[0], progress=progress)
    if complete:
        walk_refined_cells(walker, rec, k)
    walker.roles.exchange(walker.space, walker.recorder)
    return walker, rec


def refined_state_count(rec: RefineRecorder, plain: int) -> int:
    """Refined states of the free system: unsplit plain states once, split ones per value vector."""
    split = {key for key in rec.ids if rec.triples_of(key[0])}
    unsplit = sum(1 for x in range(plain) if not rec.triples_of(x))
    return unsplit + len(split)


def split_boxes(rec, space, k: int) -> dict[tuple[int, int], dict[int, set]]:
    """(b, c) -> {robot 0's interval: its split triples}, over the split plain states of ``space``."""
    boxes: dict[tuple[int, int], dict[int, set]] = {}
    for x, key in enumerate(space.keys):
        trios = rec.triples_of(x)
        if trios:
            boxes.setdefault((key[1], key[2]), {}).setdefault(key[0], set()).update(trios)
    return boxes


def walk_refined_cells(walker, rec, k: int) -> int:
    """Walk robot 0 from every refined cell of every split box; the number of walks."""
    if k == 4:
        from lts2smv.abstraction.refined4 import walk_refined_cells4

        return walk_refined_cells4(walker, rec)
    if k != 3:
        return 0
    walks = 0
    boxes = split_boxes(rec, walker.space, k)
    for (b, c), groups in sorted(boxes.items()):
        for s, u in refined_box_samples(walker.geo, b, c, groups):
            walker._walked.clear()  # walk the quiet intervals from this sample too
            walker.walk(0, {1: (b, s), 2: (c, u)})
            walks += 1
    return walks
