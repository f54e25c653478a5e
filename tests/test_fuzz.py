"""Fuzzing the error promise: generated and mutated system files, LTS files and property strings
through the commands' entry points. Every run ends with exit 0 (or 1 = a property fails), or with
exit 2 and exactly one stderr line starting ``error: `` — never a traceback, never exit 70."""
from __future__ import annotations

import json
import os

import pytest
from hypothesis import given, settings, strategies as st
from typer.testing import CliRunner

from lts2smv.cli import app
from repo_paths import EXAMPLES

runner = CliRunner()
LSHAPE = EXAMPLES / "lshape.json"
LDOC = json.loads(LSHAPE.read_text())

json_leaf = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True), st.text(max_size=8),
                      st.sampled_from(["1/2", "5/2", "0.25", "1e3", "-0", "1/0", "x", "r1", "", "1e999999"]))
json_value = st.recursive(json_leaf, lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=6), inner, max_size=3)), max_leaves=12)


def check_contract(res, allowed=(0,), what: object = None) -> None:
    if os.environ.get("LTS2SMV_FUZZ_LOG"):  # to count the distinct inputs tried and refused
        with open(os.environ["LTS2SMV_FUZZ_LOG"], "a", encoding="utf-8") as log:
            log.write(json.dumps([res.exit_code, repr(what)]) + "\n")
    assert "Traceback" not in res.stderr + res.stdout, res.stderr
    if res.exit_code == 2:
        lines = res.stderr.splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), res.stderr
    else:
        assert res.exit_code in allowed, (res.exit_code, res.stderr, res.exception)


def _set(doc, path, value):
    """Replace the item at ``path`` (a list of keys / indices, taken modulo the sizes)."""
    node = doc
    for i, step in enumerate(path):
        last = i == len(path) - 1
        if isinstance(node, dict) and node:
            key = sorted(node)[step % len(node)]
        elif isinstance(node, list) and node:
            key = step % len(node)
        else:
            return doc
        if last or not isinstance(node[key], (dict, list)):
            node[key] = value
            return doc
        node = node[key]
    return doc


@st.composite
def system_bytes(draw) -> bytes:
    kind = draw(st.sampled_from(["mutate", "value", "bytes"]))
    if kind == "value":
        return json.dumps(draw(json_value)).encode()
    data = json.dumps(_set(json.loads(json.dumps(LDOC)), draw(st.lists(st.integers(0, 20), min_size=1, max_size=3)), draw(json_value))).encode()
    if kind == "bytes":
        pos = draw(st.integers(0, len(data)))
        junk = draw(st.binary(max_size=4))
        data = data[:pos] + junk + data[pos + draw(st.integers(0, 3)):]
    return data


@settings(max_examples=150)
@given(data=system_bytes(), command=st.sampled_from(["info", "count"]))
def test_fuzz_system_files(tmp_path_factory, data, command):
    path = tmp_path_factory.mktemp("sys") / "s.json"
    path.write_bytes(data)
    args = ["info", str(path)] if command == "info" else ["count", str(path), "-k", "1"]
    check_contract(runner.invoke(app, args), what=(command, data))


@pytest.fixture(scope="module")
def lts_text(tmp_path_factory) -> str:
    out = tmp_path_factory.mktemp("lts") / "l.json"
    assert runner.invoke(app, ["build", str(LSHAPE), "-o", str(out)]).exit_code == 0
    return out.read_text()


@settings(max_examples=120)
@given(path=st.lists(st.integers(0, 400), min_size=1, max_size=4), value=json_value, cut=st.one_of(st.none(), st.integers(0, 20000)),
       fmt=st.sampled_from(["aut", "prism", "nusmv"]))
def test_fuzz_lts_files(tmp_path_factory, lts_text, path, value, cut, fmt):
    folder = tmp_path_factory.mktemp("ltsf")
    doc = _set(json.loads(lts_text), path, value)
    text = json.dumps(doc)
    if cut is not None:
        text = text[: cut % (len(text) + 1)]
    src = folder / "bad.json"
    src.write_text(text)
    res = runner.invoke(app, ["export", str(src), "-f", fmt, "-o", str(folder / "o")])
    check_contract(res, what=(fmt, text))
    if res.exit_code == 2:
        assert sorted(p.name for p in folder.iterdir()) == ["bad.json"]


TOKENS = ["covering", "connectivity", "see_r1_r2", "deadlock", "bogus", "\"covering\"", "true", "false", "!", "&", "|", "->", "<->",
          "U", "X", "F", "G", "EX", "AF", "AG", "EG", "E", "A", "[", "]", "(", ")", " ", "\n", "#", "\"", "\\", "é", "1", ":"]


@settings(max_examples=200)
@given(tokens=st.lists(st.sampled_from(TOKENS), max_size=30), kind=st.sampled_from(["--ltl", "--ctl", "--invar"]))
def test_fuzz_properties(tmp_path_factory, lts_text, tokens, kind):
    folder = tmp_path_factory.mktemp("prop")
    src = folder / "l.json"
    src.write_text(lts_text)
    res = runner.invoke(app, ["export", str(src), "-f", "nusmv", "-o", str(folder / "m.smv"), kind, " ".join(tokens)])
    check_contract(res, what=(kind, tokens))


@settings(max_examples=60)
@given(data=system_bytes())
def test_fuzz_system_files_through_build(tmp_path_factory, data):
    folder = tmp_path_factory.mktemp("build")
    path = folder / "s.json"
    path.write_bytes(data)
    res = runner.invoke(app, ["build", str(path), "-o", str(folder / "out.json"), "--max-states", "100000"])
    check_contract(res, what=("build", data))
    if res.exit_code == 2:
        assert sorted(p.name for p in folder.iterdir()) == ["s.json"]


@settings(max_examples=60)
@given(path=st.lists(st.integers(0, 400), min_size=1, max_size=4), value=json_value)
def test_fuzz_lts_files_through_validate(tmp_path_factory, lts_text, path, value):
    folder = tmp_path_factory.mktemp("ltsv")
    src = folder / "bad.json"
    src.write_text(json.dumps(_set(json.loads(lts_text), path, value)))
    res = runner.invoke(app, ["validate", str(src), "--samples", "20", "--steps", "5", "--workers", "1",
                              "--witness-dir", str(folder / "w")])
    check_contract(res, allowed=(0, 1), what=("validate", path, value))


ALGORITHM = (EXAMPLES / "algorithms" / "bounce.toml").read_text()


@settings(max_examples=80)
@given(pos=st.integers(0, len(ALGORITHM)), cut=st.integers(0, 6),
       junk=st.sampled_from(["", "x", "=", "\"", "[", "]", "->", "goto", "1/3", "cw", "mode", "\n", "#", "é", "0", "when"]))
def test_fuzz_algorithm_files(tmp_path_factory, pos, cut, junk):
    folder = tmp_path_factory.mktemp("alg")
    alg = folder / "a.toml"
    alg.write_text(ALGORITHM[:pos] + junk + ALGORITHM[pos + cut:])
    res = runner.invoke(app, ["build", str(LSHAPE), "--algorithm", str(alg), "-o", str(folder / "p.json"),
                              "--cache-dir", str(folder / "cache")])
    check_contract(res, what=("algorithm", pos, cut, junk))
    if res.exit_code == 2:
        assert not (folder / "p.json").exists()
