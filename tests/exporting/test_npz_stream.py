"""PRISM explicit export from an ``.npz`` with its arrays streamed (``npz_stream``): the same files as
from the LTS read whole, the same errors for damaged arrays, and a whole read for unsorted rows."""
from __future__ import annotations

import io
import json
import zipfile

import numpy as np
import pytest
from typer.testing import CliRunner

import lts2smv.exporting.npz_stream as npz_stream
import lts2smv.exporting.prism as prism
from lts2smv.abstraction.build import build_lts
from lts2smv.cli import app
from lts2smv.exporting.formats import export
from lts2smv.exporting.npz_stream import Member, streamed_lts
from lts2smv.lts import read_lts
from lts2smv.lts_writers import write_npz
from old_npz import write_old_npz
from repo_paths import EXAMPLES
from spread_systems import spread_system

runner = CliRunner()


@pytest.fixture(scope="module", params=["layout 2", "schema 1"])
def npz(tmp_path_factory, request):
    """The L-shape with three robots, in both NPZ layouts the streaming export reads."""
    system, ev = spread_system(json.loads((EXAMPLES / "lshape.json").read_text())["polygon"], 3)
    path = tmp_path_factory.mktemp("npz") / "l3.lts.npz"
    (write_npz if request.param == "layout 2" else write_old_npz)(build_lts(system, nudge=True, events=ev), path)
    return path


def files(lts, folder):
    folder.mkdir()
    export(lts, "prism", folder / "m")
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def with_member(src, dst, name, array):
    """A copy of the archive with one array replaced."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info.filename)
            if info.filename == f"{name}.npy":
                buf = io.BytesIO()
                np.save(buf, array)
                data = buf.getvalue()
            zout.writestr(info.filename, data)


def test_streamed_export_is_the_whole_export(tmp_path, npz, monkeypatch):
    whole = read_lts(npz)
    expect = files(whole, tmp_path / "whole")
    monkeypatch.setattr(prism, "ROWS", 7)  # blocks that end inside a state's choices
    monkeypatch.setattr(npz_stream, "BLOCK", 5)
    assert files(streamed_lts(npz), tmp_path / "streamed") == expect
    # the choice column, independently: a row's rank among its source's rows
    rows = [line.split() for line in expect["m.tra"].decode().splitlines()[1:]]
    src = whole.transitions[:, 0].tolist()
    assert [int(c) for _, c, *_ in rows] == [i - src.index(s) for i, s in enumerate(src)]


def test_member_slices_forward_and_back(npz):
    trans = read_lts(npz).transitions
    member = Member(npz, "transitions")
    assert np.array_equal(member[3:10], trans[3:10]) and np.array_equal(member[20:25], trans[20:25])
    assert np.array_equal(member[0:4], trans[0:4])  # behind: the member is read again from its start
    assert len(member) == len(trans) and member[len(trans):len(trans) + 5].shape == (0, 3)


def test_unsorted_rows_are_read_whole(tmp_path, npz):
    trans = read_lts(npz).transitions
    shuffled = tmp_path / "shuffled.lts.npz"
    with_member(npz, shuffled, "transitions", trans[::-1].copy())
    assert streamed_lts(shuffled) is None
    out = tmp_path / "out"
    result = runner.invoke(app, ["export", str(shuffled), "-f", "prism", "-o", str(out)])
    assert result.exit_code == 0, result.stderr
    assert out.with_suffix(".tra").read_bytes() == files(read_lts(npz), tmp_path / "whole")["m.tra"]


def test_a_target_out_of_range_is_one_error_line(tmp_path, npz):
    trans = read_lts(npz).transitions.copy()
    trans[-1, 2] = 10 ** 6
    bad = tmp_path / "bad.lts.npz"
    with_member(npz, bad, "transitions", trans)
    out = tmp_path / "out"
    result = runner.invoke(app, ["export", str(bad), "-f", "prism", "-o", str(out)])
    assert result.exit_code == 2
    assert result.stderr.count("\n") == 1 and "target state out of range" in result.stderr
    assert list(tmp_path.glob("out*")) == []
