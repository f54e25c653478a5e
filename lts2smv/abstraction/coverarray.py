"""Covering of many states at once: triple verdicts from facts computed once per situation.

A triple of chosen pockets gets ``StateLabeler._triple``'s verdict: "meet", "no" or "unsure".
Whether its arcs share a point depends only on each arc's shape in its interval and on the
order of every two arcs' end points (``order_code``, a pair-cell fact): together, the triple's
situation. The chords' crossing directions and pocket sides are fixed by that order too, so the
three booleans of ``_triangle_inside`` flip together exactly where the determinant D of the
three window lines changes sign (along chord a the crossings with b and c swap only where
b and c meet on a, i.e. D = 0: each chord's line is its window's line, and two chords that cross
cannot turn parallel): a state's count is the count at any state of its situation,
or 3 minus it where D's sign differs. So each (state, choice, triple) row needs only D's sign
at its witness (floats with a certified error bound, else exact); the exact ``_common`` and
``_triangle_inside`` run once per situation, ``concurrency_can_change`` once per window triple.
"""
from __future__ import annotations

from fractions import Fraction
from itertools import chain, combinations
from math import lcm
from typing import Sequence

import numpy as np

from lts2smv.abstraction.codeindex import CodeIndex
from lts2smv.abstraction.labels import (Arc, Chord, StateLabeler, _chord_points, _common, _det3, _triangle_inside,
                                        _window_line)
from lts2smv.sorting import unique_sorted

MEET, NO, UNSURE = 0, 1, 2
VERDICT = {"meet": MEET, "no": NO, "unsure": UNSURE}
CODES = 81  # order_code values
SHAPES = 16  # _window_shape values
BOUND = 1e-13  # > 25 u: entry errors (t rounded, one product, one sum) and the expansion's rounding
ROWS = 100_000  # states per slice
CHOICES = 2_000_000  # at most this many (state, choice) rows per slice (unless one state has more)
CHOICE_CELLS = 4_000_000  # booleans of ``choice_table``'s pocket grids at a time


def order_code(p: Arc, q: Arc) -> int:
    """The order of two arcs' end points: the signs of the four differences, base 3."""
    code = 0
    for u in p:
        for v in q:
            code = 3 * code + (u > v) - (u < v) + 1
    return code


