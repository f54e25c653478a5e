"""The refined cells of four robots per robot-0 interval (``refined4.walk_refined_cells4``).

The oracle is the per-box code it replaced, kept here only: every open cell of the whole box's
arrangement (all of robot 0's split intervals at once) and a full walk of robot 0 from each. The
refined states {(plain id, values)} and robot 0's refined rows {(src key, action, dst key)} after the
cell walks must be the same sets. The restricted walk (``walk(m, fixed, only=...)``) is checked
against the full walk it is part of.
"""
from __future__ import annotations

from lts2smv.abstraction.events import compute_events
from lts2smv.abstraction.refined import RefineRecorder
from lts2smv.abstraction.arrangement import Geometry
from lts2smv.abstraction.refined4 import (KeptCells, _box_polys, _distinct, _split_parts, box_samples, fixed_at, interval_samples4,
                                           near_groups, split_boxes4, walk_refined_cells4)
from lts2smv.abstraction.refined_walks import Hook
from lts2smv.abstraction.statespace import Walker
from lts2smv.system import load_system
from repo_paths import EXAMPLES

STAR = EXAMPLES / "twisted_star4.json"


class Links:
    """A walker recorder that keeps every move it is told of."""

    def __init__(self):
        self.seen = set()

    def link(self, m, intervals, params, x, y, before, after, crossing):
        self.seen.add((x, y, before, after, crossing))


def by_key(walker, links) -> set:
    keys = walker.space.keys
    return {(keys[x], keys[y], *rest) for x, y, *rest in links}


def rows_by_key(walker) -> set:
    keys, space = walker.space.keys, walker.space
    return {(keys[x], a, keys[y]) for x, a, y in zip(space.src, space.act, space.dst)}


def per_box_cells(walker, rec) -> int:
    """The oracle: every cell of each split box's whole arrangement, a full walk from each."""
    walks = 0
    for boxes, groups in sorted(split_boxes4(rec, walker.space).items()):
        for sample in box_samples(walker.geo, boxes, groups):
            walker._walked.clear()
            walker.walk(0, fixed_at(boxes, sample))
            walks += 1
    return walks


def refined_sets(ev, cells, shard) -> tuple[set, set, int]:
    """Refined states and robot-0 refined rows (by refined key) after robot 0's hooked walks with
    robot 1 in ``shard`` and the cell walks; and how many states the cell walks added."""
    walker = Walker(ev, 4)
    rec = RefineRecorder(ev, 4, walker.space)
    walker.recorder = Hook(rec)
    walker.run(movers=[0], only=shard)
    before = len(rec.keys)
    cells(walker, rec)
    return set(rec.keys), {(rec.keys[s], a, rec.keys[d]) for s, a, d in rec.found}, len(rec.keys) - before


def test_walks_near_each_interval_make_up_the_full_walk():
    """The moves recorded near every interval, one at a time, are the full walk's; near one interval
    only moves touching it; the restricted walks leave the quiet bookkeeping to the full walk."""
    ev = compute_events(load_system(STAR))
    count = len(ev.intervals)
    checked = 0
    for b in (0, 4):
        for sample in list(Walker(ev, 4).samples_of_others(b))[::40]:
            fixed = dict(zip((1, 2, 3), sample))
            full = Walker(ev, 4)
            full.recorder = Links()
            full.walk(0, fixed)
            near = Walker(ev, 4)
            union = set()
            for a in range(count):
                near.recorder = Links()
                near.walk(0, fixed, only={a})
                assert all(a in (before[0], after[0]) for _, _, before, after, _ in near.recorder.seen)
                union |= near.recorder.seen
            assert by_key(near, union) == by_key(full, full.recorder.seen)
            assert not near._walked and set(near.space.keys) == set(full.space.keys)
            assert rows_by_key(near) == rows_by_key(full)
            near.recorder = Links()  # a full walk after the restricted ones still walks the quiet intervals
            near.walk(0, fixed)
            assert by_key(near, near.recorder.seen) == by_key(full, full.recorder.seen)
            bare = Walker(ev, 4)  # without a recorder: the same rows, and the arcs memos untouched
            for a in range(count):
                bare.walk(0, fixed, only={a})
            assert not bare._arcs and not bare._arc_ids and rows_by_key(bare) == rows_by_key(full)
            checked += 1
    assert checked >= 4


