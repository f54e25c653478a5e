"""Algorithm files: every example loads; every mistake is one line with file, item and column, exit 2."""
import json
import subprocess
import sys

import pytest

from repo_paths import EXAMPLES
from lts2smv.algorithms.model import Bin, Choice, Const, Not, Obs
from lts2smv.algorithms.parser import load_algorithm, parse_rule, _RuleError
from lts2smv.errors import InputError
from fractions import Fraction

ALGS = sorted((EXAMPLES / "algorithms").glob("*.toml"))


def test_there_are_at_least_six_documented_examples():
    assert len(ALGS) >= 6
    for path in ALGS:
        alg = load_algorithm(path)
        assert alg.description and path.read_text().startswith("#"), path


def test_rule_syntax_trees():
    guard, choices = parse_rule("when !sees r2 & (covering -> edge = 3) | next_is robot -> cw 1/3 goto b | ccw 2/3", "robots", ("a", "b"))
    assert guard == Bin("|", Bin("&", Not(Obs("sees", None, "r2")), Bin("->", Obs("label", None, "covering"), Obs("edge", None, 3))),
                        Obs("next_is", None, "robot"))
    assert choices == (Choice(None, "cw", Fraction(1, 3), "b"), Choice(None, "ccw", Fraction(2, 3), None))
    guard, choices = parse_rule('when r1.prev_is vertex & at "p1 r1 p2" -> r2 stay 0.25 | r1 cw 0.75 goto a', "central", ("a",))
    assert guard == Bin("&", Obs("prev_is", "r1", "vertex"), Obs("at", None, ("p1", "r1", "p2")))
    assert choices == (Choice("r2", "stay", Fraction(1, 4), None), Choice("r1", "cw", Fraction(3, 4), "a"))
    assert parse_rule("when true -> halt", "robots", ("a",)) == (Const(True), ())


@pytest.mark.parametrize("text,fragment,column", [
    ("when foo -> cw", "unknown observation 'foo'", 6),
    ("when true -> cw 1/2", "sum to 1/2, not exactly 1", 0),
    ("when true -> cw 0.3 | ccw 0.3 | stay 0.3", "sum to 9/10", 0),
    ("when true -> cw 1/2 | ccw", "to every choice of the rule or to none", 0),
    ("when true -> cw goto nowhere", "unknown mode 'nowhere' after goto", 22),
    ("when mode = nowhere -> cw", "unknown mode 'nowhere'", 13),
    ("when r1 sees r2 -> cw", "observations of a per-robot controller are its own", 6),
    ("when true -> r1 cw", "a per-robot controller moves its own robot", 14),
    ("when true -> cw | halt", "'halt' must be the only choice", 0),
    ("when true -> cw 3/2", "not in (0, 1]", 17),
    ("when edge = x -> cw", "needs a number", 13),
    ("when true", "ends too early", 10),
    ("when sees -> cw", "unexpected", 11),
])
def test_rule_errors(text, fragment, column):
    with pytest.raises(_RuleError) as err:
        parse_rule(text, "robots", ("a", "b"))
    assert fragment in str(err.value)
    assert err.value.column == column


