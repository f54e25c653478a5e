"""`lts2smv build` output byte for byte against files built before the builder's array rewrite.

The files in tests/golden_lts were written by the per-state builder (tuples, dict lookups,
StateLabeler per state) before keys, role exchange, labels and sorting moved to integer
arrays; the same input must still give the same bytes.
"""
from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from lts2smv.cli.app import app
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
    assert out.read_bytes() == (GOLDEN / golden).read_bytes()
