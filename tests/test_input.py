"""Reading robot system files: every bad-input class through the CLI, exact numbers, orientation.

Every bad input must give exit code 2, exactly one line on stderr that starts with
``error: <file>:``, no traceback, and no output file. Expected items (nearest boundary points,
meeting points, event names) are computed by hand in the comments.
"""
from __future__ import annotations

import json
from fractions import Fraction as F
from pathlib import Path

import pytest
from typer.testing import CliRunner

from lts2smv.cli import app
from lts2smv.errors import InputError
from lts2smv.geometry.predicates import Point, signed_area2
from lts2smv.system import load_system, parse_system

LPOLY = [[0, 0], [6, 0], [6, 4], [3, 4], [3, 2], [0, 2]]  # the L-shape, listed counterclockwise
LEMMA1 = json.loads(Path(__file__).resolve().parent.parent.joinpath("examples/lemma1_counterexample.json").read_text())

runner = CliRunner()


def write(tmp_path: Path, doc, name: str = "system.json") -> Path:
    path = tmp_path / name
    path.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return path


def run_bad(tmp_path: Path, doc, *, command: str = "build", extra: tuple[str, ...] = ()) -> str:
    """Run a command on a bad file; check the error contract and return the message."""
    path = write(tmp_path, doc)
    before = sorted(p.name for p in tmp_path.iterdir())
    args = [command, str(path), *extra]
    if command == "build":
        args += ["-o", str(tmp_path / "out.json")]
    result = runner.invoke(app, args)
    assert result.exit_code == 2, (result.exit_code, result.stdout, result.stderr)
    assert isinstance(result.exception, SystemExit)
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"error: {path}: "), lines[0]
    assert "Traceback" not in result.stderr and "Traceback" not in result.stdout
    assert result.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # no output, no temporary file
    return lines[0]


def lsys(robots, names=None) -> dict:
    doc = {"polygon": LPOLY, "robots": robots}
    if names is not None:
        doc["names"] = names
    return doc


# --- the polygon -------------------------------------------------------------------------------
@pytest.mark.parametrize("poly", [[[0, 0], [1, 0]], [[0, 0]], []])
def test_fewer_than_three_vertices(tmp_path, poly):
    msg = run_bad(tmp_path, {"polygon": poly, "robots": [[0, 0]]})
    assert f"{len(poly)} vertices" in msg and "at least 3" in msg


def test_zero_length_edge(tmp_path):
    msg = run_bad(tmp_path, {"polygon": [[0, 0], [4, 0], [4, 0], [0, 4]], "robots": [[1, 0]]})
    assert "polygon[1]" in msg and "polygon[2]" in msg and "(4, 0)" in msg


def test_zero_length_closing_edge(tmp_path):
    msg = run_bad(tmp_path, {"polygon": [[0, 0], [4, 0], [0, 4], ["0.0", "0/3"]], "robots": [[1, 0]]})
    assert "polygon[3]" in msg and "polygon[0]" in msg and "(0, 0)" in msg


def test_repeated_vertex_touching_itself(tmp_path):
    # a figure-eight through (2,2): vertices 2 and 5 coincide
    poly = [[0, 0], [4, 0], [2, 2], [4, 4], [0, 4], [2, 2]]
    msg = run_bad(tmp_path, {"polygon": poly, "robots": [[1, 0]]})
    assert "polygon[2]" in msg and "polygon[5]" in msg and "(2, 2)" in msg


def test_self_intersecting_boundary_says_where(tmp_path):
    # bow tie: edge (0,0)-(2,2) crosses edge (2,0)-(0,2) at (1,1)
    msg = run_bad(tmp_path, {"polygon": [[0, 0], [2, 2], [2, 0], [0, 2]], "robots": [[2, 1]]})
    assert "(1, 1)" in msg and "polygon[0]" in msg and "polygon[2]" in msg


def test_self_intersection_at_a_fraction(tmp_path):
    # edges (0,0)-(4,2) and (3,0)-(1,2) meet where y = x/2 and y = 3 - x: x = 2, y = 1
    poly = [[0, 0], [4, 2], [4, 0], [3, 0], [1, 2], [0, 2]]
    msg = run_bad(tmp_path, {"polygon": poly, "robots": [[0, 1]]})
    assert "(2, 1)" in msg


def test_boundary_touching_itself_says_where(tmp_path):
    # the vertex (3,0) lies on the edge (0,0)-(6,0)
    msg = run_bad(tmp_path, {"polygon": [[0, 0], [6, 0], [6, 4], [3, 0], [0, 4]], "robots": [[0, 1]]})
    assert "(3, 0)" in msg


