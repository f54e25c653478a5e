"""The product MDP with its probabilities: merged rows, PRISM explicit and language files, Storm models.

Probabilities are exact rationals ``num / denominator``; PRISM files get them as exact decimals
when the fraction has one, else as the nearest double with 17 significant digits (PRISM reads
doubles). Storm gets doubles.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from lts2smv.errors import ExportError
from lts2smv.exporting.common import comment, names_for
from lts2smv.exporting.formats import output_paths
from lts2smv.exporting.prism import prism_props
from lts2smv.exporting.identifiers import identifier_map
from lts2smv.lts import LTS
from lts2smv.exporting.render import generate
from lts2smv.algorithms.product import Product
from lts2smv.algorithms.skeleton import product_lts
from lts2smv.sorting import unique_sorted


@dataclass(frozen=True, slots=True)
class Rows:
    """Actions (choices) with merged entries: row r is ``cols[starts[r]:starts[r+1]]`` / ``nums``."""

    src: np.ndarray
    name: np.ndarray
    starts: np.ndarray
    cols: np.ndarray
    nums: np.ndarray
    moves: np.ndarray  # expected moves of each row, over the denominator
    denominator: int


def rows(product: Product) -> Rows:
    """Merge entries of one action with the same destination (summing probabilities)."""
    act, dst, num = product.ent_act, product.ent_dst, product.ent_num
    if not _ordered_by(act, dst):  # the product stores entries by (action, destination): usually no sort
        order = np.lexsort((dst, act))
        act, dst, num = act[order], dst[order], num[order]
    head = np.ones(len(act), dtype=bool)
    head[1:] = (act[1:] != act[:-1]) | (dst[1:] != dst[:-1])
    idx = np.flatnonzero(head)
    nums = np.add.reduceat(num, idx) if len(idx) else num[:0]
    act, dst = act[idx], dst[idx]
    starts = np.searchsorted(act, np.arange(len(product.act_src) + 1))
    return Rows(product.act_src, product.act_name, starts, dst, nums, product.act_moves, product.denominator)


def _ordered_by(major: np.ndarray, minor: np.ndarray, chunk: int = 1 << 20) -> bool:
    """Whether (major, minor) pairs are in non-decreasing lexicographic order."""
    for lo in range(0, len(major) - 1, chunk):
        a, b = major[lo:lo + chunk + 1], minor[lo:lo + chunk + 1]
        da, db = np.diff(a), np.diff(b)
        if not np.all((da > 0) | ((da == 0) & (db >= 0))):
            return False
    return True


def prob_text(num: int, den: int) -> str:
    """Exact decimal when there is one (1/4 -> 0.25), else 17 significant digits."""
    f = Fraction(num, den)
    if f == 1:
        return "1"
    d = f.denominator
    while d % 2 == 0:
        d //= 2
    while d % 5 == 0:
        d //= 5
    if d == 1:
        digits = 0
        while (f * 10**digits).denominator != 1:
            digits += 1
        text = f"{(f.numerator * 10**digits) // f.denominator:0{digits + 1}d}"
        return f"{text[:-digits]}.{text[-digits:]}"
    return f"{float(f):.17g}"


def _prob_strings(r: Rows) -> np.ndarray:
    uniq = unique_sorted(r.nums)
    table = {int(u): prob_text(int(u), r.denominator) for u in uniq.tolist()}
    return table


def action_ids(product: Product) -> list[str]:
    ids = identifier_map(product.action_names, "prism")
    return [ids[a] for a in product.action_names]


def _tra_lines(product: Product, r: Rows, dtmc: bool) -> Iterator[str]:
    """Lines ``src choice dst prob action`` (DTMC: ``src dst prob``), formatted a chunk at a time
    by one %-format call over an object array (no per-line Python code)."""
    probs = _prob_strings(r)
    acts = np.array(action_ids(product), dtype=object)
    row_of = np.repeat(np.arange(len(r.src)), np.diff(r.starts))
    src = r.src[row_of]
    choice = row_of - np.searchsorted(r.src, r.src)[row_of]
    uniq = np.array(sorted(probs), dtype=np.int64)
    prob_col = np.array([probs[int(u)] for u in uniq], dtype=object)[np.searchsorted(uniq, r.nums)] if len(uniq) else r.nums
    chunk = 1 << 16
    fmt = "%d %d %s\n" if dtmc else "%d %d %d %s %s\n"
    for lo in range(0, len(row_of), chunk):
        hi = min(len(row_of), lo + chunk)
        cols = [src[lo:hi], r.cols[lo:hi], prob_col[lo:hi]] if dtmc else \
            [src[lo:hi], choice[lo:hi], r.cols[lo:hi], prob_col[lo:hi], acts[r.name[row_of[lo:hi]]]]
        table = np.empty((hi - lo, len(cols)), dtype=object)
        for j, c in enumerate(cols):
            table[:, j] = c.tolist() if c.dtype != object else c
        yield (fmt * (hi - lo)) % tuple(table.ravel().tolist())


def _sta_lines(product: Product, lts: LTS) -> Iterator[str]:
    """Lines ``s:(s,edge_r1,interval_r1,…,mode…)``, a chunk at a time by one %-format call."""
    k = len(lts.names)
    width = 2 * k + len(product.components)
    fmt = "%d:(%d," + ",".join(["%d"] * width) + ")\n"
    chunk = 1 << 16
    for lo in range(0, lts.num_states, chunk):
        hi = min(lts.num_states, lo + chunk)
        table = np.empty((hi - lo, width + 2), dtype=np.int64)
        table[:, 0] = table[:, 1] = np.arange(lo, hi)
        table[:, 2:2 + 2 * k:2] = lts.robot_edges[lo:hi]
        table[:, 3:2 + 2 * k:2] = lts.robot_intervals[lo:hi]
        table[:, 2 + 2 * k:] = product.modes[lo:hi]
        yield (fmt * (hi - lo)) % tuple(table.ravel().tolist())


def mode_columns(product: Product) -> list[str]:
    return [f"mode_{product.names[c.robot]}" if c.robot is not None else "mode" for c in product.components]


def _label_patterns(labels: np.ndarray) -> tuple[np.ndarray, list[list[int]]]:
    """(pattern number of each state, the true propositions of each pattern): rows grouped once."""
    n, width = labels.shape
    if width <= 62:
        key = labels.astype(np.int64) @ (np.int64(1) << np.arange(width, dtype=np.int64))
        uniq, inverse = np.unique(key, return_inverse=True)
        return inverse.reshape(-1), [[p for p in range(width) if (u >> p) & 1] for u in uniq.tolist()]
    uniq, inverse = np.unique(labels, axis=0, return_inverse=True)
    return inverse.reshape(-1), [np.flatnonzero(u).tolist() for u in uniq]


def _lab_lines(lts: LTS) -> Iterator[str]:
    """Lines ``s: ids`` for the states with a label (``0`` = init first), by label pattern."""
    if lts.num_states == 0:
        return
    pattern, props = _label_patterns(lts.labels)
    texts = np.array([" ".join(str(p + 1) for p in ps) for ps in props], dtype=object)
    empty = np.array([not ps for ps in props])
    chunk = 1 << 16
    for lo in range(0, lts.num_states, chunk):
        hi = min(lts.num_states, lo + chunk)
        ids = np.arange(lo, hi)
        text = texts[pattern[lo:hi]]
        keep = ~empty[pattern[lo:hi]]
        if lo <= lts.initial < hi:
            i = lts.initial - lo
            text[i] = "0" + (" " + text[i] if keep[i] else "")
            keep[i] = True
        m = int(keep.sum())
        table = np.empty((m, 2), dtype=object)
        table[:, 0] = ids[keep].tolist()
        table[:, 1] = text[keep]
        yield ("%d: %s\n" * m) % tuple(table.ravel().tolist())


def mode_legend(product: Product) -> str:
    """One comment line: which mode each value of the mode columns means."""
    parts = []
    for col, c in zip(mode_columns(product), product.components):
        parts.append(f"{col}: " + ", ".join(f"{i}={m}" for i, m in enumerate(c.controller.modes)))
    return "; ".join(parts)


def export_prism(product: Product, out: Path, properties: Sequence = (), lts: LTS | None = None) -> dict[Path, int]:
    """PRISM explicit files (.tra with probabilities, .sta with mode columns, .lab, .props);
    ``lts``: the product's skeleton when the caller has it."""
    lts = lts if lts is not None else product_lts(product)
    r = rows(product)
    dtmc = product.is_dtmc
    names = names_for(lts, "prism")
    paths = output_paths("prism", out)
    for path in paths:
        if not path.parent.is_dir():
            raise ExportError(f"{path}: folder {path.parent} does not exist; create it first")
    variables = ["s"]
    for e, i in zip(names.edges, names.intervals):
        variables += [e, i]
    variables += mode_columns(product)
    tra_head = f"{lts.num_states} {len(r.cols)}" if dtmc else f"{lts.num_states} {len(r.src)} {len(r.cols)}"
    contexts = [
        ("prism_mdp.tra.j2", {"head": tra_head, "chunks": _tra_lines(product, r, dtmc)}),
        ("prism_mdp.sta.j2", {"variables": ",".join(variables), "chunks": _sta_lines(product, lts)}),
        ("prism_mdp.lab.j2", {"label_names": " ".join(f'{i}="{n}"' for i, n in
                                                       [(0, "init")] + [(p + 1, names.props[p]) for p in range(len(lts.propositions))]),
                              "chunks": _lab_lines(lts)}),
        ("prism.props.j2", {"properties": prism_props(properties, names)}),
    ]
    return {path: generate(t, ctx, path) for path, (t, ctx) in zip(paths, contexts)}


