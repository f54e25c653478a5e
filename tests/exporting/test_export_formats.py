"""Exports: golden files byte for byte, determinism, format facts checked by hand, refusals."""
import re
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from lts2smv.errors import ExportError
from lts2smv.choices import FORMATS
from lts2smv.exporting.common import runs
from lts2smv.exporting.formats import export
from lts2smv.exporting.nusmv_factored import resolve_encoding
from lts2smv.lts import LTS

from regen_golden import GOLDEN, random_lts, square_one_robot, two_robots_deadlock, write_all
from repo_paths import ROOT as REPO_ROOT

ROOT = REPO_ROOT


def test_golden_files_match(tmp_path):
    written = write_all(tmp_path)
    names = sorted(p.name for p in written)
    assert names == sorted(p.name for p in GOLDEN.iterdir() if p.is_file()), "run: python -m tests.regen_golden"  # golden/algorithms: products
    for path in written:
        assert path.read_bytes() == (GOLDEN / path.name).read_bytes(), f"{path.name} differs; run python -m tests.regen_golden and review"


def test_output_is_deterministic(tmp_path):
    lts = random_lts(60, seed=3, degree=3)
    for fmt in FORMATS:
        a = export(lts, fmt, tmp_path / f"a.{fmt}")
        b = export(lts, fmt, tmp_path / f"b.{fmt}")
        for pa, pb in zip(a, b):
            assert pa.read_bytes() == pb.read_bytes()


def test_both_nusmv_encodings_are_deterministic(tmp_path):
    lts = random_lts(60, seed=3, degree=3)
    for encoding in ("flat", "factored"):
        a = export(lts, "nusmv", tmp_path / "a.smv", encoding=encoding).popitem()[0].read_bytes()
        b = export(lts, "nusmv", tmp_path / "b.smv", encoding=encoding).popitem()[0].read_bytes()
        assert a == b and (b"interval_r1 : 0.." in a) == (encoding == "factored")


def test_auto_encoding_is_factored_for_robot_systems_and_flat_for_random_ones():
    assert resolve_encoding(two_robots_deadlock(), "auto") == "factored"
    assert resolve_encoding(random_lts(2000, seed=1, degree=2), "auto") == "flat"
    assert resolve_encoding(random_lts(2000, seed=1, degree=2), "factored") == "factored"
    with pytest.raises(ExportError, match="NuSMV encoding 'bdd' is unknown"):
        resolve_encoding(two_robots_deadlock(), "bdd")


def test_factored_states_are_intervals_plus_residual():
    from lts2smv.exporting.common import names_for
    from lts2smv.exporting.nusmv_factored import factoring

    lts = random_lts(200, seed=5, degree=2)
    fact = factoring(lts, names_for(lts, "nusmv"))
    assert fact.variables == ("interval_r1", "interval_r2", "residual")
    assert len(fact.state_of()) == lts.num_states  # injective
    assert (fact.coords[:, :2] == lts.robot_intervals).all()


def test_runs_by_hand():
    assert runs(np.array([0, 1, 1, 0, 1, 0, 1, 1, 1], bool)) == [(1, 2), (4, 4), (6, 8)]
    assert runs(np.zeros(3, bool)) == []


def test_nusmv_transitions_are_the_lts_transitions(tmp_path):
    lts = two_robots_deadlock()
    text = (export(lts, "nusmv", tmp_path / "m.smv", encoding="flat").popitem()[0]).read_text()
    found = set()
    body_lines = text.split("TRANS\n")[1].split("\n  ;\n")[0].splitlines()
    assert len(body_lines) == lts.num_states
    assert sum(l.count("(") - l.count(")") for l in body_lines) == 0
    for src, body in re.findall(r"state = 0ud3_(\d+) & \((.*)\)", text):
        for act, dst in re.findall(r"move = (\w+) & next\(state\) = 0ud3_(\d+)", body):
            found.add((int(src), act, int(dst)))
    expected = {(s, lts.actions[a], d) for s, a, d in lts.transitions.tolist()}
    assert found == expected
    assert "state = 0ud3_2;" in text.split("INIT")[1]  # the initial state is 2


def test_prism_explicit_format(tmp_path):
    lts = two_robots_deadlock()
    files = export(lts, "prism", tmp_path / "m")
    tra, sta, lab, props = (tmp_path / f"m{e}" for e in (".tra", ".sta", ".lab", ".props"))
    assert list(files) == [tra, sta, lab, props]
    lines = tra.read_text().splitlines()
    assert lines[0] == "6 11 11"
    for line in lines:
        assert line == line.strip() and "  " not in line
    # state 2 has three choices numbered 0,1,2, each probability 1 with its action
    assert [l for l in lines[1:] if l.startswith("2 ")] == ["2 0 3 1 r1_cw", "2 1 0 1 r2_cw", "2 2 1 1 r2_ccw"]
    assert sta.read_text().splitlines()[0] == "(s,edge_r1,interval_r1,edge_r2,interval_r2)"
    lab_lines = lab.read_text().splitlines()
    assert lab_lines[0] == '0="init" 1="connectivity" 2="covering" 3="see_r1_r2" 4="see_r2_r1" 5="deadlock_"'
    assert "0:" not in [l.split()[0] for l in lab_lines[1:]]  # state 0 has no label: omitted
    assert "2: 0 1 2 3 4" in lab_lines  # the initial state carries init
    assert props.read_text() == ""


