"""The PRISM explicit files are written a chunk of rows at a time: the bytes must not depend on
the chunk size (chunks that end inside a state's choices, the initial state's label line)."""
from __future__ import annotations

import json

import lts2smv.exporting.prism as prism
from lts2smv.abstraction.build import build_lts
from lts2smv.exporting.formats import export
from repo_paths import EXAMPLES
from spread_systems import spread_system


def files(lts, folder):
    folder.mkdir()
    export(lts, "prism", folder / "m.tra")
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_chunked_explicit_files_are_the_same_bytes(tmp_path, monkeypatch):
    system, ev = spread_system(json.loads((EXAMPLES / "lshape.json").read_text())["polygon"], 3)
    lts = build_lts(system, nudge=True, events=ev)
    whole = files(lts, tmp_path / "whole")
    assert {"m.tra", "m.sta", "m.lab"} <= set(whole)
    monkeypatch.setattr(prism, "ROWS", 7)
    assert files(lts, tmp_path / "chunked") == whole
    # independent check of the .tra rows against the transition array
    lines = whole["m.tra"].decode().splitlines()
    assert lines[0] == f"{lts.num_states} {len(lts.transitions)} {len(lts.transitions)}"
    rows = [line.split() for line in lines[1:]]
    assert [(int(s), int(d), a) for s, _, d, _, a in rows] == [(s, d, lts.actions[a]) for s, a, d in lts.transitions.tolist()]