def choice_table(k: int, masks: np.ndarray, ranks: np.ndarray, kinds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pocket choices, one per robot, meeting pairwise, of each kind in the order the covering
    tries them: (choices of all kinds one after the other, one row each; their count per kind).

    ``kinds[n, p]``: the number of kind n's meet set in pair slot p (i < j, lexicographic), whose
    pairs ``masks`` marks and ``ranks`` numbers in the set's iteration order. Three robots:
    ``three_choices``'s order (by the place of (x, y), then of (y, z)); more: lexicographic, the
    order of ``StateLabeler._covering_many``'s search.
    """
    most = masks.shape[1]
    block = max(1, CHOICE_CELLS // max(1, most ** k))
    parts, counts = [], []
    for lo in range(0, len(kinds), block):
        part = kinds[lo:lo + block]
        ok = np.ones((len(part),) + (most,) * k, dtype=bool)
        for p, (i, j) in enumerate(combinations(range(k), 2)):
            shape = [len(part)] + [1] * k
            shape[1 + i] = shape[1 + j] = most
            ok &= masks[part[:, p]].reshape(shape)
        at = np.nonzero(ok)  # (kind, x0, ..., x_{k-1}): per kind lexicographic
        if k == 3:
            order = np.lexsort((ranks[part[at[0], 2], at[2], at[3]], ranks[part[at[0], 0], at[1], at[2]], at[0]))
            at = tuple(x[order] for x in at)
        parts.append(np.stack(at[1:], axis=1).astype(np.int64))
        counts.append(np.bincount(at[0], minlength=len(part)))
    if not parts:
        return np.zeros((0, k), dtype=np.int64), np.zeros(0, dtype=np.int64)
    return np.concatenate(parts), np.concatenate(counts).astype(np.int64)


def _distinct(columns: Sequence[np.ndarray], radices: Sequence[int]) -> tuple[list, np.ndarray, np.ndarray]:
    """The distinct rows of ``columns`` (as ints, or tuples when their mixed-radix number would
    overflow int64), the first row of each, and each row's number among them."""
    bound = 1
    for radix in radices:
        bound *= radix
    if bound < 1 << 63:
        key = np.zeros(len(columns[0]), dtype=np.int64)
        for col, radix in zip(columns, radices):
            key = key * radix + col
        uniq, first, inv = np.unique(key, return_index=True, return_inverse=True)
        return uniq.tolist(), first, inv.reshape(-1)
    uniq, first, inv = np.unique(np.stack(columns, axis=1), axis=0, return_index=True, return_inverse=True)
    return [tuple(u) for u in uniq.tolist()], first, inv.reshape(-1)


class CoverFacts:
    """What the covering keeps across calls for one system and k: window lines and shapes, and the
    verdict facts per situation and window triple (each a fact of its key alone)."""

    def __init__(self, labeler: StateLabeler):
        ev, k = labeler.ev, labeler.k
        self.labeler, self.k = labeler, k
        self.slot = {s: p for p, s in enumerate(combinations(range(k), 2))}
        self.triples = list(combinations(range(k), 3))
        self.lines = WindowLines(ev)
        self.shape = np.array([_window_shape(labeler, a, x) for a, pockets in enumerate(ev.pockets)
                               for x in range(len(pockets))], dtype=np.int64)
        self.situations = CodeIndex()  # the situation codes met so far; per number:
        self.common = np.zeros(0, dtype=bool)  # whether the arcs share a point
        self.inside = np.zeros(0, dtype=np.int8)  # inside count at one state having it ...
        self.rep_sign = np.zeros(0, dtype=np.int8)  # ... and D's sign there (0: none computed yet)
        self.turns: dict = {}  # window triple -> whether D can change sign in its box
        if self.lines.count ** 3 >= 1 << 63:
            raise ValueError(f"{self.lines.count} windows: window triples do not fit int64 keys")


class CoverArrays:
    """Covering of the open states of ``label_matrix`` (every pair slot has meeting pockets).

    ``table`` holds the pair cells' facts (``pairtable.PairTable``), ``cell_of`` each row's cell per slot.
    """

    def __init__(self, facts: CoverFacts, table, matrix: np.ndarray, cell_of: np.ndarray, witness_of):
        self.facts, self.table, self.matrix, self.cell_of, self.witness_of = facts, table, matrix, cell_of, witness_of
        self.labeler, self.k, self.slot, self.triples = facts.labeler, facts.k, facts.slot, facts.triples
        self.lines, self.shape = facts.lines, facts.shape
        self.turns = facts.turns

    def covering(self, rows: np.ndarray) -> tuple[np.ndarray, list]:
        """(covering of each of ``rows``, [(row, windows)] of those whose covering is unsure)."""
        out = np.ones(len(rows), dtype=bool)
        unsure: list = []
        for lo in range(0, len(rows), ROWS):
            part = rows[lo:lo + ROWS]
            cover, why = self._slice(part)
            out[lo:lo + len(part)] = cover
            unsure.extend(why)
        return out, unsure

    def open_choices(self, rows: np.ndarray) -> list:
        """Per row: None when some choice's pockets share a point, else the choices that only
        undecided triples leave open, each as those triples' windows ((robot, pocket index) x 3).

        A split state of such a row covers iff none of its open choices has all of them met.
        """
        out: list = []
        for lo in range(0, len(rows), ROWS):
            out.extend(self._open_slice(rows[lo:lo + ROWS]))
        return out

    def _open_slice(self, rows: np.ndarray) -> list:
        out: list = []
        for _, covering, flat_row, picks, verdict, opened in self._evaluated(rows):
            mine: list = [None if not c else [] for c in covering.tolist()]
            at = np.flatnonzero(opened)
            for r, pick, marks in zip(flat_row[at].tolist(), picks[at].tolist(), (verdict[at] == UNSURE).tolist()):
                mine[r].append(tuple(tuple((i, pick[i]) for i in rs) for rs, m in zip(self.triples, marks) if m))
            out.extend(mine)
        return out

    def _slice(self, rows: np.ndarray) -> tuple[np.ndarray, list]:
        covers, unsure = [], []
        ev, keys = self.labeler.ev, self.matrix
        for part, covering, flat_row, picks, verdict, opened in self._evaluated(rows):
            first_rows, first = np.unique(flat_row[opened], return_index=True)
            at = np.flatnonzero(opened)[first]
            for r, f in zip(first_rows.tolist(), at.tolist()):
                rs = self.triples[int(np.argmax(verdict[f] == UNSURE))]
                unsure.append((int(part[r]), tuple((i, ev.pockets[int(keys[part[r], i])][int(picks[f, i])].pivot) for i in rs)))
            covers.append(covering)
        return np.concatenate(covers), unsure

    def _evaluated(self, rows: np.ndarray):
        """``_evaluate`` of ``rows``, halved until each part's choices fit ``CHOICES``: per part (its rows,
        covering, choice rows, pockets, verdicts, and which choices of still covering rows only
        undecided triples leave open)."""
        got = self._evaluate(rows)
        if got is None:
            half = len(rows) // 2
            yield from self._evaluated(rows[:half])
            yield from self._evaluated(rows[half:])
            return
        covering, flat_row, picks, verdict = got
        opened = ~(verdict == NO).any(axis=1) & (verdict == UNSURE).any(axis=1) & covering[flat_row]
        yield rows, covering, flat_row, picks, verdict, opened

    def _evaluate(self, rows: np.ndarray):
        """(covering of each row, and for the rows not decided by their first choice: every choice's
        row, pockets and verdicts), or None when that is more than ``CHOICES`` choices (``_evaluated`` halves)."""
        k = self.k
        combo = [self.table.set_id[self.cell_of[rows, p]] for p in range(len(self.slot))]
        _, first, kind_of = _distinct(combo, [len(self.table.sets)] * len(self.slot))
        kinds = np.stack([c[first] for c in combo], axis=1)
        table, counts = choice_table(k, self.table.masks, self.table.ranks, kinds)
        starts = np.concatenate(([0], np.cumsum(counts)[:-1]))
        per_row = counts[kind_of]
        if per_row.sum() > CHOICES and len(rows) > 1:  # bound the flat arrays' memory
            return None
        params = Params(self.witness_of, rows, k)
        base = [self.lines.base[self.matrix[rows, i]] for i in range(k)]
        cell = [self.cell_of[rows, p] for p in range(len(self.slot))]
        # each row's first choice alone first: it nearly always meets, and the row is not covering
        covering = np.ones(len(rows), dtype=bool)
        tried = np.flatnonzero(per_row > 0)
        verdict = self._choice_verdicts(rows, tried, table[starts[kind_of[tried]]], params, base, cell)
        covering[tried[(verdict == MEET).all(axis=1)]] = False
        left = np.where(covering, per_row, 0)
        flat_row = np.repeat(np.arange(len(rows)), left)
        row_start = np.concatenate(([0], np.cumsum(left)[:-1]))
        picks = table[starts[kind_of][flat_row] + np.arange(len(flat_row)) - row_start[flat_row]]
        verdict = self._choice_verdicts(rows, flat_row, picks, params, base, cell)
        meets = (verdict == MEET).all(axis=1)
        covering &= np.bincount(flat_row[meets], minlength=len(rows)) == 0
        return covering, flat_row, picks, verdict

    def _choice_verdicts(self, rows, flat_row, picks, params, base, cell) -> np.ndarray:
        """Verdicts (one column per robot triple) of the choices ``picks`` of the rows ``flat_row``."""
        state = rows[flat_row]
        base, cell = [b[flat_row] for b in base], [c[flat_row] for c in cell]
        verdicts = [self._verdicts(rs, state, picks, params, flat_row, base, cell) for rs in self.triples]
        return np.stack(verdicts, axis=1).reshape(len(flat_row), len(self.triples))

    def _verdicts(self, rs: tuple[int, int, int], state: np.ndarray, picks: np.ndarray, params: "Params",
                  flat_row: np.ndarray, base: list, cell: list) -> np.ndarray:
        """The verdict of triple ``rs`` in each (state, choice) row (``StateLabeler._triple``'s).

        One exact ``_common`` and ``_triangle_inside`` per distinct situation (the three windows'
        shapes and pairwise order codes); each row's inside count follows from the sign of D at
        its witness (certified in floats, else exact) against the sign where it was computed.
        ``base[i]``, ``cell[p]``: per row, robot i's first window and slot p's pair cell.
        """
        lines, facts = self.lines, self.facts
        cols = list(rs)
        wins = [base[i] + picks[:, i] for i in cols]
        most = self.table.most
        orders = self.table.orders.reshape(-1)
        codes = [orders[(cell[self.slot[(i, j)]] * most + picks[:, i]) * most + picks[:, j]] for i, j in combinations(rs, 2)]
        key = np.zeros(len(state), dtype=np.int64)
        for col, radix in zip([self.shape[w] for w in wins] + codes, [SHAPES] * 3 + [CODES] * 3):
            key = key * radix + col
        at = facts.situations.find(key)
        miss = np.flatnonzero(at < 0)
        if len(miss):
            new, first = np.unique(key[miss], return_index=True)
            common = [self._common(rs, int(state[f]), picks[f]) for f in miss[first].tolist()]
            facts.situations.add(new)
            facts.common = np.concatenate([facts.common, np.array(common, dtype=bool)])
            facts.inside = np.concatenate([facts.inside, np.zeros(len(new), dtype=np.int8)])
            facts.rep_sign = np.concatenate([facts.rep_sign, np.zeros(len(new), dtype=np.int8)])
            at = facts.situations.find(key)
        common_row = facts.common[at]
        sign = np.zeros(len(state), dtype=np.int8)
        need = np.flatnonzero(~common_row)
        sign[need] = lines.signs([w[need] for w in wins], params.at(flat_row[need])[:, cols])
        known = sign != 0
        # a state with a certified sign, where the exact computation is done, per situation lacking one
        todo = np.flatnonzero(known & (facts.rep_sign[at] == 0))
        if len(todo):
            new, first = np.unique(at[todo], return_index=True)
            for u, f in zip(new.tolist(), todo[first].tolist()):
                facts.inside[u], facts.rep_sign[u] = self._sides(rs, int(state[f]), picks[f])
        inside, rep_sign = facts.inside[at], facts.rep_sign[at]
        verdict = np.full(len(state), -1, dtype=np.int8)
        verdict[common_row] = MEET
        ready = ~common_row & known & (rep_sign != 0)
        count = np.where(sign == rep_sign, inside, 3 - inside)
        verdict[ready & ((count == 1) | (count == 2))] = MEET
        flat = np.flatnonzero(ready & ((count == 0) | (count == 3)))
        if len(flat):
            turn = self._turns([w[flat] for w in wins])
            verdict[flat] = np.where(turn, UNSURE, np.where(count[flat] == 3, MEET, NO))
        for f in np.flatnonzero(verdict < 0).tolist():  # no certified sign: exactly, as StateLabeler does
            verdict[f] = self._verdict(rs, int(state[f]), picks[f])
        return verdict

    def _turns(self, wins) -> np.ndarray:
        """Per row, whether D of its three windows can change sign in their box (cached per triple)."""
        W = self.lines.count
        key = (wins[0] * W + wins[1]) * W + wins[2]
        uniq, first, inv = np.unique(key, return_index=True, return_inverse=True)
        todo = np.array([u for u, kv in enumerate(uniq.tolist()) if kv not in self.turns], dtype=np.int64)
        if len(todo):
            fresh = self.lines.can_turn([w[first[todo]] for w in wins])
            for u, f, t in zip(todo.tolist(), first[todo].tolist(), fresh):
                if t is None:
                    t = self.lines.can_turn_exactly([int(w[f]) for w in wins])
                self.turns[int(uniq[u])] = bool(t)
        return np.array([self.turns[kv] for kv in uniq.tolist()], dtype=bool)[inv.reshape(-1)]

    def _exact(self, rs, row: int, pick):
        intervals = [int(a) for a in self.matrix[row, :self.k]]
        params = self.witness_of(row)
        arcs = {r: self.labeler._arcs(intervals[r], params[r]) for r in rs}
        return intervals, params, arcs, tuple(int(pick[r]) for r in rs)

    def _common(self, rs, row: int, pick) -> bool:
        """Whether the three arcs share a point, exactly."""
        _, _, arcs, pockets = self._exact(rs, row, pick)
        return _common(tuple(arcs[r][x] for r, x in zip(rs, pockets)), self.labeler.total)

    def _sides(self, rs, row: int, pick) -> tuple[int, int]:
        """(inside count, sign of D) of a triple of pairwise crossing chords in one state, exactly."""
        intervals, params, arcs, pockets = self._exact(rs, row, pick)
        ev = self.labeler.ev
        trio_arcs = tuple(arcs[r][x] for r, x in zip(rs, pockets))
        trio = tuple(Chord(arc, _chord_points(ev, intervals[r], params[r], x, arc)) for r, x, arc in zip(rs, pockets, trio_arcs))
        d = _det3(*(_window_line(ev, intervals[r], x, params[r]) for r, x in zip(rs, pockets)))
        return _triangle_inside(*trio), (d > 0) - (d < 0)

    def _verdict(self, rs, row: int, pick) -> int:
        intervals, params, arcs, pockets = self._exact(rs, row, pick)
        return VERDICT[self.labeler._triple(rs, pockets, intervals, params, arcs)]


class Params:
    """The witnesses' parameters in floats, converted only for the states asked for (once each)."""

    def __init__(self, witness_of, rows: np.ndarray, k: int):
        self.witness_of, self.rows, self.k = witness_of, rows, k
        self.values = np.full((len(rows), k), np.nan)

    def at(self, local: np.ndarray) -> np.ndarray:
        todo = unique_sorted(local[np.isnan(self.values[local, 0])])
        if len(todo):
            got = map(self.witness_of, self.rows[todo].tolist())
            self.values[todo] = np.fromiter(map(float, chain.from_iterable(got)), np.float64, len(todo) * self.k).reshape(-1, self.k)
        return self.values[local]


class WindowLines:
    """Each window's line as an affine function of its robot's edge parameter, integer coefficients.

    The line through the robot and the pivot is ``alpha + t gamma`` (coordinates scaled to
    integers: a positive factor, so D keeps its sign). D in floats is certified when larger than
    ``BOUND`` times the sum of the absolute products of its expansion.
    """

    def __init__(self, ev):
        scale = 1
        for v in ev.vertices:
            scale = lcm(scale, Fraction(v.x).denominator, Fraction(v.y).denominator)
        pts = [(int(v.x * scale), int(v.y * scale)) for v in ev.vertices]
        alpha, gamma, lo, hi, base = [], [], [], [], []
        for iv, pockets in zip(ev.intervals, ev.pockets):
            base.append(len(alpha))
            r0, r1 = pts[iv.edge], pts[(iv.edge + 1) % ev.n]
            for pocket in pockets:
                p = pts[pocket.pivot]
                l0, l1 = _line(r0, p), _line(r1, p)
                alpha.append(l0)
                gamma.append(tuple(b - a for a, b in zip(l0, l1)))
                lo.append(iv.lo)
                hi.append(iv.hi)
        self.exact_lines = [(a, g, (Fraction(l), Fraction(h))) for a, g, l, h in zip(alpha, gamma, lo, hi)]
        self.count = len(alpha)
        self.base = np.array(base, dtype=np.int64)
        self.exact = all(abs(c) < 1 << 52 for row in alpha + gamma for c in row)  # floats hold them exactly
        self.alpha = np.array(alpha, dtype=np.float64).reshape(-1, 3)
        self.gamma = np.array(gamma, dtype=np.float64).reshape(-1, 3)
        self.ends = np.array([[float(l), float(h)] for l, h in zip(lo, hi)], dtype=np.float64).reshape(-1, 2)

    def signs(self, wins: Sequence[np.ndarray], params: np.ndarray) -> np.ndarray:
        """Sign of D per row at the given parameters (one column per window), 0 when not certified."""
        if not self.exact:
            return np.zeros(len(wins[0]), dtype=np.int8)
        lines, sizes = [], []
        for n, w in enumerate(wins):
            t = params[:, n:n + 1]
            lines.append(self.alpha[w] + t * self.gamma[w])
            sizes.append(np.abs(self.alpha[w]) + np.abs(t) * np.abs(self.gamma[w]))
        d = _det(*lines)
        bound = BOUND * _det(*sizes, plus=True)
        return np.where(d > bound, 1, np.where(d < -bound, -1, 0)).astype(np.int8)

    def can_turn(self, wins: Sequence[np.ndarray]) -> list:
        """Per window triple: whether D can change sign at the box corners; None when not certified."""
        signs = []
        for corner in range(8):
            params = np.stack([self.ends[w, (corner >> (2 - n)) & 1] for n, w in enumerate(wins)], axis=1)
            signs.append(self.signs(wins, params))
        signs = np.stack(signs, axis=1)
        certified = (signs != 0).all(axis=1)
        turn = (signs != signs[:, :1]).any(axis=1)
        return [bool(t) if c else None for t, c in zip(turn.tolist(), certified.tolist())]


    def can_turn_exactly(self, wins: Sequence[int]) -> bool:
        """``StateLabeler.concurrency_can_change`` in integers: D times positive denominators at
        the eight corners of the box."""
        ends = []
        for w in wins:
            a, g, box = self.exact_lines[w]
            ends.append([tuple(t.denominator * x + t.numerator * y for x, y in zip(a, g)) for t in box])
        signs = set()
        for l0 in ends[0]:
            for l1 in ends[1]:
                for l2 in ends[2]:
                    d = _det3(l0, l1, l2)
                    signs.add((d > 0) - (d < 0))
        return len(signs) != 1 or 0 in signs


def _line(r: tuple[int, int], p: tuple[int, int]) -> tuple[int, int, int]:
    """``labels._window_line`` in integers: the line through r and p."""
    return (p[1] - r[1], r[0] - p[0], p[0] * r[1] - p[1] * r[0])


def _det(a: np.ndarray, b: np.ndarray, c: np.ndarray, plus: bool = False) -> np.ndarray:
    """Row-wise 3x3 determinant of lines a, b, c (or, with ``plus``, the sum of its terms' sizes)."""
    m = 1.0 if plus else -1.0
    return (a[:, 0] * (b[:, 1] * c[:, 2] + m * b[:, 2] * c[:, 1])
            + m * a[:, 1] * (b[:, 0] * c[:, 2] + m * b[:, 2] * c[:, 0])
            + a[:, 2] * (b[:, 0] * c[:, 1] + m * b[:, 1] * c[:, 0]))


def _window_shape(labeler: StateLabeler, a: int, x: int) -> int:
    """A window's arc facts fixed in its interval: reversed, start before end, start or end at 0."""
    iv = labeler.ev.intervals[a]
    s, e = labeler._arcs_at(a, (iv.lo + iv.hi) / 2)[x]
    pivot = labeler.ev.pockets[a][x].pivot
    return (s != pivot) + 2 * (s < e) + 4 * (s == 0) + 8 * (e == 0)