def test_per_interval_cells_record_the_per_box_cells_refined_states_and_rows():
    """Twisted star, robot 1 in intervals 0 and 4 (64 of its 192 split boxes)."""
    ev = compute_events(load_system(STAR))
    old = refined_sets(ev, per_box_cells, [0, 4])
    new = refined_sets(ev, walk_refined_cells4, [0, 4])
    assert old[2] > 0  # the cell walks find refined states the plain walks miss
    assert new[0] == old[0]
    assert new[1] == old[1]


def test_intervals_with_the_same_plain_polynomials_share_one_decomposition():
    """``interval_samples4`` gives each interval what ``box_samples`` alone gives it, and some intervals
    of the twisted star's split boxes (robot 1 in interval 0) do share a decomposition."""
    ev = compute_events(load_system(STAR))
    walker = Walker(ev, 4)
    rec = RefineRecorder(ev, 4, walker.space)
    walker.recorder = Hook(rec)
    walker.run(movers=[0], only=[0])
    count = len(ev.intervals)
    shared = 0
    for boxes, groups in sorted(split_boxes4(rec, walker.space).items()):
        lists = []
        for a, samples in interval_samples4(walker.geo, boxes, groups):
            view = walker.geo.restricted({(a - 1) % count, a, (a + 1) % count, *boxes})
            alone = box_samples(view, boxes, near_groups(groups, a, count))
            assert samples == alone and [type(s) for p in samples for s in p] == [type(s) for p in alone for s in p]
            plain = _distinct(_box_polys(view, boxes, near_groups(groups, a, count))[0])
            if plain:
                lists.append(tuple(map(str, plain)))
        shared += len(lists) - len(set(lists))
    assert shared > 0


def test_split_parts_are_kept_per_interval_box_and_triple():
    """``_split_parts`` keeps each triple's determinant parts in the geometry (``Geometry.derived``). After
    the hooked and cell walks of the twisted star (robot 1 in interval 0), asked again for every split
    interval of every split box, last interval first, they are a fresh geometry's; and some triple of one
    box has other parts in another of its intervals, so a key without the interval would be wrong."""
    ev = compute_events(load_system(STAR))
    walker = Walker(ev, 4)
    rec = RefineRecorder(ev, 4, walker.space)
    walker.recorder = Hook(rec)
    walker.run(movers=[0], only=[0])
    walk_refined_cells4(walker, rec)
    assert walker.geo.derived
    fresh = Geometry(ev)
    differ = 0
    for boxes, groups in sorted(split_boxes4(rec, walker.space).items()):
        seen: dict = {}
        for a in sorted(groups, reverse=True):
            for trio in sorted(groups[a]):
                kept = _split_parts(walker.geo, (a, *boxes), [trio])
                assert tuple(map(str, kept)) == tuple(map(str, _split_parts(fresh, (a, *boxes), [trio])))
                differ += seen.setdefault(trio, str(kept)) != str(kept)
    assert differ > 0


def _swapped_boxes(walker, rec) -> list[tuple]:
    """Split boxes (b1, b2, b3), b2 > b3, whose swap (b1, b3, b2) is split too, with their groups."""
    boxes = split_boxes4(rec, walker.space)
    return [(b, g, boxes[(b[0], b[2], b[1])]) for b, g in sorted(boxes.items())
            if b[1] > b[2] and (b[0], b[2], b[1]) in boxes]


def _star_walker():
    ev = compute_events(load_system(STAR))
    walker = Walker(ev, 4)
    rec = RefineRecorder(ev, 4, walker.space)
    walker.recorder = Hook(rec)
    walker.run(movers=[0], only=[0])
    return walker, rec


