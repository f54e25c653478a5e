"""Issue 13, table-driven: every listed hostile input gives one ``error:`` line and exit 2 (or a
documented success), no traceback and no file left behind; plus the bug boundary (exit 70),
--debug, SIGTERM cleanup, stale temporaries and the umask."""
from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from lts2smv.cli import app
from repo_paths import EXAMPLES, POLYGONS, ROOT

runner = CliRunner()
LSHAPE = EXAMPLES / "lshape.json"
LDOC = json.loads(LSHAPE.read_text())


@pytest.fixture(scope="module")
def lts_file(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("lts") / "l.json"
    res = runner.invoke(app, ["build", str(LSHAPE), "-o", str(out)])
    assert res.exit_code == 0, res.output
    return out


def files_in(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def assert_one_error(res, *needles: str, code: int = 2) -> str:
    """Exit ``code`` (2: the input), exactly one stderr line starting 'error: ', no traceback; returns the line."""
    assert res.exit_code == code, (res.exit_code, res.stdout, res.stderr, res.exception)
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.stderr
    assert "Traceback" not in res.stderr + res.stdout
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


def lts_edit(lts_file: Path, tmp: Path, edit) -> Path:
    doc = json.loads(lts_file.read_text())
    edit(doc)
    out = tmp / "edited.json"
    out.write_text(json.dumps(doc))
    return out


def sysdoc(**changes) -> dict:
    return {**LDOC, **changes}


# (id, file content as bytes, command, expected words in the error line)
SYSTEM_FILES = [
    ("utf16", json.dumps(LDOC).encode("utf-16"), "info", ["not UTF-8", "UTF-16"]),
    ("latin1", json.dumps(sysdoc(names=["r1", "ré"]), ensure_ascii=False).encode("latin-1"), "info", ["not UTF-8", "0xe9"]),
    ("nested", b"[" * 100_000 + b"]" * 100_000, "info", ["nested too deeply"]),
    ("bigint", json.dumps(sysdoc(polygon=[[0, 0], [1, 0], [0, 4]])).replace("[1, 0]", "[" + "9" * 5000 + ", 0]").encode(), "info", ["5000 digits"]),
    ("bigexp", json.dumps(sysdoc(polygon=[[0, 0], ["1e100000000", 0], [0, 4]])).encode(), "count", ["polygon[1]", "too large"]),
    ("bigratio", json.dumps(sysdoc(polygon=[[0, 0], ["1/" + "7" * 2000, 0], [0, 4]])).encode(), "info", ["too large"]),
    ("dupkey", b'{"polygon": [[0,0],[4,0],[4,4]], "robots": [[1,0]], "robots": [[2,0]]}', "info", ["appears twice", "robots"]),
    ("newline-name", json.dumps(sysdoc(names=["r1", "r2\n"])).encode(), "build", ["names[1]", "not an identifier"]),
    ("see-clash", json.dumps({"polygon": [[0, 0], [8, 0], [8, 8], [0, 8]], "robots": [[1, 0], [2, 0], [3, 0], [4, 0]], "names": ["a_b", "c", "a", "b_c"]}).encode(), "info", ["see_a_b_c"]),
    ("action-clash", json.dumps({"polygon": [[0, 0], [8, 0], [8, 8], [0, 8]], "robots": [[1, 0], [2, 0], [3, 0]], "names": ["see_x", "x", "cw"]}).encode(), "info", ["see_x_cw"]),
    ("too-many-vertices", json.dumps({"polygon": [[i, i * i] for i in range(5001)], "robots": [["1/2", "1/2"]]}).encode(), "count", ["5001 vertices", "at most 5000"]),
]


@pytest.mark.parametrize("case, data, command, needles", SYSTEM_FILES, ids=[c[0] for c in SYSTEM_FILES])
def test_bad_system_files(tmp_path, case, data, command, needles):
    path = tmp_path / "s.json"
    path.write_bytes(data)
    args = {"info": ["info", str(path)], "count": ["count", str(path), "-k", "1"], "build": ["build", str(path), "-o", str(tmp_path / "o.json")]}[command]
    start = time.perf_counter()
    assert_one_error(runner.invoke(app, args), *needles)
    assert time.perf_counter() - start < 20
    assert files_in(tmp_path) == {"s.json"}


def test_utf8_bom_is_accepted(tmp_path):
    path = tmp_path / "s.json"
    path.write_bytes(b"\xef\xbb\xbf" + LSHAPE.read_bytes())
    res = runner.invoke(app, ["info", str(path)])
    assert res.exit_code == 0 and "vertices: 6" in res.stdout


@pytest.mark.parametrize("text", [" & ".join(["covering"] * 500), "!" * 2000 + "covering", "G " * 10_000 + "covering", "covering | " * 60_000 + "covering"])
def test_huge_properties(tmp_path, lts_file, text):
    res = runner.invoke(app, ["export", str(lts_file), "-f", "nusmv", "-o", str(tmp_path / "m.smv"), "--ltl", text])
    assert_one_error(res, "split it into several properties")
    assert files_in(tmp_path) == set()


def test_depth_limit_itself_is_accepted(tmp_path, lts_file):
    for text in (" & ".join(["covering"] * 250), "(" * 5000 + "covering" + ")" * 5000):
        res = runner.invoke(app, ["export", str(lts_file), "-f", "prism", "-o", str(tmp_path / "m"), "--ltl", text])
        assert res.exit_code == 0, res.stderr


@pytest.mark.parametrize("make_args, needles", [
    (lambda t, l: ["build", str(LSHAPE), "-o", str(t / "nodir" / "x.json")], ["does not exist"]),
    (lambda t, l: ["build", str(LSHAPE), "-o", str(t / "adir.json")], ["is a folder"]),
    (lambda t, l: ["show", str(LSHAPE), "-o", str(t / "nodir" / "x.png")], ["does not exist"]),
    (lambda t, l: ["check", str(l), "--invar", "covering", "--trace-out", str(t / "nodir" / "t.json")], ["--trace-out", "does not exist"]),
    (lambda t, l: ["export", str(l), "-f", "prism", "-o", str(t / "out")], ["out.lab", "is a folder"]),
])
def test_output_paths_checked_first(tmp_path, lts_file, make_args, needles):
    (tmp_path / "adir.json").mkdir()
    (tmp_path / "out.lab").mkdir()
    before = files_in(tmp_path)
    assert_one_error(runner.invoke(app, make_args(tmp_path, lts_file)), *needles)
    assert files_in(tmp_path) == before  # no .tra / .sta left behind, no temporary


LTS_EDITS = [
    ("target999", lambda d: d["transitions"].__setitem__(0, [0, 0, 999]), ["target state out of range"]),
    ("initial99", lambda d: d.__setitem__("initial", 99), ["initial state 99"]),
    ("action50", lambda d: d["transitions"].__setitem__(0, [0, 50, 1]), ["action out of range"]),
    ("source-1", lambda d: d["transitions"].__setitem__(0, [-1, 0, 0]), ["source state out of range"]),
    ("float-index", lambda d: d["transitions"].__setitem__(0, [0, 1.5, 1]), ["integer triples"]),
    ("label", lambda d: d["states"][3]["labels"].append("bogus"), ["'bogus'"]),
    ("edge", lambda d: d["states"][3].__setitem__("edges", [77, 0]), ["edges"]),
    ("schema", lambda d: d.__setitem__("schema", "lts2smv-lts/9"), ["schema"]),
    ("truncated", lambda d: d["states"].pop(), ["num_states"]),
    ("name", lambda d: d["system"].__setitem__("names", ["r1", "r2\n"]), ["names[1]"]),
    ("action-prop", lambda d: d["propositions"].__setitem__(0, "r1_cw"), ["both an action and a proposition"]),
]


@pytest.mark.parametrize("case, edit, needles", LTS_EDITS, ids=[c[0] for c in LTS_EDITS])
@pytest.mark.parametrize("command", ["export", "check", "validate", "show"])
def test_bad_lts_files(tmp_path, lts_file, case, edit, needles, command):
    bad = lts_edit(lts_file, tmp_path, edit)
    args = {
        "export": ["export", str(bad), "-f", "aut", "-o", str(tmp_path / "o.aut")],
        "check": ["check", str(bad), "--invar", "covering", "--backend", "nusmv"],
        "validate": ["validate", str(bad), "-n", "10", "-m", "10", "-j", "1"],
        "show": ["show", str(LSHAPE), "--lts", str(bad), "-o", str(tmp_path / "o.png")],
    }[command]
    assert_one_error(runner.invoke(app, args), "not a readable lts2smv LTS file", *needles)
    assert files_in(tmp_path) == {"edited.json"}


def test_bad_npz(tmp_path, lts_file):
    import numpy as np

    good = tmp_path / "l.npz"
    assert runner.invoke(app, ["build", str(LSHAPE), "-o", str(good)]).exit_code == 0
    with np.load(good) as data:
        arrays = {k: data[k] for k in data.files}
    arrays["transitions"] = arrays["transitions"].copy()
    arrays["transitions"][0, 2] = 999
    bad = tmp_path / "bad.npz"
    np.savez(bad, **arrays)
    assert_one_error(runner.invoke(app, ["export", str(bad), "-f", "aut", "-o", str(tmp_path / "o.aut")]), "target state out of range")
    (tmp_path / "junk.npz").write_bytes(b"PK\x03\x04 not a zip")
    assert_one_error(runner.invoke(app, ["export", str(tmp_path / "junk.npz"), "-f", "aut", "-o", str(tmp_path / "o.aut")]), "not a readable")


@pytest.mark.parametrize("args, needles", [
    (["count", str(POLYGONS / "fig1a.json"), "-k", "100"], ["1 to 4"]),
    (["count", str(POLYGONS / "fig1a.json"), "-k", "99999999999999999999"], ["1 to 4"]),
    (["count", str(POLYGONS / "fig1a.json"), "-k", "0"], ["1 to 4"]),
    (["count", str(POLYGONS / "fig1a.json"), "-k", "abc"], ["count: Invalid value for '-k'", "--help"]),
    (["bogus-command"], ["No such command"]),
    (["build", str(POLYGONS / "fig1a.json"), "-o", "never.json", "--max-states", "1000"], ["18524 states", "--max-states 18524"]),
    (["build", str(POLYGONS / "fig1a.json"), "-o", "never.json", "--max-states", "1000", "--algorithm",
      str(EXAMPLES / "algorithms/sweep_cw.toml"), "--no-cache"], ["18524 states", "--max-states 18524"]),
])
def test_cheap_refusals(args, needles):
    start = time.perf_counter()
    assert_one_error(runner.invoke(app, args), *needles)
    assert time.perf_counter() - start < 15  # refused before the expensive work
    assert not Path("never.json").exists()


PLUGIN = '''
import sys
def raises(view): raise RuntimeError("boom")
def none(view): return None
def integer(view): return 3
def unhashable(view): return [["r1_cw"]]
def string(view): return "r1_cw"
def exits(view): sys.exit(0)
def unknown(view): return {"r9_up"}
def fine(view): return ["r1_cw"]
notfunc = 3
'''


@pytest.mark.parametrize("spec, needles", [
    ("raises", ["RuntimeError: boom"]), ("none", ["returned None"]), ("integer", ["returned 3"]),
    ("unhashable", ["returned [['r1_cw']]"]), ("string", ["returned 'r1_cw'", "not a value of type str"]),
    ("exits", ["sys.exit(0)"]), ("unknown", ["unknown move 'r9_up'"]), ("notfunc", ["not a function"]),
    ("missing", ["no attribute"]), ("@syntax", ["SyntaxError"]), ("@exit", ["sys.exit(0)"]), ("@nomodule", ["cannot import"]),
])
def test_plugin_failures(tmp_path, monkeypatch, spec, needles):
    tag = tmp_path.name.replace("-", "_").replace("[", "_").replace("]", "_").replace("@", "_")
    (tmp_path / f"plug_{tag}.py").write_text(PLUGIN)
    (tmp_path / f"plug_syn_{tag}.py").write_text("def f(:\n")
    (tmp_path / f"plug_exit_{tag}.py").write_text("raise SystemExit(0)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    target = {"@syntax": f"plug_syn_{tag}:f", "@exit": f"plug_exit_{tag}:f", "@nomodule": f"plug_none_{tag}:f"}.get(spec, f"plug_{tag}:{spec}")
    res = runner.invoke(app, ["build", str(LSHAPE), "-o", str(tmp_path / "o.json"), "--policy", target])
    assert_one_error(res, f"--policy '{target}'", *needles)
    assert not (tmp_path / "o.json").exists()


def test_internal_bug_is_exit_70_with_traceback_file(monkeypatch, tmp_path):
    import lts2smv.cli.core as core

    monkeypatch.setattr(core, "compute_events", lambda system: 1 // 0)
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    res = runner.invoke(app, ["info", str(LSHAPE)])
    assert res.exit_code == 70
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: internal error ZeroDivisionError") and "Traceback" not in res.stderr
    reports = list(tmp_path.glob("lts2smv-crash-*.txt"))
    assert len(reports) == 1 and "ZeroDivisionError" in reports[0].read_text() and str(reports[0]) in lines[0]
    res = runner.invoke(app, ["--debug", "info", str(LSHAPE)])
    assert isinstance(res.exception, ZeroDivisionError)  # --debug lets the traceback through


def _lshape_three(tmp_path: Path) -> Path:
    """A system whose build takes seconds: polygon (a) of Fig. 1 with three robots."""
    doc = json.loads((POLYGONS / "fig1a.json").read_text())
    from lts2smv.system import parse_system
    from lts2smv.abstraction.events import compute_events

    system = parse_system(doc, "fig1a")
    ev = compute_events(system)
    # three robots at midpoints of the first three intervals on distinct edges
    robots = []
    for iv in ev.intervals:
        if len(robots) == 3:
            break
        a, b = system.edge(iv.edge)
        t = (iv.lo + iv.hi) / 2
        p = [str(a.x + (b.x - a.x) * t), str(a.y + (b.y - a.y) * t)]
        robots.append(p)
    doc["robots"] = robots
    doc.pop("names", None)
    path = tmp_path / "a3.json"
    path.write_text(json.dumps(doc))
    return path


def test_sigterm_leaves_no_file(tmp_path):
    system = _lshape_three(tmp_path)
    out = tmp_path / "out.json"
    proc = subprocess.Popen([sys.executable, "-m", "lts2smv", "build", str(system), "-o", str(out), "--max-states", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    time.sleep(6)
    assert proc.poll() is None, "the build finished too early to be interrupted"
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert err.strip().splitlines() == ["error: interrupted by SIGTERM; no output file was left behind"]
    assert files_in(tmp_path) == {"a3.json"}


def test_stale_temporary_is_cleaned_and_umask_respected(tmp_path):
    from lts2smv.outputs import TMP_TAG

    out = tmp_path / "l.json"
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True).stdout.strip()
    stale = tmp_path / f".l.json.{dead}-deadbeef{TMP_TAG}.json"
    stale.write_text("half")
    old = os.umask(0o027)
    try:
        assert runner.invoke(app, ["build", str(LSHAPE), "-o", str(out)]).exit_code == 0
    finally:
        os.umask(old)
    assert files_in(tmp_path) == {"l.json"}
    assert stat.S_IMODE(out.stat().st_mode) == 0o640


def test_out_of_memory_is_one_line_exit_3_and_no_output(monkeypatch, tmp_path):
    import lts2smv.cli.core as core

    def exhausted(system):
        raise MemoryError

    monkeypatch.setattr(core, "compute_events", exhausted)
    out = tmp_path / "o.lts.npz"
    line = assert_one_error(runner.invoke(app, ["build", str(LSHAPE), "-o", str(out)]), code=3)
    assert line.startswith("error: out of memory")
    assert not out.exists()


def _refused_write() -> OSError:
    """numpy's own error for bytes the disk refuses: /dev/full answers every write with ENOSPC."""
    import numpy as np

    try:
        np.arange(4096).tofile("/dev/full")
    except OSError as err:
        return err
    raise AssertionError("/dev/full took the bytes")


def test_out_of_space_is_told_from_other_write_errors():
    import errno

    from lts2smv.outputs import out_of_space

    assert out_of_space(OSError(errno.ENOSPC, "No space left on device"))
    assert out_of_space(OSError(errno.EDQUOT, "Disk quota exceeded"))
    with pytest.raises(OSError) as real:
        with open("/dev/full", "wb", buffering=0) as handle:
            handle.write(b"x")
    assert out_of_space(real.value)
    assert out_of_space(_refused_write())  # no errno: only its message says the write fell short
    assert not out_of_space(OSError(errno.EACCES, "Permission denied"))
    assert not out_of_space(FileNotFoundError(errno.ENOENT, "No such file or directory"))
    assert not out_of_space(OSError("a short read of 12 bytes"))


def test_a_full_disk_is_one_line_exit_3_and_no_output(monkeypatch, tmp_path):
    import lts2smv.cli.core as core
    from lts2smv.outputs import atomic_write

    full = _refused_write()

    def refused(lts, path):
        def write(handle):
            handle.write(b"the first bytes")
            raise full

        atomic_write(path, write)

    monkeypatch.setattr(core, "write_npz", refused)
    line = assert_one_error(runner.invoke(app, ["build", str(LSHAPE), "-o", str(tmp_path / "o.lts.npz")]),
                            "free some disk space", code=3)
    assert line.startswith("error: no space left on the disk") and "bug" not in line
    assert files_in(tmp_path) == set()  # neither the output nor its temporary


def _open_in(folder: Path) -> list[int]:
    """This process's open descriptors of files in ``folder`` (unlinked ones included)."""
    out = []
    for fd in os.listdir("/proc/self/fd"):
        try:
            target = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            continue
        if target.startswith(str(folder) + "/"):
            out.append(int(fd))
    return out


def test_scratch_arrays_reserve_their_blocks_so_a_full_disk_is_an_error_not_a_sigbus(monkeypatch, tmp_path):
    """A sparse memory-mapped file on a full disk kills the process with SIGBUS at the first write into
    a hole (a four-robot build did, with no message); reserved blocks make the shortage an OSError at once."""
    import errno

    import numpy as np

    from lts2smv.abstraction import shard_merge
    from lts2smv.abstraction.shard_merge import Scratch

    size = 1 << 20
    array = Scratch(tmp_path).array(np.int64, (size // 8,))
    (fd,) = _open_in(tmp_path)
    assert os.fstat(fd).st_blocks * 512 >= size  # allocated before any write, not a hole
    array[:] = 7
    assert int(array.sum()) == 7 * (size // 8)
    del array

    def no_room(fd, offset, length):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(shard_merge.os, "posix_fallocate", no_room)
    before = _open_in(tmp_path)
    with pytest.raises(OSError) as err:
        Scratch(tmp_path).array(np.int32, (1000, 4))
    assert err.value.errno == errno.ENOSPC
    assert _open_in(tmp_path) == before  # the temporary is closed (and so gone)