def test_spike_folding_back(tmp_path):
    # (0,0) -> (4,0) -> (2,0): the edge folds back onto the previous one
    msg = run_bad(tmp_path, {"polygon": [[0, 0], [4, 0], [2, 0], [2, 3]], "robots": [[0, 0]]})
    assert "(4, 0)" in msg or "(2, 0)" in msg


def test_all_collinear(tmp_path):
    run_bad(tmp_path, {"polygon": [[0, 0], [1, 0], [2, 0]], "robots": [[1, 0]]})


@pytest.mark.parametrize(
    "coord, shown",
    [("abc", '"abc"'), (True, "true"), (None, "null"), ("1/0", '"1/0"'), ("", '""'), ([1], "[1]"), ("1e", '"1e"')],
)
def test_non_numeric_coordinate(tmp_path, coord, shown):
    poly = [[0, 0], [4, 0], [coord, 4]]
    msg = run_bad(tmp_path, {"polygon": poly, "robots": [[1, 0]]})
    assert "polygon[2]" in msg and shown in msg


def test_non_numeric_robot_coordinate(tmp_path):
    msg = run_bad(tmp_path, lsys([[1, 0], ["six", 1]]))
    assert "robots[1]" in msg and '"six"' in msg


def test_vertex_not_a_pair(tmp_path):
    msg = run_bad(tmp_path, {"polygon": [[0, 0], [4, 0, 1], [0, 4]], "robots": [[1, 0]]})
    assert "polygon[1]" in msg


def test_nan_coordinate(tmp_path):
    msg = run_bad(tmp_path, '{"polygon": [[0, 0], [4, 0], [NaN, 4]], "robots": [[1, 0]]}')
    assert "polygon[2]" in msg


# --- robots ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "robot, nearest",
    [
        # in the notch (exterior): 1/2 below is the edge y = 2, 1 to the right is x = 3
        (["2", "5/2"], "(2, 2)"),
        # interior of the upper part: top edge 1/2 away, right edge 1 away
        ([5, "7/2"], "(5, 4)"),
        # outside, beyond the corner (6,4)
        ([7, 5], "(6, 4)"),
        # outside, right of the right edge: foot of the perpendicular
        ([8, "1/3"], "(6, 1/3)"),
        # just inside the bottom edge
        (["1/2", "0.001"], "(1/2, 0)"),
    ],
)
def test_robot_off_the_boundary_names_nearest_point(tmp_path, robot, nearest):
    msg = run_bad(tmp_path, lsys([[1, 0], robot]))
    assert "robots[1]" in msg and "not on the boundary" in msg
    assert msg.endswith(f"nearest boundary point is {nearest}"), msg


def test_two_robots_at_one_point(tmp_path):
    msg = run_bad(tmp_path, lsys([[1, 0], ["1.0", "0/5"]]))
    assert "robots[0]" in msg and "robots[1]" in msg and "(1, 0)" in msg


def test_empty_robot_list(tmp_path):
    run_bad(tmp_path, lsys([]))


@pytest.mark.parametrize(
    "robot, event",
    [
        ([6, 2], "p2>p3"),  # p2=(0,2) projects through p3=(3,2) to (6,2)
        ([3, 0], "p4>p3"),  # p4=(3,4) projects through p3 to (3,0)
        ([3, 4], "p4"),  # a vertex
        ([0, 0], "p1=p5>p3"),  # p1, and p5=(6,4) projects through p3 onto it
    ],
)
def test_robot_on_an_event_point(tmp_path, robot, event):
    msg = run_bad(tmp_path, lsys([[1, 0], robot]))
    assert "robots[1]" in msg and f"event point {event}" in msg and "--nudge" in msg


def test_robot_on_an_event_point_info(tmp_path):
    msg = run_bad(tmp_path, lsys([[6, 2], [1, 0]]), command="info")
    assert "robots[0]" in msg and "p2>p3" in msg


def test_robot_on_a_projection_of_a_projection(tmp_path):
    # lemma1 polygon: p2=(0,10) projects through p6=(10,4) to (14,8/5); that point projects
    # through p9=(4,0) to (0,-16/25), i.e. parameter 6/25 on edge p1-p2
    doc = dict(LEMMA1, robots=[[0, "-16/25"], [14, 2], [7, 14]])
    msg = run_bad(tmp_path, doc)
    assert "robots[0]" in msg and "(0, -16/25)" in msg and "projection of a projection" in msg


