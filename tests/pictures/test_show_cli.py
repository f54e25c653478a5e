"""``lts2smv show``: images of the requested size for each mode, byte-identical reruns, one-line errors."""
from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest
import typer
from PIL import Image
from typer.testing import CliRunner

from lts2smv.cli.show import show_command
from lts2smv.lts import LTS
from lts2smv.lts_writers import write_json
from repo_paths import ROOT as REPO_ROOT

ROOT = REPO_ROOT
LSHAPE = ROOT / "examples" / "lshape.json"
POLYGON = json.loads(LSHAPE.read_text())["polygon"]


def _group() -> typer.Typer:
    """The show command inside a command group, as in the full CLI."""
    group = typer.Typer(add_completion=False)
    group.callback()(lambda: None)
    group.command("show")(show_command)
    return group


APP = _group()


def run(*args: str):
    return CliRunner().invoke(APP, ["show", *map(str, args)])


def test_show_is_registered_on_the_real_app():
    from lts2smv.cli import app

    assert "show" in [c.name for c in app.registered_commands]


@pytest.fixture
def files(tmp_path: Path) -> dict[str, Path]:
    system = tmp_path / "lshape.json"
    shutil.copy(LSHAPE, system)
    lts = LTS(
        polygon=(("0", "0"), ("0", "2"), ("3", "2"), ("3", "4"), ("6", "4"), ("6", "0")),
        robots=(("1", "0"), ("6", "5/2")),
        names=("r1", "r2"),
        policy="free",
        actions=("move_r1_cw", "move_r1_ccw", "move_r2_cw", "move_r2_ccw"),
        propositions=("connectivity", "covering", "see_r1_r2"),
        sequences=(("s0",), ("s1",), ("s2",)),
        labels=[[1, 1, 1], [0, 1, 0], [1, 1, 1]],
        robot_edges=[[5, 4], [5, 3], [5, 3]],
        robot_intervals=[[0, 0], [0, 0], [0, 0]],
        witnesses=((("1", "0"), ("6", "5/2")), (("1", "0"), ("9/2", "4")), (("5", "0"), ("9/2", "4"))),
        initial=0,
        transitions=[[0, 3, 1], [1, 1, 2]],
    )
    write_json(lts, tmp_path / "lts.json")
    trace = {
        "system": {"polygon": POLYGON, "robots": [["1", "0"], ["6", "5/2"]], "names": ["r1", "r2"], "policy": "free"},
        "property": "F (covering & !connectivity)",
        "steps": [
            {"state": 0, "action": None, "robots": [["1", "0"], ["6", "5/2"]], "labels": ["connectivity", "covering", "see_r1_r2"]},
            {"state": 1, "action": "move_r2_ccw", "robots": [["1", "0"], ["9/2", "4"]], "labels": ["covering"]},
            {"state": 2, "action": "move_r1_ccw", "robots": [["5", "0"], ["9/2", "4"]], "labels": ["connectivity", "covering", "see_r1_r2"]},
        ],
    }
    (tmp_path / "trace.json").write_text(json.dumps(trace))
    other = dict(trace, system=dict(trace["system"], polygon=[[0, 0], [7, 0], [7, 4], [3, 4], [3, 2], [0, 2]]))
    (tmp_path / "other.json").write_text(json.dumps(other))
    return {"system": system, "lts": tmp_path / "lts.json", "trace": tmp_path / "trace.json", "other": tmp_path / "other.json", "dir": tmp_path}


def _size(path: Path) -> tuple[int, int]:
    assert path.stat().st_size > 1000
    with Image.open(path) as im:
        return im.size


def test_system_png_of_the_requested_size(files):
    out = files["dir"] / "fig.png"
    result = run(files["system"], "-o", out, "--size", "640x480")
    assert result.exit_code == 0, result.output
    assert result.output == f"wrote {out}\n"
    assert _size(out) == (640, 480)
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask  # the usual mode, not mkstemp's 0600


# The L-shape's box is 6 x 4, drawn with a margin of 0.1 * 6 on each side: aspect 5.2 / 7.2.
# A frame is 800 wide, 780 * aspect = 563 pixels of drawing plus 46 for the title and 22 for
# the legend; a filmstrip column is 400 wide, 390 * aspect = 282 plus the title, plus 40 for
# the heading and 22 for the legend under the whole grid.


def test_default_size(files):
    out = files["dir"] / "fig.png"
    assert run(files["system"], "-o", out).exit_code == 0
    assert _size(out) == (800, 563 + 46 + 22)


def test_system_svg(files):
    out = files["dir"] / "fig.svg"
    assert run(files["system"], "-o", out, "--size", "500x400").exit_code == 0
    text = out.read_text()
    assert text.startswith("<?xml") and 'width="360pt" height="288pt"' in text
    assert "<dc:date>" not in text and "Matplotlib" not in text


def test_state_png(files):
    out = files["dir"] / "state.png"
    result = run(files["system"], "-o", out, "--lts", files["lts"], "--state", "1", "--size", "300x300")
    assert result.exit_code == 0, result.output
    assert result.output == f"wrote {out}: state 1\n"
    assert _size(out) == (300, 300)


