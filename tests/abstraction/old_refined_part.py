"""The refined shard task as it was before it walked only the split boxes: the whole shard's plain
walk with the hook, on a fresh Space (the oracle of test_refined_part.py)."""
from __future__ import annotations

from lts2smv.abstraction.refined import RefineRecorder
from lts2smv.abstraction.refined_shards import RefinedPart
from lts2smv.abstraction.refined_walks import Hook, walk_refined_cells
from lts2smv.abstraction.space import unique_rows
from lts2smv.abstraction.statespace import Walker


def old_refined_part(ev, k, intervals, unsure, n_plain, n_rows) -> RefinedPart:
    if len(unsure) == 0:
        return RefinedPart(n_plain, {}, [], [], 0, [], 0)
    walker = Walker(ev, k)
    rec = RefineRecorder(ev, k, walker.space)
    rec.candidates = frozenset(int(x) for x in unsure)
    walker.recorder = Hook(rec)
    walker.run(movers=[0], only=intervals)
    n_walk, f_walk = len(rec.keys), len(rec.found)
    triples = {x: t for x in sorted(rec.candidates) if (t := rec.triples_of(x))}
    walk_refined_cells(walker, rec, k)
    space = walker.space
    assert len(space.keys) == n_plain and len(unique_rows(space.walked_rows(), n_plain)) == n_rows
    return RefinedPart(n_plain, triples, rec.keys, rec.configs, n_walk, list(rec.found.items()), f_walk)