def test_nudge_moves_a_robot_off_an_event(tmp_path):
    path = write(tmp_path, lsys([[1, 0], [6, 2]]))
    out = tmp_path / "out.json"
    result = runner.invoke(app, ["build", str(path), "--nudge", "-o", str(out)])
    assert result.exit_code == 0, result.stderr
    assert "warning:" in result.stderr and "p2>p3" in result.stderr
    lts = json.loads(out.read_text())
    x, y = (F(c) for c in lts["states"][lts["initial"]]["witness"][1])
    assert x == 6 and 0 < y < 4 and y != 2  # on the same edge, off the event
    assert lts["system"]["robots"][0] == ["1", "0"]


def test_nudge_on_a_vertex(tmp_path):
    path = write(tmp_path, lsys([[3, 4], [1, 0]]))
    result = runner.invoke(app, ["info", str(path), "--nudge"])
    assert result.exit_code == 0, result.stderr
    assert "p4" in result.stderr


# --- keys, names, JSON ---------------------------------------------------------------------------
def test_unknown_key(tmp_path):
    doc = lsys([[1, 0]])
    doc["colour"] = "red"
    msg = run_bad(tmp_path, doc)
    assert "'colour'" in msg and "polygon" in msg


def test_missing_polygon(tmp_path):
    msg = run_bad(tmp_path, {"robots": [[1, 0]]})
    assert "polygon" in msg


@pytest.mark.parametrize("bad", ["1r", "r-1", "r 1", "", "_r", "rö", 7, None])
def test_bad_name(tmp_path, bad):
    msg = run_bad(tmp_path, lsys([[1, 0], [6, 3]], names=["ok", bad]))
    assert "names[1]" in msg


def test_duplicate_name(tmp_path):
    msg = run_bad(tmp_path, lsys([[1, 0], [6, 3]], names=["a", "a"]))
    assert "names[1]" in msg and "'a'" in msg


def test_names_count_mismatch(tmp_path):
    msg = run_bad(tmp_path, lsys([[1, 0], [6, 3]], names=["a"]))
    assert "names" in msg


@pytest.mark.parametrize("text", ['{"polygon": [[0,0],[1,0],[0,1]', "[1, 2, 3]", '"polygon"', "", "{'polygon': []}"])
def test_wrong_json(tmp_path, text):
    run_bad(tmp_path, text)


def test_missing_file(tmp_path):
    missing = tmp_path / "nope.json"
    result = runner.invoke(app, ["build", str(missing), "-o", str(tmp_path / "out.json")])
    assert result.exit_code == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {missing}: ")
    assert list(tmp_path.iterdir()) == []


def test_count_rejects_the_same_bad_polygons(tmp_path):
    run_bad(tmp_path, {"polygon": [[0, 0], [2, 2], [2, 0], [0, 2]]}, command="count", extra=("-k", "1"))


def test_count_accepts_a_polygon_alone(tmp_path):
    path = write(tmp_path, {"polygon": LPOLY})
    result = runner.invoke(app, ["count", str(path), "-k", "1", "--json"])
    assert result.exit_code == 0, result.stderr
    assert json.loads(result.stdout)["states"] == 8


# --- exact numbers ---------------------------------------------------------------------------------
def test_float_is_read_as_its_decimal():
    s = parse_system({"polygon": [[0, 0], [0.1, 0], [0, 0.1]], "robots": [[0.05, 0]]})
    assert {v.x for v in s.vertices} | {v.y for v in s.vertices} == {F(0), F(1, 10)}
    assert s.robots == (Point(F(1, 20), F(0)),)
    # 0.1 + 0.2 != 0.3 in binary, but the decimals 0.3 and "3/10" are one point here
    s = parse_system({"polygon": [[0, 0], [0.3, 0], [0, 1]], "robots": [["3/10", "0"]]})
    assert Point(F(3, 10), F(0)) in s.vertices and s.robots[0] == Point(F(3, 10), F(0))


@pytest.mark.parametrize(
    "raw, value",
    [("0.25", F(1, 4)), ("5/2", F(5, 2)), ("-3/4", F(-3, 4)), ("1e-3", F(1, 1000)), (1e-05, F(1, 100000)),
     (2, F(2)), ("7", F(7)), (" 5 / 2 ", F(5, 2)), ("+.5", F(1, 2)), (-0.0, F(0)), (123456789.125, F(987654313, 8))],
)
def test_number_forms(raw, value):
    s = parse_system({"polygon": [[0, 0], [raw, 10], [20, 0]], "robots": [[1, 0]]})
    assert value in {v.x for v in s.vertices}


