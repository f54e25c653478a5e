"""``storm_model`` hands stormpy the transition rows a chunk at a time: the model must not depend
on the chunk size (row groups that start inside a chunk, or a chunk that ends mid-group)."""
from __future__ import annotations

import json

import pytest

import lts2smv.checking.checkers as checkers
from checker_tools import need_storm
from lts2smv.abstraction.build import build_lts
from repo_paths import EXAMPLES
from spread_systems import spread_system


@pytest.mark.parametrize("chunk", [1, 37, 1 << 20])
def test_chunked_model_is_the_whole_model(monkeypatch, chunk):
    need_storm()
    system, ev = spread_system(json.loads((EXAMPLES / "lshape.json").read_text())["polygon"], 2)
    lts = build_lts(system, nudge=True, events=ev)
    whole = checkers.storm_model(lts).transition_matrix
    monkeypatch.setattr(checkers, "STORM_CHUNK", chunk)
    model = checkers.storm_model(lts)
    assert str(model.transition_matrix) == str(whole)
    assert model.nr_states == lts.num_states and model.nr_choices == len(lts.transitions)
    starts = [model.transition_matrix.get_row_group_start(s) for s in range(lts.num_states)]
    assert starts == [int(x) for x in lts.transitions[:, 0].searchsorted(range(lts.num_states))]
