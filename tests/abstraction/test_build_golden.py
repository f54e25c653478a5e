"""`lts2smv build` output byte for byte against files built before the builder's array rewrite.

The files in tests/golden_lts were written by the per-state builder (tuples, dict lookups,
StateLabeler per state) before keys, role exchange, labels and sorting moved to integer
arrays; the same input must still give the same bytes. The ``.npz`` goldens are schema 1 (one
JSON header): the layout-2 file built now must read as the same LTS, to the bytes of its JSON form.
"""
from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from lts2smv.cli.app import app
from lts2smv.lts import read_lts
from lts2smv.lts_writers import write_json
from repo_paths import EXAMPLES

GOLDEN = Path(__file__).resolve().parents[1] / "golden_lts"


@pytest.mark.parametrize("system, golden, extra", [
    (EXAMPLES / "lshape.json", "lshape.lts.npz", []),
    (EXAMPLES / "lshape.json", "lshape.lts.json", []),
    (GOLDEN / "fig1b2.system.json", "fig1b2.lts.npz", []),
    (GOLDEN / "fig1b2.system.json", "fig1b2w.lts.npz", ["--witnesses"]),
])
def test_build_is_byte_identical_to_the_per_state_builder(tmp_path, system, golden, extra):
    out = tmp_path / golden
    result = CliRunner().invoke(app, ["build", str(system), "--nudge", "-o", str(out), *extra])
    assert result.exit_code == 0, result.stderr
    if out.suffix == ".json":
        assert out.read_bytes() == (GOLDEN / golden).read_bytes()
        return
    for lts, name in ((read_lts(out), "new.lts.json"), (read_lts(GOLDEN / golden), "old.lts.json")):
        assert lts.certificates is not None if extra else lts.certificates is None
        write_json(lts, tmp_path / name)
    assert (tmp_path / "new.lts.json").read_bytes() == (tmp_path / "old.lts.json").read_bytes()