def test_boxes_that_swap_robots_2_and_3_share_one_decomposition(monkeypatch):
    """With one ``kept`` for both, a box and its swap make about half the decompositions of the two alone."""
    from lts2smv.abstraction import refined4

    walker, rec = _star_walker()
    pairs = _swapped_boxes(walker, rec)
    assert pairs
    made = []
    inner = refined4.open_cell_points
    monkeypatch.setattr(refined4, "open_cell_points", lambda polys, box: made.append(box) or inner(polys, box))
    kept = KeptCells()
    for boxes, groups, swapped in pairs:
        interval_samples4(walker.geo, (boxes[0], boxes[2], boxes[1]), swapped, kept)
    first = len(made)
    for boxes, groups, swapped in pairs:
        interval_samples4(walker.geo, boxes, groups, kept)
    assert first > 0 and len(made) - first < first / 4  # the swapped boxes' decompositions are kept


def test_samples_from_a_decomposition_in_another_variable_order_meet_every_sign_vector_of_the_box():
    """A box's samples come from a decomposition in the variable order of ``_variable_order``. The
    oracle is the decomposition in the box's own order (s1, s2, s3): the samples have exactly its oriented
    sign vectors, one sample each, none on a zero set; boxes of both kinds, some reordered."""
    import numpy as np

    from lts2smv.abstraction.refined4 import _variable_order
    from lts2smv.geometry.cylindrical import open_cell_points
    from lts2smv.geometry.polysigns import signs_at

    walker, rec = _star_walker()
    count = len(walker.geo.ev.intervals)
    checked = reordered = 0
    for boxes, groups in sorted(split_boxes4(rec, walker.space).items())[::6]:
        for a in sorted(groups):
            view = walker.geo.restricted({(a - 1) % count, a, (a + 1) % count, *boxes})
            near = near_groups(groups, a, count)
            polys, extra, box = _box_polys(view, boxes, near)
            plain, oriented = _distinct(polys), _distinct(polys + extra)
            if not plain:
                continue
            reordered += _variable_order(plain, boxes) != (0, 1, 2)
            own = {v.tobytes() for v in signs_at(oriented, list(open_cell_points(plain, box)))}
            got = [v for v in signs_at(oriented, [tuple(map(_q, p)) for p in box_samples(view, boxes, near)])]
            assert len({v.tobytes() for v in got}) == len(got)
            assert all(np.all(v != 0) for v in got)
            assert {v.tobytes() for v in got} == own
            checked += 1
    assert checked > reordered > 0


def test_variable_order_puts_last_the_robot_in_the_fewest_polynomials():
    """Hand case: s1 in three polynomials, s2 in two, s3 in one; ties go by the intervals."""
    from lts2smv.abstraction.refined4 import CTX3, _variable_order

    s1, s2, s3 = CTX3.gens()
    assert _variable_order([s1 * s2 - 1, s1 + s3, s1 * s1 + s2 - 3], (5, 6, 7)) == (0, 1, 2)
    assert _variable_order([s1 * s2 - 1, s2 + s3, s2 * s2 + s1 - 3], (5, 6, 7)) == (1, 0, 2)
    assert _variable_order([s3 * s2 - 1, s3 + s1, s3 * s3 + s2 - 3], (5, 6, 7)) == (2, 1, 0)
    # s2 and s3 tie (one polynomial each, degree 1): the lower interval is eliminated first
    assert _variable_order([s1 * s2 - 1, s1 * s3 - 2], (5, 6, 7)) == (0, 2, 1)
    assert _variable_order([s1 * s2 - 1, s1 * s3 - 2], (5, 7, 6)) == (0, 1, 2)


def _q(x):
    from gmpy2 import mpq

    return mpq(x.numerator, x.denominator)


def test_kept_cells_drop_everything_rather_than_hold_more_than_their_limit():
    kept = KeptCells()
    kept.LIMIT = 5
    kept.put("a", [1, 2, 3])
    kept.put("b", [4, 5])
    assert kept.get("a") == [1, 2, 3] and kept.get("b") == [4, 5]
    kept.put("c", [6])
    assert kept.get("a") is None and kept.get("b") is None and kept.get("c") == [6]
