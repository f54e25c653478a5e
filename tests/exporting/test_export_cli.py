"""The export and check commands through typer's CliRunner: output, exit codes, no stray files."""
import json

import pytest
from typer.testing import CliRunner

from lts2smv.cli import app
from lts2smv.lts_writers import write_json

from regen_golden import GOLDEN, two_robots_deadlock
from checker_tools import need_nusmv, need_storm

runner = CliRunner()


@pytest.fixture
def lts_file(tmp_path):
    path = tmp_path / "two2.lts.json"
    write_json(two_robots_deadlock(), path)
    return path


def test_export_nusmv_writes_the_golden_bytes(lts_file, tmp_path):
    out = tmp_path / "m.smv"
    spec = tmp_path / "spec.txt"
    spec.write_text("ltl: G connectivity\nctl: EF deadlock\n# comment\nctl: A[ !deadlock U covering ]\nltl: F G deadlock\n")
    args = ["export", str(lts_file), "-f", "nusmv", "-o", str(out), "--spec-file", str(spec)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert result.output == f"wrote {out} ({out.stat().st_size} bytes)\n"
    assert out.read_bytes() == (GOLDEN / "two2.nusmv.smv").read_bytes()


def test_export_bad_property_is_one_line_exit_2_and_no_file(lts_file, tmp_path):
    out = tmp_path / "m.smv"
    result = runner.invoke(app, ["export", str(lts_file), "-f", "nusmv", "-o", str(out), "--ltl", "G (covering &"])
    assert result.exit_code == 2
    assert result.output == "error: --ltl 'G (covering &': syntax error at column 14: the formula ends too early\n"
    assert not out.exists()


def test_export_unknown_format(lts_file, tmp_path):
    result = runner.invoke(app, ["export", str(lts_file), "-f", "smv", "-o", str(tmp_path / "m")])
    assert result.exit_code == 2
    assert result.output == "error: --format 'smv' is unknown; use one of nusmv, prism, prism-lang, drn, aut, dot\n"


def test_check_exit_codes_and_trace_json(lts_file, tmp_path):
    need_nusmv()
    ok = runner.invoke(app, ["check", str(lts_file), "--ctl", "EF deadlock"])
    assert ok.exit_code == 0, ok.output
    assert ok.output.splitlines()[1].split() == ["ctl:", "EF", "deadlock", "nusmv", "holds"]
    trace_path = tmp_path / "trace.json"
    bad = runner.invoke(app, ["check", str(lts_file), "--invar", "connectivity", "--trace-out", str(trace_path)])
    assert bad.exit_code == 1, bad.output
    doc = json.loads(trace_path.read_text())
    assert doc["schema"] == "lts2smv-trace/1"
    (trace,) = doc["traces"]
    # shortest path from the initial state 2 to a state without connectivity: 2 -r1_cw-> 3 (or 2 -r2_cw-> 0)
    assert [s["state"] for s in trace["steps"]][0] == 2 and len(trace["steps"]) == 2
    last = trace["steps"][-1]
    assert "connectivity" not in last["labels"] and last["action"] in ("r1_cw", "r2_cw")
    assert trace["steps"][0]["robots"] == [["2/3", "0"], ["4", "3/2"]]


def test_check_all_backends_table(lts_file):
    need_nusmv()
    need_storm()
    result = runner.invoke(app, ["check", str(lts_file), "--ltl", "G F covering", "-b", "all"])
    assert result.exit_code == 1
    rows = [line.split() for line in result.output.splitlines()[1:3]]
    assert rows == [["ltl:", "G", "F", "covering", "nusmv", "FAILS"], ["ltl:", "G", "F", "covering", "storm", "FAILS"]]


def test_check_without_property_is_an_error(lts_file):
    result = runner.invoke(app, ["check", str(lts_file)])
    assert result.exit_code == 2
    assert result.output == "error: no property given; pass --ltl, --ctl, --invar or --spec-file\n"


def test_check_unknown_backend(lts_file):
    result = runner.invoke(app, ["check", str(lts_file), "--ltl", "F covering", "-b", "spin"])
    assert result.exit_code == 2
    assert result.output == "error: --backend 'spin' is unknown; use one of nusmv, storm, prism or all\n"