def _commands(product: Product, r: Rows) -> Iterator[str]:
    probs = _prob_strings(r)
    acts = action_ids(product)
    starts, cols, nums = r.starts.tolist(), r.cols.tolist(), r.nums.tolist()
    dtmc = product.is_dtmc
    for i, (s, a) in enumerate(zip(r.src.tolist(), r.name.tolist())):
        body = " + ".join(f"{probs[nums[j]]}:(s'={cols[j]})" for j in range(starts[i], starts[i + 1]))
        yield f"  [{'' if dtmc else acts[a]}] s={s} -> {body};\n"


def export_prism_lang(product: Product, out: Path, properties: Sequence = (), lts: LTS | None = None) -> dict[Path, int]:
    """One PRISM-language module (mdp, or dtmc when every state has one action), labels and rewards."""
    from lts2smv.exporting.prism import prism_set

    lts = lts if lts is not None else product_lts(product)
    r = rows(product)
    names = names_for(lts, "prism")
    n = lts.num_states
    acts = action_ids(product)
    seen, moves = set(), []
    for i in np.flatnonzero(r.moves).tolist():  # one reward item per (state, action label): equal by construction
        act = "" if product.is_dtmc else acts[int(r.name[i])]
        if (int(r.src[i]), act) not in seen:
            seen.add((int(r.src[i]), act))
            moves.append((act, int(r.src[i]), prob_text(int(r.moves[i]), r.denominator)))
    ctx = {
        "header": comment(f"lts2smv: {n} states, {len(r.src)} choices, robots {', '.join(lts.names)}, algorithm "
                           f"{product.algorithm.name}; {mode_legend(product)}"),
        "kind": "dtmc" if product.is_dtmc else "mdp",
        "max_state": n - 1,
        "commands": _commands(product, r),
        "labels": [{"name": names.props[p], "lines": prism_set(lts.labels[:, p], n)} for p in range(len(lts.propositions))],
        "moves": moves,
        "properties": prism_props(properties, names),
    }
    path = Path(out)
    if not path.parent.is_dir():
        raise ExportError(f"{path}: folder {path.parent} does not exist; create it first")
    return {path: generate("prism_lang_mdp.prism.j2", ctx, path)}