def test_float_coordinates_through_the_cli(tmp_path):
    path = write(tmp_path, {"polygon": [[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1]], "robots": [[0.05, 0]]})
    out = tmp_path / "out.json"
    result = runner.invoke(app, ["build", str(path), "-o", str(out)])
    assert result.exit_code == 0, result.stderr
    doc = json.loads(out.read_text())
    # clockwise from the first vertex listed: (0,0), (0,1/10), (1/10,1/10), (1/10,0)
    assert doc["system"]["polygon"] == [["0", "0"], ["0", "1/10"], ["1/10", "1/10"], ["1/10", "0"]]
    assert doc["system"]["robots"] == [["1/20", "0"]]


# --- orientation -----------------------------------------------------------------------------------
CW_L = ((0, 0), (0, 2), (3, 2), (3, 4), (6, 4), (6, 0))


def test_either_orientation_gives_the_same_clockwise_order():
    ccw = parse_system({"polygon": LPOLY, "robots": [[1, 0]]})
    cw = parse_system({"polygon": [list(p) for p in CW_L], "robots": [[1, 0]]})
    expected = tuple(Point(F(x), F(y)) for x, y in CW_L)
    assert ccw.vertices == expected and cw.vertices == expected
    assert signed_area2(ccw.vertices) < 0


def test_p1_is_the_first_vertex_listed():
    rotated = LPOLY[3:] + LPOLY[:3]  # starts at (3,4), counterclockwise
    s = parse_system({"polygon": rotated, "robots": [[1, 0]]})
    assert s.vertices[0] == Point(F(3), F(4))
    # clockwise from (3,4): (6,4), (6,0), (0,0), (0,2), (3,2)
    assert s.vertices == tuple(Point(F(x), F(y)) for x, y in ((3, 4), (6, 4), (6, 0), (0, 0), (0, 2), (3, 2)))


def test_default_names_and_collinear_vertices():
    s = parse_system({"polygon": [[0, 0], [2, 0], [4, 0], [4, 4], [0, 4]], "robots": [[1, 0], [4, 1], [3, 4]]})
    assert s.names == ("r1", "r2", "r3")
    assert len(s.vertices) == 5  # the collinear vertex stays a vertex


def test_system_is_immutable():
    s = parse_system({"polygon": LPOLY, "robots": [[1, 0]]})
    with pytest.raises((AttributeError, TypeError)):
        s.robots = ()  # type: ignore[misc]


def test_errors_are_input_errors_with_the_source():
    with pytest.raises(InputError, match=r"^mine\.json: "):
        parse_system({"polygon": [[0, 0], [1, 0]]}, "mine.json")


def test_load_system_names_the_file(tmp_path):
    path = write(tmp_path, "{")
    with pytest.raises(InputError, match="line 1"):
        load_system(path)


# --- info, exact output ------------------------------------------------------------------------------
def test_info_lshape_exact(tmp_path):
    # r1=(1,0) projects through p3 to (5,4); r2=(6,5/2) projects through p3 to (0,3/2).
    # Clockwise from p1: (0,0) (0,3/2) (0,2) (3,2) (3,4) (5,4) (6,4) (6,5/2) (6,2) (6,0) (3,0) (1,0)
    path = write(tmp_path, lsys([[1, 0], [6, "5/2"]], names=["r1", "r2"]))
    result = runner.invoke(app, ["info", str(path)])
    assert result.exit_code == 0, result.stderr
    assert result.stdout == (
        "vertices: 6\n"
        "reflex vertices: p3\n"
        "one-robot event points |I|: 8\n"
        "robots: r1, r2\n"
        "initial state: p1=p5>p3 r2>p3 p2 p3 p4 r1>p3 p5=p1>p3 r2 p2>p3 p6 p4>p3 r1\n"
        "labels: connectivity, covering, see_r1_r2\n"
    )
    assert result.stderr == ""


def test_info_lshape_hidden_pair(tmp_path):
    # a=(1,2) on p2-p3 and b=(4,4) on p4-p5: segment ab runs through the notch, so no see label.
    # a's window through p3 is along y = 2 (fixed point p2>p3); b=(4,4) projects through p3
    # along direction (-1,-2) to y = 0 at x = 2: the point (2,0) lies between (3,0) and p1.
    path = write(tmp_path, lsys([[1, 2], [4, 4]], names=["a", "b"]))
    result = runner.invoke(app, ["info", str(path)])
    assert result.exit_code == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[4] == "initial state: p1=p5>p3 p2 a p3 p4 b p5=p1>p3 p2>p3 p6 p4>p3 b>p3"
    # Not connected. Covering: a sees all of the convex lower rectangle [0,6]x[0,2] that
    # contains it, b all of the convex [3,6]x[0,4]; their union is P.
    assert lines[5] == "labels: covering"
