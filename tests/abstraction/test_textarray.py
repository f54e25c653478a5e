"""Texts of many states at once (``textarray``) against ``StateText`` state by state, and the
threaded NPZ writer (``npzstream``) against ``np.savez_compressed`` byte for byte (at its level)."""
from __future__ import annotations

import io
import json
import zlib
from pathlib import Path

import numpy as np
import pytest

from lts2smv.abstraction.keyarray import key_matrix
from lts2smv.abstraction.statespace import Walker
from lts2smv.abstraction.statetext import StateText
from lts2smv.abstraction.textarray import sequence_rows, witness_rows
from lts2smv.lts_npz import canonical_points
from lts2smv.npzstream import Ahead, Converted, write_members
from spread_systems import spread_system

ROOT = Path(__file__).resolve().parents[2]
LSHAPE = [[0, 0], [6, 0], [6, 4], [3, 4], [3, 2], [0, 2]]
UPOLY = json.loads((ROOT / "examples" / "ushape.json").read_text())["polygon"]


def fig(name: str):
    return json.loads((ROOT / "benchmarks" / "polygons" / f"{name}.json").read_text())["polygon"]


@pytest.mark.parametrize("polygon, k", [(LSHAPE, 1), (LSHAPE, 2), (LSHAPE, 4), (UPOLY, 3), (fig("fig1b"), 3), (fig("fig1d"), 2)])
def test_piece_rows_equal_per_state_texts(polygon, k):
    system, ev = spread_system(polygon, k)
    space = Walker(ev, k).run()
    n = len(space.keys)
    order = np.random.default_rng(k).permutation(n).tolist()
    keys = [space.keys[o] for o in order]
    matrix = key_matrix(keys, len(keys[0]))
    text = StateText(ev, system.names)
    seq = sequence_rows(text, matrix, chunk=97)  # several chunks, caches shared across them
    wit = witness_rows(text, matrix[:, :k], [space.witness[o] for o in order])
    slow = StateText(ev, system.names)
    want_seq = [slow.sequence_json(key) for key in keys]
    want_wit = [slow.witness_json(key[:k], space.witness[o]) for key, o in zip(keys, order)]
    assert [seq.text(i) for i in range(n)] == want_seq
    assert [wit.text(i) for i in range(n)] == want_wit
    assert want_seq == [json.dumps(list(slow.sequence(key)), separators=(",", ":")) for key in keys]
    for rows, want in ((seq, want_seq), (wit, want_wit)):
        assert rows.texts(0, n) == want and rows.texts(1, min(n, 10)) == want[1:10]
    flat = wit.ids.reshape(-1)
    _, first = np.unique(flat, return_index=True)
    assert np.array_equal(flat[np.sort(first)], np.arange(len(wit.points)))  # points numbered by first appearance
    assert len(set(wit.points)) == len(wit.points)
    perm = np.random.default_rng(7).permutation(len(wit.points))  # codes in another order, numbered block by block
    blocks = canonical_points(perm[wit.ids] * 3 + 1, lambda c: wit.points[int(np.flatnonzero(perm == c // 3)[0])], chunk=13)
    assert blocks.points == wit.points and np.array_equal(blocks.ids, wit.ids)
    if k > 1:
        assert len(set(want_seq)) == n  # every state has its own sequence: nothing compared vacuously


def test_shared_gaps_are_exercised():
    """fig1b with three robots has states where movers of several robots share a gap of F."""
    system, ev = spread_system(fig("fig1b"), 3)
    space = Walker(ev, 3).run()
    text = StateText(ev, system.names)
    shared = sum(1 for key in space.keys if any(tokens is not None for _, tokens, _ in text._segments(key)))
    assert shared > 100


def _savez_bytes(arrays: dict) -> bytes:
    out = io.BytesIO()
    np.savez_compressed(out, **arrays)
    return out.getvalue()


def test_threaded_members_are_savez_compressed_bytes():
    rng = np.random.default_rng(5)
    header = ("[" + ",".join(f'"p{int(x)}"' for x in rng.integers(0, 50, 300_000)) + "]").encode()
    arrays = {
        "header": np.frombuffer(header, np.uint8),
        "labels": rng.integers(0, 2, (5000, 7)).astype(bool),
        "robot_edges": rng.integers(0, 9, (5000, 3)).astype(np.int32),
        "transitions": np.sort(rng.integers(0, 10**6, (200_000, 3)), axis=0).astype(np.int64),
    }
    got = io.BytesIO()
    write_members(got, arrays, level=zlib.Z_DEFAULT_COMPRESSION)
    assert got.getvalue() == _savez_bytes(arrays)
    narrow = {**arrays, "transitions": arrays["transitions"].astype(np.int32)}
    got = io.BytesIO()
    write_members(got, {**arrays, "transitions": Converted(arrays["transitions"], np.int32, rows=777)}, level=zlib.Z_DEFAULT_COMPRESSION)
    assert got.getvalue() == _savez_bytes(narrow)


def test_bytes_made_ahead_of_the_writer_are_bounded():
    """With a small bound the threads wait for the writer: the bytes are still savez_compressed's,
    and what was held at once stays near the bound (a huge bound holds most of the file)."""
    rng = np.random.default_rng(7)
    arrays = {f"m{n}": rng.integers(0, 1 << 30, (100_000, 3)).astype(np.int32) for n in range(4)}  # barely compressible
    want = _savez_bytes(arrays)
    held = {}
    for limit in (1 << 16, 1 << 40):
        ahead = Ahead(limit)
        got = io.BytesIO()
        write_members(got, {n: Converted(a, np.int32, rows=1000) for n, a in arrays.items()},
                      level=zlib.Z_DEFAULT_COMPRESSION, ahead=ahead)
        assert got.getvalue() == want
        held[limit] = ahead.most
    piece = 1000 * 3 * 4 + 1024  # one block's deflate output at most
    assert 0 < held[1 << 16] <= (1 << 16) + len(arrays) * piece
    assert held[1 << 40] > len(want) // 4


def test_a_failing_member_is_an_error():
    class Broken(Converted):
        def write_to(self, fid):
            raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        write_members(io.BytesIO(), {"labels": np.zeros(3, bool), "x": Broken(np.zeros(3), np.int32)})
