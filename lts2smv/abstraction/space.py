"""The state space container: states as integer keys with a witness each, and the raw transitions."""
from __future__ import annotations

from array import array
from collections.abc import Mapping as MappingABC, Sequence as SequenceABC
from fractions import Fraction

import numpy as np

from lts2smv.abstraction.events import Events
from lts2smv.sorting import unique_sorted

Key = tuple[int, ...]


def spans(starts: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """The positions starts[i], ..., starts[i] + sizes[i] - 1 of every i, in order: the rows of many
    states out of a table sorted by state."""
    return np.repeat(starts - np.concatenate(([0], np.cumsum(sizes)[:-1])), sizes) + np.arange(int(sizes.sum()))


def unique_rows(rows: np.ndarray, n: int) -> np.ndarray:
    """Sorted distinct (src, act, dst) rows, via one integer code per row."""
    if not len(rows):
        return rows.reshape(0, 3)
    acts = int(rows[:, 1].max()) + 1
    code = (rows[:, 0] * acts + rows[:, 1]) * n + rows[:, 2]
    code = unique_sorted(code)
    dst = code % n
    rest = code // n
    return np.stack([rest // acts, rest % acts, dst], axis=1)


def pair_slots(k: int) -> list[tuple[int, int]]:
    """The robot pairs (i, j), i < j, in the order of the pair bits of a key."""
    return [(i, j) for i in range(k) for j in range(i + 1, k)]


class KeyStore:
    """Keys packed as fixed-width byte records (one byte per value where all fit, else two or four).

    ``index[key]`` and ``keys[i]`` behave like the dict and the list of tuples they replace;
    ``matrix()`` gives all keys as an int64 array without a tuple per state.
    """

    def __init__(self, width: int, largest: int):
        self.width = width
        self.itemsize = 1 if largest < 1 << 8 else 2 if largest < 1 << 16 else 4
        self.records = bytearray()
        self.ids: dict[bytes, int] = {}
        self._typecode = {1: "B", 2: "H", 4: "I"}[self.itemsize]
        self._dtype = {1: np.uint8, 2: np.uint16, 4: np.uint32}[self.itemsize]
        if array(self._typecode).itemsize != self.itemsize:
            raise RuntimeError(f"this platform's array type {self._typecode!r} is not {self.itemsize} bytes")

    def pack(self, key: Key) -> bytes:
        if self.itemsize == 1:
            return bytes(key)
        return array(self._typecode, key).tobytes()

    def add(self, key: Key) -> tuple[int, bool]:
        """(id, whether the key is new)."""
        record = self.pack(key)
        sid = self.ids.get(record)
        if sid is not None:
            return sid, False
        sid = len(self.ids)
        self.ids[record] = sid
        self.records += record
        return sid, True

    def extend(self, matrix: np.ndarray) -> None:
        """Add the rows of an integer key matrix as new keys, in order, at numpy speed: what ``add`` row
        by row does when every key is new (ValueError, and nothing added, if one is not)."""
        matrix = np.asarray(matrix)
        if matrix.ndim != 2 or matrix.shape[1] != self.width:
            raise ValueError(f"a key matrix has {self.width} columns")
        if matrix.size and (matrix.min() < 0 or matrix.max() >= 1 << 8 * self.itemsize):
            raise ValueError("a key value does not fit the store")
        packed = np.ascontiguousarray(matrix, dtype=self._dtype)
        records = packed.view(np.dtype((np.void, self.width * self.itemsize))).ravel().tolist()
        if len(set(records)) != len(records) or any(map(self.ids.__contains__, records)):
            raise ValueError("a key repeats")
        self.ids.update(zip(records, range(len(self.ids), len(self.ids) + len(records))))
        self.records += packed.tobytes()

    def __len__(self) -> int:
        return len(self.ids)

    def key(self, i: int) -> Key:
        size = self.width * self.itemsize
        if not 0 <= i < len(self.ids):
            raise IndexError(i)
        raw = self.records[i * size:(i + 1) * size]
        return tuple(raw) if self.itemsize == 1 else tuple(array(self._typecode, bytes(raw)))

    def matrix(self) -> np.ndarray:
        """All keys as an (n, width) int64 matrix."""
        flat = np.frombuffer(bytes(self.records), dtype=self._dtype) if self.records else np.zeros(0, self._dtype)
        return flat.reshape(len(self.ids), self.width).astype(np.int64)


class KeyList(SequenceABC):
    """``space.keys``: the keys in id order, as tuples when read one at a time."""

    def __init__(self, store: KeyStore):
        self._store = store

    def __len__(self) -> int:
        return len(self._store)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self._store.key(j) for j in range(*i.indices(len(self)))]
        return self._store.key(i if i >= 0 else i + len(self))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SequenceABC) or isinstance(other, (str, bytes)):
            return NotImplemented
        return len(self) == len(other) and all(x == tuple(y) for x, y in zip(self, other))

    __hash__ = None  # type: ignore[assignment]


class KeyIndex(MappingABC):
    """``space.index``: key -> id."""

    def __init__(self, store: KeyStore):
        self._store = store

    def __getitem__(self, key: Key) -> int:
        try:
            record = self._store.pack(key)
        except (ValueError, OverflowError, TypeError):
            raise KeyError(key) from None
        return self._store.ids[record]

    def __iter__(self):
        return (self._store.key(i) for i in range(len(self._store)))

    def __len__(self) -> int:
        return len(self._store)


class Space:
    """States as keys (intervals, then one bit mask per robot pair), witnesses, raw transitions."""

    def __init__(self, events: Events, k: int):
        self.events = events
        self.k = k
        comparisons = max((len(v) for v in events.comparisons.values()), default=0)
        largest = max(len(events.intervals) - 1, (1 << comparisons) - 1, 0)
        self.store = KeyStore(k + len(pair_slots(k)), largest)
        self.keys = KeyList(self.store)
        self.index = KeyIndex(self.store)
        self.witness: list[tuple[Fraction, ...]] = []
        self.src, self.act, self.dst = array("q"), array("q"), array("q")
        self.extra: list = []

    def add(self, key: Key, witness: tuple[Fraction, ...]) -> int:
        sid, new = self.store.add(key)
        if new:
            self.witness.append(witness)
        return sid

    def extend(self, keys: np.ndarray, witnesses: list[tuple]) -> None:
        """Add new keys (an integer matrix) with their witnesses, in order (ValueError, nothing added,
        if a key is not new)."""
        if len(keys) != len(witnesses):
            raise ValueError("one witness per key")
        self.store.extend(keys)
        self.witness.extend(witnesses)

    def add_along(self, key: SequenceABC, witness: SequenceABC, slot: int, values: SequenceABC,
                  points: SequenceABC) -> list[int]:
        """The ids of ``key`` and ``witness`` with entry ``slot`` set to each values[i] and points[i],
        added in that order: ``add`` for states that differ in one robot only, packed once."""
        pack = self.store.pack
        head, tail = pack(key[:slot]), pack(key[slot + 1:])
        before, after = tuple(witness[:slot]), tuple(witness[slot + 1:])
        return self._add_records([head + pack((v,)) + tail for v in values], lambda i: (*before, points[i], *after))

    def add_arcs(self, intervals: SequenceABC, before: tuple, after: tuple, ends: SequenceABC,
                 bits: SequenceABC) -> list[int]:
        """The ids of the states (*intervals, *bits[i]) with witnesses (*before, t, *after), t the middle of
        ends[i] and ends[i + 1], added in that order: ``add`` for one robot's arcs in one interval, the
        intervals packed once and a middle computed only for a new state."""
        pack = self.store.pack
        head = pack(intervals)
        return self._add_records([head + pack(arc) for arc in bits],
                                 lambda i: (*before, (ends[i] + ends[i + 1]) / 2, *after))

    def _add_records(self, records: list[bytes], witness_of) -> list[int]:
        """The ids of packed keys, added in order; ``witness_of(i)`` is asked only for a new record i."""
        store = self.store
        ids, stored, witnesses = store.ids, store.records, self.witness
        out = []
        for i, record in enumerate(records):
            sid = ids.get(record)
            if sid is None:
                sid = ids[record] = len(ids)
                stored += record
                witnesses.append(witness_of(i))
            out.append(sid)
        return out

    def key_matrix(self) -> np.ndarray:
        """All keys in id order as an (n, k + pairs) int64 matrix."""
        return self.store.matrix()

    def walked_rows(self) -> np.ndarray:
        if not len(self.src):
            return np.zeros((0, 3), np.int64)
        return np.stack([np.frombuffer(a, dtype=np.int64) for a in (self.src, self.act, self.dst)], axis=1)

    def drop_transitions(self) -> None:
        """Free the raw transition rows (after ``transitions()`` was taken); keys and witnesses stay."""
        self.src, self.act, self.dst = array("q"), array("q"), array("q")
        self.extra = []

    def transitions(self) -> np.ndarray:
        """All transitions, sorted, without repeats."""
        rows = np.concatenate([self.walked_rows(), *self.extra]) if self.extra else self.walked_rows()
        return unique_rows(rows, len(self.keys))
