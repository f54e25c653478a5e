"""The extra walks that make the refined transitions complete (docs/refinement.md).

After robot 0's plain walks every plain state is known, with its split triples. For each box
(b, c) of the two fixed robots that holds split states, robot 0 walks again from a sample of every
cell of the refined arrangement (``refined_cells``), quiet intervals included (the plain walker
walks those once per plain state of the others, which is enough for plain states but not for the
concurrency roots that move with the others' exact positions).
"""
from __future__ import annotations

from lts2smv.abstraction.refined_cells import refined_box_samples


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