def test_aut_has_initial_state_zero_and_ascii(tmp_path):
    lts = two_robots_deadlock()
    path = export(lts, "aut", tmp_path / "m.aut").popitem()[0]
    lines = path.read_bytes().decode("ascii").splitlines()
    n_loops = int(lts.labels.sum())
    assert lines[0] == f"des (0, {len(lts.transitions) + n_loops}, 6)"
    # the old initial state 2 is now 0 and the old 0 is now 2: old 2 -r1_cw-> 3 becomes 0 -r1_cw-> 3
    assert '(0,"r1_cw",3)' in lines and '(2,"r1_cw",1)' in lines
    assert '(5,"prop_deadlock",5)' in lines


def test_dot_refuses_large(tmp_path):
    with pytest.raises(ExportError, match="more than the dot limit of 5"):
        export(two_robots_deadlock(), "dot", tmp_path / "m.dot", max_states=5)
    assert not (tmp_path / "m.dot").exists()


def test_state_without_successor_is_refused_and_nothing_written(tmp_path):
    base = square_one_robot()
    broken = LTS(**{f: getattr(base, f) for f in LTS.__dataclass_fields__ if f != "transitions"},
                 transitions=base.transitions[base.transitions[:, 0] != 3])
    for fmt in ("nusmv", "prism", "prism-lang"):
        with pytest.raises(ExportError, match="state 3 has no outgoing transition"):
            export(broken, fmt, tmp_path / f"x.{fmt}")
    assert list(tmp_path.iterdir()) == []


def test_missing_folder_is_a_clear_error(tmp_path):
    with pytest.raises(ExportError, match="does not exist"):
        export(square_one_robot(), "nusmv", tmp_path / "nope" / "m.smv")


def test_robot_names_cannot_inject_model_code(tmp_path):
    base = square_one_robot()
    evil = "r1;\nTRANS FALSE;--"
    lts = LTS(**{**{f: getattr(base, f) for f in LTS.__dataclass_fields__},
                 "names": (evil,), "actions": (f"{evil}_cw", f"{evil}_ccw"),
                 "propositions": ("connectivity", "covering", "deadlock\nINVARSPEC FALSE")})
    for fmt in FORMATS:
        for path in export(lts, fmt, tmp_path / f"e.{fmt}"):
            for line in path.read_text().splitlines():
                if "TRANS FALSE" in line or "INVARSPEC FALSE" in line:  # only inside a one-line comment
                    assert line.startswith(("-- ", "// ")), (fmt, line)


def test_wheel_ships_the_templates(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-w", str(tmp_path), str(ROOT)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    wheel = next(tmp_path.glob("lts2smv-*.whl"))
    names = set(zipfile.ZipFile(wheel).namelist())
    templates = {p.name for p in (ROOT / "templates").glob("*.j2")}
    assert templates and {f"lts2smv/templates/{t}" for t in templates} <= names


def test_cli_encoding_option(tmp_path):
    from typer.testing import CliRunner

    from lts2smv.cli import app
    from lts2smv.lts_writers import write_json

    source = tmp_path / "two2.lts.json"
    write_json(two_robots_deadlock(), source)
    runner = CliRunner()
    for encoding, golden in (("flat", "two2.nusmv-flat.smv"), ("auto", "two2.nusmv.smv"), ("factored", "two2.nusmv.smv")):
        out = tmp_path / f"{encoding}.smv"
        spec = tmp_path / "spec.txt"
        spec.write_text("ltl: G connectivity\nctl: EF deadlock\nctl: A[ !deadlock U covering ]\nltl: F G deadlock\n")
        result = runner.invoke(app, ["export", str(source), "-f", "nusmv", "-o", str(out), "--spec-file", str(spec), "--encoding", encoding])
        assert result.exit_code == 0, result.output
        assert out.read_bytes() == (GOLDEN / golden).read_bytes(), encoding
    result = runner.invoke(app, ["export", str(source), "-f", "nusmv", "-o", str(tmp_path / "x.smv"), "--encoding", "bdd"])
    assert result.exit_code == 2 and "--encoding 'bdd' is unknown" in result.output
    assert not (tmp_path / "x.smv").exists()


def test_prism_files_are_written_into_their_set_temporaries(tmp_path, monkeypatch):
    """The four PRISM files appear together: one temporary each, written in place (no temporary of a temporary)."""
    import lts2smv.outputs as outputs

    made = []
    real = outputs.temporary_for
    monkeypatch.setattr(outputs, "temporary_for", lambda target: made.append(real(target)) or made[-1])
    export(two_robots_deadlock(), "prism", tmp_path / "m")
    assert sorted(p.suffix for p in made) == sorted([".tra", ".sta", ".lab", ".props"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.lab", "m.props", "m.sta", "m.tra"]
