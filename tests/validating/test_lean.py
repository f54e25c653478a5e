"""The lean reader of big NPZ LTS files and the compact transition set: same content as ``read_lts``."""
from __future__ import annotations

import random
import zipfile

import numpy as np
import pytest

from lts2smv.abstraction.build import build_lts
from lts2smv.errors import InputError
from lts2smv.lts import TextRows, read_lts
from lts2smv.lts_writers import write_npz
from lts2smv.system import parse_system
from lts2smv.validating.certificates import check_certificates
from lts2smv.validating.context import TransitionSet
from lts2smv.validating.lean import read_lean
from old_npz import write_old_npz

LSHAPE3 = {"polygon": [[0, 0], [6, 0], [6, 4], [3, 4], [3, 2], [0, 2]], "robots": [[1, 0], [6, "5/2"], ["9/2", 4]]}


@pytest.fixture(scope="module", params=["layout2", "schema1"])
def saved(tmp_path_factory, request):
    lts = build_lts(parse_system(LSHAPE3, "lshape3"), certify=True)
    path = tmp_path_factory.mktemp("lean") / "l3.lts.npz"
    (write_npz if request.param == "layout2" else write_old_npz)(lts, path)
    return lts, path


def test_lean_read_has_the_same_content(saved):
    lts, path = saved
    full = read_lts(path)
    lean, table = read_lean(path)
    assert lean.sequences == full.sequences and lean.witnesses == full.witnesses
    assert np.array_equal(lean.transitions, full.transitions) and np.array_equal(lean.labels, full.labels)
    assert (lean.names, lean.actions, lean.propositions, lean.initial) == (full.names, full.actions, full.propositions, full.initial)
    assert lean.certificates is None and len(table) == len(full.certificates)
    assert all(table[i] == full.certificates[i] for i in range(len(table)))
    if isinstance(lean.sequences, TextRows):  # layout 2: id tables, decoded when asked
        assert lean.sequences.table is not None and lean.witnesses.table is not None
    else:  # schema 1: the strings are shared, one object per distinct token
        assert len({id(t) for q in lean.sequences for t in q}) == len({t for q in lean.sequences for t in q})
    report = check_certificates(lean, workers=1, certificates=table)
    assert report.violations == 0 and report.confirmed == report.transitions == len(full.transitions)


def test_lean_read_of_a_damaged_file_is_one_input_error(saved, tmp_path):
    _, path = saved
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    header = bytes(arrays["header"])
    cut = header.index(b'"certificates":') + len(b'"certificates":[[[')
    damaged = {
        "cut": header[:cut] + b"]",
        "not_a_certificate": header.replace(b'"certificates":[[', b'"certificates":[7,[', 1),
        "too_few": header.replace(b'"certificates":[null,', b'"certificates":[', 1) if b'"certificates":[null,' in header
        else header.replace(b'"certificates":[[', b'"certificates":[null,[', 1),
        "bad_token": header.replace(b'"sequences":[[', b'"sequences":[[7,', 1) if b'"sequences":[[' in header
        else header.replace(b'"sequence_pieces":["', b'"sequence_pieces":[7,"', 1),
    }
    for name, data in damaged.items():
        assert data != header, name
        bad = tmp_path / f"{name}.lts.npz"
        np.savez_compressed(bad, **{**arrays, "header": np.frombuffer(data, dtype=np.uint8)})
        with pytest.raises(InputError) as err:
            read_lean(bad)
        assert "not a readable lts2smv LTS file" in str(err.value) and "\n" not in str(err.value), name


def test_transition_set_is_membership_of_the_rows():
    rng = random.Random(3)
    rows = {(rng.randrange(50), rng.randrange(4), rng.randrange(50)) for _ in range(400)}
    ts = TransitionSet(np.array(sorted(rows)), 50, 4)
    assert len(ts) == len(rows)
    for _ in range(3000):
        q = (rng.randrange(-1, 52), rng.randrange(-1, 5), rng.randrange(-1, 52))
        assert (q in ts) == (q in rows)