def test_lts_alone_draws_the_initial_state(files):
    out = files["dir"] / "init.png"
    result = run(files["system"], "-o", out, "--lts", files["lts"])
    assert result.output == f"wrote {out}: state 0\n"


def test_trace_filmstrip(files):
    out = files["dir"] / "film.png"
    result = run(files["system"], "-o", out, "--trace", files["trace"])
    assert result.exit_code == 0, result.output
    assert result.output == f"wrote {out}: 3 steps\n"
    assert _size(out) == (3 * 400, 282 + 46 + 40 + 22)
    assert run(files["system"], "-o", out, "--trace", files["trace"], "--size", "900x700", "--columns", "2").exit_code == 0
    assert _size(out) == (900, 700)


def test_trace_gif(files):
    out = files["dir"] / "film.gif"
    result = run(files["system"], "-o", out, "--trace", files["trace"], "--gif", "--size", "320x300")
    assert result.exit_code == 0, result.output
    assert result.output == f"wrote {out}: 3 frames\n"
    with Image.open(out) as im:
        assert im.size == (320, 300)
        assert im.n_frames == 3


@pytest.mark.parametrize(
    "name,extra",
    [("a.png", []), ("a.svg", []), ("a.gif", ["--trace", "TRACE", "--gif"]), ("b.png", ["--trace", "TRACE"]), ("c.png", ["--lts", "LTS", "--state", "2"])],
)
def test_byte_identical_reruns(files, name, extra):
    extra = [str(files["trace"]) if e == "TRACE" else str(files["lts"]) if e == "LTS" else e for e in extra]
    first, second = files["dir"] / f"1{name}", files["dir"] / f"2{name}"
    assert run(files["system"], "-o", first, *extra).exit_code == 0
    assert run(files["system"], "-o", second, *extra).exit_code == 0
    assert first.read_bytes() == second.read_bytes()


def _error(result, message: str, files) -> None:
    assert result.exit_code == 2
    assert result.output == f"error: {message}\n"
    leftovers = sorted(p.name for p in files["dir"].iterdir() if p.name.startswith(".") or p.suffix in (".png", ".svg", ".gif", ".tmp"))
    assert leftovers == []


def test_unknown_state(files):
    out = files["dir"] / "x.png"
    result = run(files["system"], "-o", out, "--lts", files["lts"], "--state", "9")
    _error(result, f"{files['lts']}: unknown state 9; states are 0..2", files)


def test_trace_from_another_system(files):
    result = run(files["system"], "-o", files["dir"] / "x.png", "--trace", files["other"])
    _error(result, f"{files['other']} was made for another system (its polygon differs from {files['system']}'s)", files)


def test_state_without_lts(files):
    result = run(files["system"], "-o", files["dir"] / "x.png", "--state", "1")
    _error(result, "--state needs --lts LTS.json (the file written by 'lts2smv build')", files)


def test_gif_without_trace(files):
    result = run(files["system"], "-o", files["dir"] / "x.gif", "--gif")
    _error(result, "--gif animates a trace; give --trace trace.json", files)


def test_bad_format(files):
    out = files["dir"] / "x.pdf"
    _error(run(files["system"], "-o", out), f"{out}: unknown picture format .pdf; use .png or .svg", files)


def test_bad_size(files):
    _error(run(files["system"], "-o", files["dir"] / "x.png", "--size", "big"), "--size 'big': give the picture size in pixels as WIDTHxHEIGHT, e.g. 800x800", files)
    _error(run(files["system"], "-o", files["dir"] / "x.png", "--size", "10x10"), "picture size 10x10 is out of range; use 50..20000 pixels per side", files)


def test_bad_system(files):
    bad = files["dir"] / "bad.json"
    bad.write_text('{"polygon": [[0,0],[1,0]], "robots": [[0,0]]}')
    _error(run(bad, "-o", files["dir"] / "x.png"), f"{bad}: polygon has 2 vertices; a polygon needs at least 3", files)


def test_failed_render_leaves_no_file(files, monkeypatch):
    from lts2smv.pictures import draw

    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(draw.plt.Figure, "savefig", boom)
    out = files["dir"] / "x.png"
    with pytest.raises(RuntimeError):
        from lts2smv.cli.show import show

        show(files["system"], out)
    assert not out.exists()
    assert [p.name for p in files["dir"].iterdir() if p.name.startswith(".")] == []


def test_lts_of_another_system(files):
    other = files["dir"] / "other_system.json"
    other.write_text('{"polygon": [[0,0],[7,0],[7,4],[3,4],[3,2],[0,2]], "robots": [[1,0]]}')
    result = run(other, "-o", files["dir"] / "x.png", "--lts", files["lts"], "--state", "0")
    _error(result, f"{files['lts']} was made for another system (its polygon differs from {other}'s); rebuild it with 'lts2smv build {other}'", files)


def test_lts_option_given_a_system_file(files):
    result = run(files["system"], "-o", files["dir"] / "x.png", "--lts", files["system"], "--state", "0")
    assert result.exit_code == 2
    assert result.output.startswith(f"error: {files['system']}: not a readable lts2smv LTS file (")
    assert result.output.count("\n") == 1
