"""The public API: the README's Python example runs as written, and the verbs agree with the CLI."""
from __future__ import annotations

import re
import subprocess
import sys

import lts2smv
from checker_tools import need_storm
from repo_paths import EXAMPLES, ROOT


def readme_example() -> str:
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    assert blocks, "README.md has no ```python example"
    return blocks[0]


def test_readme_example_runs_from_the_repository_root():
    need_storm()
    done = subprocess.run([sys.executable, "-c", readme_example()], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    # The L-shape's invariant fails: NuSMV's counterexample is in the README (r2 walks onto the top edge).
    assert done.stdout.strip() == "[False]"


def test_api_names_are_the_documented_ones():
    for name in ("load_system", "build_lts", "count_states", "export", "check", "validate", "draw", "LTS", "InputError"):
        assert name in lts2smv.__all__


def test_api_export_writes_what_the_cli_writes(tmp_path):
    from typer.testing import CliRunner

    from lts2smv.cli import app

    lts = lts2smv.build_lts(lts2smv.load_system(EXAMPLES / "lshape.json"))
    lts2smv.export(lts, "nusmv", tmp_path / "api.smv", ltl=["G connectivity"])
    result = CliRunner().invoke(app, ["export", str(EXAMPLES / "lshape.json"), "-f", "nusmv", "-o", str(tmp_path / "cli.smv"), "--ltl", "G connectivity"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "api.smv").read_bytes() == (tmp_path / "cli.smv").read_bytes()


def test_api_count_matches_the_convex_formula():
    """k robots on a convex n-gon: the sequence is fixed by the cyclic order of robots among the
    n vertices, n(n+1)...(n+k-1) labelled arrangements (hand formula, as in docs/table1.md)."""
    square = lts2smv.parse_system({"polygon": [[0, 0], [0, 1], [1, 1], [1, 0]]}, require_robots=False)
    assert lts2smv.count_states(square, 1) == 4
    assert lts2smv.count_states(square, 2) == 4 * 5
    assert lts2smv.count_states(square, 3) == 4 * 5 * 6