def write(tmp_path, text, name="alg.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


HEAD = 'schema = "lts2smv-algorithm/1"\nname = "t"\n'


@pytest.mark.parametrize("body,fragment", [
    ('name = "t"\n', "schema: is None"),
    (HEAD + 'colour = "red"\n', "colour: unknown key"),
    (HEAD + '[robots.default]\ninitial = "a"\n[robots.default.modes]\na = []\n', "must be a non-empty list"),
    (HEAD + '[robots.default]\ninitial = "z"\n[robots.default.modes]\na = ["when true -> cw"]\n', "robots.default.initial: 'z' is not one of the modes"),
    (HEAD + '[robots.default]\ninitial = "cw"\n[robots.default.modes]\ncw = ["when true -> cw"]\n', "not a keyword"),
    (HEAD + '[robots.default]\ninitial = "a"\n[robots.default.modes]\na = ["when true -> cw 1/3 | ccw 1/3"]\n',
     "robots.default.modes.a rule 1: the probabilities sum to 2/3, not exactly 1 in 'when true -> cw 1/3 | ccw 1/3'"),
    (HEAD + 'kind = "central"\n[central]\ninitial = "a"\n[central.modes]\na = ["when sees r2 -> r1 cw"]\n', "must say whose observation"),
    (HEAD + '[robots.default\n', "invalid TOML"),
])
def test_file_errors(tmp_path, body, fragment):
    path = write(tmp_path, body)
    with pytest.raises(InputError) as err:
        load_algorithm(path)
    assert str(err.value).startswith(f"{path}: ") and fragment in str(err.value) and "\n" not in str(err.value)


def test_json_form_is_the_same_structure(tmp_path):
    import tomllib
    src = EXAMPLES / "algorithms" / "bounce.toml"
    data = tomllib.loads(src.read_text())
    path = write(tmp_path, json.dumps(data), "bounce.json")
    a, b = load_algorithm(src), load_algorithm(path)
    assert a.controllers == b.controllers and a.name == b.name


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "lts2smv", *map(str, args)], capture_output=True, text=True, cwd=cwd)


@pytest.mark.parametrize("body,fragment", [
    (HEAD + '[robots.default]\ninitial = "a"\n[robots.default.modes]\na = ["when true -> cw 1/2 | ccw 1/3"]\n', "not exactly 1"),
    (HEAD + '[robots.r9]\ninitial = "a"\n[robots.r9.modes]\na = ["when true -> cw"]\n', "no robot 'r9'"),
    (HEAD + '[robots.default]\ninitial = "a"\n[robots.default.modes]\na = ["when covering -> cw"]\n', "no rule matches the observation"),
    (HEAD + '[robots.default]\ninitial = "a"\n[robots.default.modes]\na = ["when true -> stay"]\n', "no robot ever moves"),
])
def test_cli_bad_algorithm_one_line_exit_2_no_output(tmp_path, body, fragment):
    alg = write(tmp_path, body)
    for cmd in (["build", EXAMPLES / "lshape.json", "--algorithm", alg, "-o", tmp_path / "out.json"],
                ["export", EXAMPLES / "lshape.json", "--algorithm", alg, "-f", "prism", "-o", tmp_path / "out"],
                ["check", EXAMPLES / "lshape.json", "--algorithm", alg, "--query", "Pmax=? [F covering]", "-b", "storm"]):
        proc = run_cli(*cmd, "--cache-dir", tmp_path / "cache")
        assert proc.returncode == 2, proc.stderr
        lines = [l for l in proc.stderr.splitlines() if not l.startswith("warning:")]
        assert len(lines) == 1 and lines[0].startswith("error: ") and fragment in lines[0], proc.stderr
        assert "Traceback" not in proc.stderr
        assert not list(tmp_path.glob("out*"))


def test_cli_bad_query_is_one_line(tmp_path):
    proc = run_cli("check", EXAMPLES / "lshape.json", "--algorithm", EXAMPLES / "algorithms" / "random_walk.toml",
                   "--query", "P=? [F covering]", "--cache-dir", tmp_path)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "say Pmin or Pmax" in proc.stderr
    proc = run_cli("check", EXAMPLES / "lshape.json", "--algorithm", EXAMPLES / "algorithms" / "random_walk.toml",
                   "--query", "Pmax=? [F coverin]", "--cache-dir", tmp_path)
    assert proc.returncode == 2 and "unknown proposition 'coverin'" in proc.stderr


def test_examples_load_quickly():
    """Loose guard (the 100 ms target is measured in benchmarks/algorithms.py): parsing is not pathological."""
    import time
    for path in ALGS:
        t = time.perf_counter()
        load_algorithm(path)
        assert time.perf_counter() - t < 2.0
