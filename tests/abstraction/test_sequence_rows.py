"""``textarray.sequence_rows`` against ``StateText.sequence_json`` state by state and against the
previous implementation (``old_sequence_rows``) piece by piece, on systems whose robots share gaps,
cut in small chunks so that pieces first met in later chunks are numbered too."""
from __future__ import annotations

import json
import random
import tempfile
from pathlib import Path

import numpy as np
import pytest

from lts2smv.abstraction.events import compute_events
from lts2smv.abstraction.gapmerge import GapMerge
from lts2smv.abstraction.keyarray import key_matrix
from lts2smv.abstraction.statespace import Walker
from lts2smv.abstraction.statetext import StateText
from lts2smv.abstraction.codeindex import Seen
from lts2smv.abstraction.codetable import Packing
from lts2smv.abstraction.textarray import _SequenceTables, sequence_rows
from lts2smv.system import load_system
from old_sequence_rows import sequence_rows as old_sequence_rows
from spread_systems import spread_system

ROOT = Path(__file__).resolve().parents[2]


def _polygon(path: str):
    return json.loads((ROOT / path).read_text())["polygon"]


def _example(name: str):
    system = load_system(ROOT / "examples" / name)
    return system, compute_events(system)


def _walked(system, ev):
    k = len(system.robots)
    space = Walker(ev, k).run()
    order = np.random.default_rng(len(space.keys)).permutation(len(space.keys)).tolist()
    keys = [space.keys[o] for o in order]
    return keys, key_matrix(keys, len(keys[0])), StateText(ev, system.names)


CASES = {
    "fig1b-3": lambda: spread_system(_polygon("benchmarks/polygons/fig1b.json"), 3),
    "twisted_star4": lambda: _example("twisted_star4.json"),
}
SLOW_CASES = {
    "lemma1-3": lambda: _example("lemma1_counterexample.json"),
    "ushape-4": lambda: spread_system(_polygon("examples/ushape.json"), 4),
}


def _check(make, chunk: int):
    keys, matrix, text = _walked(*make())
    rows = sequence_rows(text, matrix, chunk=chunk)
    slow = StateText(text.ev, text.names)
    assert [rows.text(i) for i in range(len(keys))] == [slow.sequence_json(key) for key in keys]
    old = old_sequence_rows(StateText(text.ev, text.names), matrix, chunk=chunk)
    assert rows.texts_table == old.texts_table  # the same pieces in the same order
    assert np.array_equal(rows.flat, old.flat) and np.array_equal(rows.offsets, old.offsets)
    with tempfile.TemporaryFile() as spill:  # the merge's way: ids written block by block, memory-mapped
        spilled = sequence_rows(StateText(text.ev, text.names), matrix, chunk=chunk, spill=spill)
        assert spilled.texts_table == old.texts_table and np.array_equal(spilled.flat, old.flat)
    narrow = sequence_rows(StateText(text.ev, text.names), matrix.astype(np.uint8 if matrix.max() < 256 else np.uint16), chunk=chunk)
    assert narrow.texts_table == old.texts_table and np.array_equal(narrow.flat, old.flat)  # keys as the shard merge holds them
    fixed = len(_SequenceTables(StateText(text.ev, text.names), text.k).table.texts)
    assert len(rows.texts_table) - fixed > 50  # many shared-gap pieces, several chunks apart
    late = np.flatnonzero(rows.flat >= fixed)
    first = late[np.unique(rows.flat[late], return_index=True)[1]]  # per piece, by id
    met = (np.searchsorted(rows.offsets, first, side="right") - 1) // chunk
    assert np.all(np.diff(met) >= 0) and met[-1] >= 3  # numbered chunk by chunk, new ones up to late chunks


@pytest.mark.parametrize("name", sorted(CASES))
def test_sequence_rows_equal_texts_and_old_tables(name):
    _check(CASES[name], chunk=997)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SLOW_CASES))
def test_sequence_rows_equal_texts_and_old_tables_slow(name):
    _check(SLOW_CASES[name], chunk=4999)


def test_gap_merge_equals_state_text_for_any_bits():
    """Counting places gives ``merged_text``, also for pair bits no state has (a cyclic order,
    where the text comes from ``merged_text`` itself): random intervals and bits on shared gaps."""
    system, ev = _example("twisted_star4.json")
    text, k = StateText(ev, system.names), len(system.robots)
    gaps, rng = GapMerge(text), random.Random(4)
    m, fallbacks, checked = len(ev.intervals), 0, 0
    calls = []
    text_merged = text.merged_text
    text.merged_text = lambda *a: calls.append(a) or text_merged(*a)
    for _ in range(4000):
        key = [rng.randrange(m) for _ in range(k)] + [rng.getrandbits(12) for _ in text.slot_index]
        for g in range(len(text.fixed_tokens) + 1):
            present = [r for r in range(k) if g in text._own[key[r]]]
            if len(present) < 2:
                continue
            bits = [(x, y, key[k + text.slot_index[(present[x], present[y])]])
                    for x in range(len(present)) for y in range(x + 1, len(present))]
            before = len(calls)
            got = gaps.text_of(g, key[:k], present, bits)
            fallbacks += len(calls) > before
            assert got == StateText(ev, system.names).merged_text(key, g, present)
            checked += 1
    assert checked > 1000 and 0 < fallbacks < checked


def test_packed_codes_keep_the_row_order():
    rng = np.random.default_rng(3)
    for widths in ([3, 5, 2], [40, 30, 7, 20]):  # one int64 word, and three big-endian words
        columns = [rng.integers(0, 1 << w, 500) for w in widths]
        columns[0][:250] = columns[0][250:]  # ties in the first column
        packing = Packing(widths)
        codes = packing.codes(columns)
        rows = list(zip(*(c.tolist() for c in columns)))
        assert np.argsort(codes, kind="stable").tolist() == sorted(range(500), key=lambda i: (rows[i], i))
        assert len(np.unique(codes)) == len(set(rows))


def test_seen_makes_each_code_once_in_order():
    seen, made = Seen(np.int64), []

    def make(where):
        made.append(codes[where].tolist())
        return (codes[where] * 10).tolist()

    for codes in (np.array([5, 3, 5, 9]), np.array([9, 1, 3, 7, 1])):
        assert seen.lookup(codes, make).tolist() == (codes * 10).tolist()
    assert made == [[3, 5, 9], [1, 7]]


def test_seen_with_byte_codes_of_several_words():
    packing = Packing([40, 40])  # two words: codes are bytes
    seen = Seen(packing.dtype)
    rows = [(3, 1), (1, 2), (3, 1), (0, 5)]
    codes = packing.codes([np.array([r[0] for r in rows]), np.array([r[1] for r in rows])])
    first = seen.lookup(codes, lambda where: [100 + int(w) for w in where])
    assert first.tolist() == [100, 101, 100, 103]
    again = seen.lookup(codes[::-1], lambda where: [0] * len(where))
    assert again.tolist() == first[::-1].tolist()


def test_code_index_numbers_codes_in_the_order_first_added():
    from lts2smv.abstraction.codeindex import CodeIndex

    index = CodeIndex()
    index.add(np.array([50, 10, 30]))
    index.add(np.array([20, 60]))
    assert len(index) == 5
    assert index.find(np.array([10, 20, 30, 40, 50, 60, 5, 70])).tolist() == [1, 3, 2, -1, 0, 4, -1, -1]
