"""The schema-1 NPZ reading path: the header walked element by element, sequences and witnesses kept as text.

``read_lts`` of a schema-1 ``.npz`` (as lts2smv wrote before layout 2, ``old_npz``) must give
the LTS that was written (values, and the same file written again in either layout), keep the
text of the file's elements instead of Python lists, accept a header that is valid JSON but not
compact, and turn a damaged element into one ``InputError``.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from lts2smv.abstraction.build import build_lts
from lts2smv.errors import InputError
from lts2smv.lts import TextRows, read_lts
from lts2smv.lts_writers import write_json, write_npz
from old_npz import write_old_npz
from repo_paths import EXAMPLES
from spread_systems import spread_system

LSHAPE = json.loads((EXAMPLES / "lshape.json").read_text())["polygon"]


@pytest.fixture(scope="module")
def built():
    system, ev = spread_system(LSHAPE, 3)
    return build_lts(system, nudge=True, events=ev)


def rewrite_header(src, dst, change) -> None:
    """Copy an .npz with its header text changed by ``change(text)``."""
    with np.load(src) as z:
        arrays = {name: z[name] for name in z.files}
    text = change(arrays["header"].tobytes().decode())
    arrays["header"] = np.frombuffer(text.encode(), np.uint8)
    np.savez_compressed(dst, **arrays)


def test_round_trip_values_and_bytes(tmp_path, built):
    path = tmp_path / "a.lts.npz"
    write_old_npz(built, path)
    back = read_lts(path)
    assert isinstance(back.sequences, TextRows) and isinstance(back.witnesses, TextRows)
    assert list(back.sequences) == list(built.sequences) and list(back.witnesses) == list(built.witnesses)
    assert back.sequences[5] == tuple(built.sequences[5]) and back.witnesses[-1] == tuple(built.witnesses[-1])
    again, new = tmp_path / "b.lts.npz", tmp_path / "new.lts.npz"
    write_npz(back, again)
    write_npz(built, new)
    assert list(read_lts(again).sequences) == list(read_lts(new).sequences)
    assert list(read_lts(again).witnesses) == list(read_lts(new).witnesses)
    write_old_npz(back, tmp_path / "c.lts.npz")
    assert (tmp_path / "c.lts.npz").read_bytes() == path.read_bytes()
    write_json(back, tmp_path / "b.lts.json")
    write_json(built, tmp_path / "a.lts.json")
    assert (tmp_path / "b.lts.json").read_bytes() == (tmp_path / "a.lts.json").read_bytes()


def test_a_header_with_spaces_reads_the_same(tmp_path, built):
    path, spaced = tmp_path / "a.lts.npz", tmp_path / "spaced.lts.npz"
    write_old_npz(built, path)
    rewrite_header(path, spaced, lambda t: json.dumps(json.loads(t), indent=1))
    back = read_lts(spaced)
    assert list(back.sequences) == list(built.sequences)
    assert back.sequences.json(3) == json.dumps(list(built.sequences[3]), separators=(",", ":"))
    write_old_npz(back, tmp_path / "again.lts.npz")
    assert (tmp_path / "again.lts.npz").read_bytes() == path.read_bytes()


@pytest.mark.parametrize("change, message", [
    (lambda t: t.replace('"sequences":[[', '"sequences":[[1,', 1), r"states\[0\].sequence must be a list of strings"),
    (lambda t: t.replace('"witnesses":[[[', '"witnesses":[[["1"],[', 1), r"states\[0\].witness must list 3 points"),
    (lambda t: t[: len(t) // 2], "not a readable lts2smv LTS file"),
    (lambda t: t.replace('"witnesses":', '"witnesse":', 1), "no list 'witnesses'"),
])
def test_a_damaged_header_is_one_error(tmp_path, built, change, message):
    path, bad = tmp_path / "a.lts.npz", tmp_path / "bad.lts.npz"
    write_old_npz(built, path)
    rewrite_header(path, bad, change)
    with pytest.raises(InputError, match=message):
        read_lts(bad, lazy=False)
    with pytest.raises(InputError, match=message):  # lazily: at once or when the lists are first used
        back = read_lts(bad)
        back.sequences[0], back.witnesses[0]


def test_lazy_reading_reads_the_lists_only_when_asked(tmp_path, built, monkeypatch):
    import lts2smv.lts as lts_module

    path = tmp_path / "a.lts.npz"
    write_old_npz(built, path)
    walks = []
    real = lts_module._read_npz
    monkeypatch.setattr(lts_module, "_read_npz", lambda *a: walks.append(1) or real(*a))
    back = read_lts(path)
    assert walks == [] and back.num_states == built.num_states  # arrays and small fields only
    assert np.array_equal(back.transitions, built.transitions) and np.array_equal(back.labels, built.labels)
    assert back.sequences[7] == tuple(built.sequences[7]) and walks == [1]
    assert list(back.witnesses) == list(built.witnesses) and walks == [1]  # walked once
    eager = read_lts(path, lazy=False)
    assert walks == [1, 1] and list(eager.sequences) == list(back.sequences)


def test_a_lazily_read_damaged_list_is_one_error_when_used(tmp_path, built):
    path, bad = tmp_path / "a.lts.npz", tmp_path / "bad.lts.npz"
    write_old_npz(built, path)
    rewrite_header(path, bad, lambda t: t.replace('"sequences":[[', '"sequences":[[1,', 1))
    back = read_lts(bad)  # the arrays are fine
    with pytest.raises(InputError, match=r"bad.lts.npz: not a readable lts2smv LTS file \(states\[0\].sequence"):
        back.sequences[0]
    rewrite_header(path, bad, lambda t: t.replace('"schema":"lts2smv-lts/1"', '"schema":"x"', 1))
    with pytest.raises(InputError, match="schema"):
        read_lts(bad)  # the small fields are checked at once


def test_certificates_are_read_at_once(tmp_path):
    system, ev = spread_system(LSHAPE, 2)
    lts = build_lts(system, nudge=True, events=ev, certify=True)
    path = tmp_path / "c.lts.npz"
    write_old_npz(lts, path)
    back = read_lts(path)
    assert back.certificates == lts.certificates
    write_npz(back, tmp_path / "d.lts.npz")
    assert read_lts(tmp_path / "d.lts.npz").certificates == lts.certificates
