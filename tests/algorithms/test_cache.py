"""The free-LTS cache file: memory-mapped arrays, lazily decoded rows, other versions never trusted."""
import json
import zipfile

import numpy as np
import pytest

from repo_paths import EXAMPLES
from lts2smv.abstraction.build import load_lts
from lts2smv.algorithms import cache
from lts2smv.algorithms.load import free_observations
from lts2smv.lts_writers import write_json

LSHAPE = EXAMPLES / "lshape.json"


@pytest.fixture(scope="module")
def lshape():
    return load_lts(LSHAPE)


def system_dict(lts):
    return {"polygon": [list(p) for p in lts.polygon], "names": list(lts.names)}


def test_loaded_cache_is_memory_mapped_and_equal_to_the_build(tmp_path, lshape):
    path = tmp_path / "x.npz"
    cache.store(lshape, path, "k" * 64)
    table = cache.load(path, "k" * 64, system_dict(lshape))
    lts = table.lts
    assert isinstance(table._neighbours, np.memmap)  # paged in on use, not read at load
    assert np.array_equal(lts.transitions, lshape.transitions)
    assert np.array_equal(lts.labels, lshape.labels)
    assert np.array_equal(lts.robot_edges, lshape.robot_edges)
    assert np.array_equal(lts.robot_intervals, lshape.robot_intervals)
    assert list(lts.sequences) == [tuple(q) for q in lshape.sequences]
    assert list(lts.witnesses) == [tuple(tuple(p) for p in w) for w in lshape.witnesses]
    assert lts.sequences[-1] == tuple(lshape.sequences[-1])
    # the JSON export streams the stored text: byte-identical to the built LTS's export
    write_json(lshape, tmp_path / "a.json")
    write_json(lts, tmp_path / "b.json")
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()
    # the neighbour table equals the one computed from the sequences
    from lts2smv.algorithms.observations import ObservationTable
    assert np.array_equal(table._neighbours, ObservationTable(lshape).neighbour_kinds())


def rewrite(path, out, change):
    """Copy an uncompressed NPZ with ``change(name, array)`` applied to each member."""
    with np.load(path) as data:
        arrays = {k: change(k, data[k]) for k in data.files}
    np.savez(out, **{k: v for k, v in arrays.items() if v is not None})


def test_other_schema_compressed_or_damaged_files_are_not_trusted(tmp_path, lshape):
    path = tmp_path / "x.npz"
    cache.store(lshape, path, "k" * 64)
    sd = system_dict(lshape)

    def old_schema(k, a):
        if k != "header":
            return a
        head = json.loads(bytes(a).decode())
        head["cache_schema"] = "lts2smv-free-cache/1"
        return np.frombuffer(json.dumps(head).encode(), dtype=np.uint8)

    cases = {
        "old_schema": old_schema,
        "missing_member": lambda k, a: None if k == "witnesses_offsets" else a,
        "short_offsets": lambda k, a: a[:-1] if k == "sequences_offsets" else a,
        "bad_destination": lambda k, a: np.where(a == a.max(), len(lshape.sequences), a) if k == "transitions" else a,
        "bad_neighbours": lambda k, a: a[:-1] if k == "neighbours" else a,
    }
    for name, change in cases.items():
        out = tmp_path / f"{name}.npz"
        rewrite(path, out, change)
        assert cache.load(out, "k" * 64, sd) is None, name
    with np.load(path) as data:  # the same content, compressed: not memory-mappable, not used
        np.savez_compressed(tmp_path / "z.npz", **{k: data[k] for k in data.files})
    assert cache.load(tmp_path / "z.npz", "k" * 64, sd) is None
    (tmp_path / "t.npz").write_bytes(path.read_bytes()[:-100])
    assert cache.load(tmp_path / "t.npz", "k" * 64, sd) is None
    assert cache.load(tmp_path / "none.npz", "k" * 64, sd) is None
    assert cache.load(path, "k" * 64, sd) is not None


def members(path):
    """Every member's bytes (zip timestamps aside)."""
    with zipfile.ZipFile(path) as zf:
        return {i.filename: zf.read(i) for i in zf.infolist()}


def test_a_file_of_the_previous_schema_under_the_key_is_rebuilt(tmp_path, lshape):
    """free_observations rebuilds (with a warning) and replaces a schema-1 file found at the key's path."""
    warnings = []
    first = free_observations(LSHAPE, cache_dir=tmp_path, warn=warnings.append)
    (path,) = tmp_path.glob("*.npz")
    good = members(path)
    with np.load(path) as data:  # the schema-1 layout: text blobs without offsets
        head = json.loads(bytes(data["header"]).decode())
        head["cache_schema"] = "lts2smv-free-cache/1"
        np.savez(path, header=np.frombuffer(json.dumps(head).encode(), dtype=np.uint8),
                 **{k: data[k] for k in ("labels", "robot_edges", "robot_intervals", "transitions", "neighbours")},
                 sequences=data["sequences_text"], witnesses=data["witnesses_text"])
    second = free_observations(LSHAPE, cache_dir=tmp_path, warn=warnings.append)
    assert any("rebuilding" in w for w in warnings)
    assert members(path) == good
    assert np.array_equal(first.lts.transitions, second.lts.transitions)
    with zipfile.ZipFile(path) as zf:
        assert all(i.compress_type == zipfile.ZIP_STORED for i in zf.infolist())


def test_rows_already_sorted_skip_the_sort_and_others_are_sorted():
    """The LTS's row order (what the cache relies on to skip the sort) against a plain sorted(set(...))."""
    from lts2smv.lts import _sorted_rows, _strictly_sorted

    rng = np.random.default_rng(7)
    for size in (0, 1, 2, 50, 3000):
        rows = rng.integers(0, 4, size=(size, 3))
        want = sorted(set(map(tuple, rows.tolist())))
        got, picked = _sorted_rows(rows)
        assert [tuple(r) for r in got.tolist()] == want
        assert picked is None or [tuple(rows[i]) for i in picked.tolist()] == want
        again, none = _sorted_rows(got)
        assert none is None and np.array_equal(again, got)
        assert _strictly_sorted(got, chunk=7)
        if len(got) > 1:  # a repeat or one swap anywhere is seen, also across chunk borders
            assert not _strictly_sorted(np.concatenate([got, got[-1:]]), chunk=7)
            swapped = got.copy()
            swapped[[len(got) // 2, len(got) // 2 - 1]] = swapped[[len(got) // 2 - 1, len(got) // 2]]
            assert not _strictly_sorted(swapped, chunk=7)
