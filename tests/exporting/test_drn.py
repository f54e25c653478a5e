"""Storm's DRN export: the text read back by a small parser here equals the LTS, a hand case written
out in full, blocks that end inside a state's choices, the streamed ``.npz``, and Storm's answers on
the DRN file equal its answers on the model built in memory."""
from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from typer.testing import CliRunner

import lts2smv.exporting.drn as drn
import lts2smv.exporting.npz_stream as npz_stream
from checker_tools import need_storm
from lts2smv.abstraction.build import build_lts
from lts2smv.cli import app
from lts2smv.errors import ExportError
from lts2smv.exporting.common import names_for
from lts2smv.exporting.formats import export
from lts2smv.exporting.render import render
from lts2smv.lts import LTS, read_lts
from lts2smv.lts_writers import write_npz
from repo_paths import EXAMPLES
from spread_systems import spread_system

runner = CliRunner()


@pytest.fixture(scope="module")
def l3(tmp_path_factory):
    """The L-shape with three robots, as an LTS and as an ``.npz``."""
    system, ev = spread_system(json.loads((EXAMPLES / "lshape.json").read_text())["polygon"], 3)
    lts = build_lts(system, nudge=True, events=ev)
    path = tmp_path_factory.mktemp("drn") / "l3.lts.npz"
    write_npz(lts, path)
    return lts, path


def parse(text: str) -> tuple[int, int, dict[int, set], list[tuple[int, str, int]]]:
    """(states, choices, labels per state, (source, action, target) per choice) of a DRN text."""
    lines = text.splitlines()
    head = {lines[i]: lines[i + 1] for i in range(len(lines) - 1) if lines[i].startswith("@nr_")}
    labels, rows, state, action = {}, [], None, None
    for line in lines[lines.index("@model") + 1:]:
        words = line.split()
        if line.startswith("state "):
            state = int(words[1])
            labels[state] = set(words[2:])
        elif line.startswith("\taction "):
            action = words[1]
        else:
            target, colon, prob = words
            assert (colon, prob) == (":", "1") and line.startswith("\t\t")
            rows.append((state, action, int(target)))
    return int(head["@nr_states"]), int(head["@nr_choices"]), labels, rows


def expected(lts: LTS) -> tuple[int, int, dict[int, set], list[tuple[int, str, int]]]:
    names = names_for(lts, "prism")
    labels = {s: {names.props[p] for p in np.flatnonzero(lts.labels[s])} for s in range(lts.num_states)}
    labels[lts.initial].add("init")
    rows = [(s, names.actions[a], d) for s, a, d in lts.transitions.tolist()]
    return lts.num_states, len(rows), labels, rows


def test_the_text_read_back_is_the_lts(l3, tmp_path):
    lts, _ = l3
    export(lts, "drn", tmp_path / "m.drn")
    assert parse((tmp_path / "m.drn").read_text()) == expected(lts)


def test_a_hand_written_case():
    lts = LTS(polygon=(("0", "0"), ("1", "0"), ("0", "1")), robots=(("0", "0"),), names=("r1",), policy="free",
              actions=("r1_cw", "r1_ccw"), propositions=("connectivity", "covering"), sequences=((), ()),
              labels=[[True, False], [True, True]], robot_edges=[[0], [1]], robot_intervals=[[0], [1]],
              witnesses=((), ()), initial=1, transitions=[[1, 1, 0], [0, 0, 1], [0, 1, 1]])
    text = render("drn.drn.j2", drn.drn_context(lts))
    assert text.split("\n", 1)[1] == (
        "@type: MDP\n@parameters\n\n@reward_models\n\n@nr_states\n2\n@nr_choices\n3\n@model\n"
        "state 0 connectivity\n\taction r1_cw\n\t\t1 : 1\n\taction r1_ccw\n\t\t1 : 1\n"
        "state 1 init connectivity covering\n\taction r1_ccw\n\t\t0 : 1\n")


def test_blocks_and_the_streamed_npz_give_the_same_bytes(l3, tmp_path, monkeypatch):
    lts, path = l3
    export(lts, "drn", tmp_path / "whole.drn")
    monkeypatch.setattr(drn, "ROWS", 7)  # blocks that end inside a state's choices
    monkeypatch.setattr(npz_stream, "BLOCK", 5)
    export(npz_stream.streamed_lts(path), "drn", tmp_path / "streamed.drn")
    result = runner.invoke(app, ["export", str(path), "-f", "drn", "-o", str(tmp_path / "cli.drn")])
    assert result.exit_code == 0, result.output
    whole = (tmp_path / "whole.drn").read_bytes()
    assert (tmp_path / "streamed.drn").read_bytes() == whole == (tmp_path / "cli.drn").read_bytes()


def test_a_state_without_successor_is_refused(l3, tmp_path):
    lts, _ = l3
    keep = lts.transitions[:, 0] != lts.transitions[0, 0]
    broken = dataclasses.replace(lts, transitions=lts.transitions[keep])
    with pytest.raises(ExportError, match="no outgoing transition"):
        export(broken, "drn", tmp_path / "x.drn")
    assert not (tmp_path / "x.drn").exists()


def test_storm_answers_on_the_file_as_on_the_model_in_memory(l3, tmp_path):
    need_storm()
    import stormpy

    from lts2smv.checking.checkers import storm_model

    lts, _ = l3
    export(lts, "drn", tmp_path / "m.drn")
    from_file, in_memory = stormpy.build_model_from_drn(str(tmp_path / "m.drn")), storm_model(lts)
    assert (from_file.nr_states, from_file.nr_choices) == (in_memory.nr_states, in_memory.nr_choices)
    assert list(from_file.initial_states) == list(in_memory.initial_states) == [lts.initial]
    for formula in ['Pmax=? [F !"connectivity"]', 'Pmin=? [F !"connectivity"]', 'Pmax=? [G "covering"]',
                    'Pmin=? [F G "connectivity"]']:
        prop = stormpy.parse_properties(formula)[0]
        a, b = stormpy.model_checking(from_file, prop), stormpy.model_checking(in_memory, prop)
        assert [a.get_value(s) for s in range(lts.num_states)] == [b.get_value(s) for s in range(lts.num_states)]
