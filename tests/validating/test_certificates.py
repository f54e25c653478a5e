"""Transition certificates: built by ``build --witnesses``, replayed by ``validate --certificates``.

The replay uses validate's independent geometry; every kind of tampering must be caught.
"""
from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from typer.testing import CliRunner

from lts2smv.abstraction.build import build_lts
from lts2smv.cli import app
from lts2smv.lts import read_lts
from lts2smv.lts_writers import write_json, write_npz
from lts2smv.system import load_system, parse_system
from lts2smv.validating.certificates import check_certificates

from repo_paths import EXAMPLES

LSHAPE3 = {"polygon": [[0, 0], [6, 0], [6, 4], [3, 4], [3, 2], [0, 2]], "robots": [[1, 0], [6, "5/2"], ["9/2", 4]]}


@pytest.fixture(scope="module")
def lshape():
    return build_lts(load_system(EXAMPLES / "lshape.json"), certify=True)


@pytest.fixture(scope="module")
def lshape3():
    return build_lts(parse_system(LSHAPE3, "lshape3"), certify=True)


def tampered(lts, rows=None, certificates=None):
    """The same LTS with other transition rows and/or certificates (aligned with the rows)."""
    return dataclasses.replace(
        lts,
        transitions=lts.transitions if rows is None else np.array(rows),
        certificates=lts.certificates if certificates is None else tuple(certificates),
    )


def report_of(lts):
    return check_certificates(lts, workers=1)


def test_every_transition_is_certified_and_confirmed(lshape, lshape3):
    for lts in (lshape, lshape3):
        assert lts.certificates is not None and len(lts.certificates) == len(lts.transitions) > 0
        report = report_of(lts)
        assert report.violations == 0
        assert report.confirmed == report.transitions == len(lts.transitions)


def test_certificate_configuration_is_the_source_state_and_only_the_actor_differs(lshape3):
    """Between the two certificates of one link (cw one way, ccw back) only the acting robot moves."""
    index = {tuple(r): i for i, r in enumerate(lshape3.transitions.tolist())}
    checked = 0
    for i, (s, a, d) in enumerate(lshape3.transitions.tolist()[:400]):
        back = index.get((d, a ^ 1, s))
        assert back is not None  # every move can be undone by the opposite move
        robot = a // 2
        mine, theirs = lshape3.certificates[i], lshape3.certificates[back]
        assert mine[1] == theirs[1]  # the same crossing point
        assert [p for r, p in enumerate(mine[0]) if r != robot] == [p for r, p in enumerate(theirs[0]) if r != robot]
        checked += 1
    assert checked == 400


def _first_with(lts, pred):
    for i, row in enumerate(lts.transitions.tolist()):
        if pred(i, row):
            return i, row
    raise AssertionError("no such transition")


def test_moved_robot_is_caught(lshape):
    # Put the idle robot of one certificate where it stands in another state's witness.
    rows = lshape.transitions.tolist()
    certs = list(lshape.certificates)
    i, (s, a, d) = _first_with(lshape, lambda i, r: r[1] // 2 == 0)
    other = next(w for t, w in enumerate(lshape.witnesses) if w[1] != certs[i][0][1] and lshape.sequences[t] != lshape.sequences[s])
    certs[i] = ((certs[i][0][0], other[1]), certs[i][1])
    report = report_of(tampered(lshape, rows, certs))
    assert report.counts["bad_start"] >= 1 and report.confirmed == report.transitions - 1


def test_wrong_target_is_caught(lshape):
    rows = lshape.transitions.tolist()
    existing = {tuple(r) for r in rows}
    i, (s, a, d) = _first_with(lshape, lambda i, r: True)
    new_d = next(t for t in range(lshape.num_states) if t != d and (s, a, t) not in existing)
    rows[i] = [s, a, new_d]
    report = report_of(tampered(lshape, rows))
    assert report.counts["wrong_target"] == 1 and report.violations == 1


def test_wrong_action_is_caught(lshape3):
    rows = lshape3.transitions.tolist()
    existing = {tuple(r) for r in rows}
    caught = 0
    for new_act in range(6):
        i, (s, a, d) = _first_with(lshape3, lambda i, r: r[1] != new_act and (r[0], new_act, r[2]) not in existing)
        bad = list(rows)
        bad[i] = [s, new_act, d]
        report = report_of(tampered(lshape3, bad))
        assert report.violations == 1, (new_act, report.counts)
        caught += 1
    assert caught == 6


def test_crossing_beyond_the_first_change_is_caught(lshape):
    # Claim that from the start the robot reaches the target only at the crossing of the
    # *next* move in the same direction: it changes state before that.
    rows = lshape.transitions.tolist()
    index = {(r[0], r[1]): i for i, r in enumerate(rows)}
    certs = list(lshape.certificates)
    for i, (s, a, d) in enumerate(rows):
        j = index.get((d, a))
        if j is not None and certs[j][1] != certs[i][1]:
            break
    certs[i] = (certs[i][0], certs[j][1])
    report = report_of(tampered(lshape, rows, certs))
    assert report.violations == 1 and report.counts["left_early"] + report.counts["wrong_target"] == 1


def test_missing_certificate_is_reported(lshape):
    certs = list(lshape.certificates)
    certs[3] = None
    report = report_of(tampered(lshape, None, certs))
    assert report.counts["missing_certificate"] == 1 and report.violations == 1


def test_files_round_trip_and_plain_builds_are_unchanged(lshape, tmp_path):
    plain = build_lts(load_system(EXAMPLES / "lshape.json"))
    assert plain.certificates is None
    write_json(plain, tmp_path / "plain.json")
    assert "certificates" not in json.loads((tmp_path / "plain.json").read_text())
    for suffix, writer in ((".json", write_json), (".npz", write_npz)):
        path = tmp_path / f"cert{suffix}"
        writer(lshape, path)
        back = read_lts(path)
        assert back.certificates == lshape.certificates
        assert np.array_equal(back.transitions, plain.transitions)


def test_cli_exit_codes(lshape, tmp_path):
    runner = CliRunner()
    good = tmp_path / "good.json"
    write_json(lshape, good)
    result = runner.invoke(app, ["validate", "--certificates", str(good), "-j", "1"])
    assert result.exit_code == 0, result.output
    assert f"{len(lshape.transitions)} of {len(lshape.transitions)} transitions confirmed" in result.output

    certs = list(lshape.certificates)
    certs[0], certs[1] = certs[1], certs[0]
    bad = tmp_path / "bad.json"
    write_json(tampered(lshape, None, certs), bad)
    result = runner.invoke(app, ["validate", "--certificates", str(bad), "-j", "1"])
    assert result.exit_code == 1

    plain = tmp_path / "plain.json"
    write_json(build_lts(load_system(EXAMPLES / "lshape.json")), plain)
    result = runner.invoke(app, ["validate", "--certificates", str(plain)])
    assert result.exit_code == 2 and "build --witnesses" in result.output

    broken = json.loads(good.read_text())
    broken["certificates"] = broken["certificates"][:-1]
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(broken))
    result = runner.invoke(app, ["validate", "--certificates", str(path)])
    assert result.exit_code == 2 and "certificates" in result.output and "Traceback" not in result.output


def test_build_cli_witnesses_flag(tmp_path):
    out = tmp_path / "l.json"
    result = CliRunner().invoke(app, ["build", str(EXAMPLES / "lshape.json"), "-o", str(out), "--witnesses"])
    assert result.exit_code == 0, result.output
    assert read_lts(out).certificates is not None


def test_loop_observation_equals_the_full_observation(lshape3):
    """A loop's fast observation (the others' tokens kept, the mover's merged in) is validate's own."""
    import random

    from gmpy2 import mpq

    from lts2smv.validating.context import Context, random_spot, spot_at
    from lts2smv.validating.geometry import NonGeneric
    from lts2smv.validating.loop import Loop, Statics

    ctx = Context.of(lshape3)
    statics = Statics(ctx)
    rng = random.Random(7)
    compared = nongeneric = 0
    for _ in range(40):
        spots = [random_spot(rng, ctx) for _ in range(3)]
        robot = rng.randrange(3)
        loop = Loop(statics, spots, [ctx.geo.point(s) for s in spots], robot)
        # candidates themselves (where non-generic positions lie) and random positions
        us = [c for c in loop.cuts[::3]] + [mpq(rng.randrange(ctx.geo.n * 1000), 1000) for _ in range(5)]
        for u in us:
            moved = list(spots)
            moved[robot] = spot_at(u, ctx.geo.n)
            try:
                want = ctx.observe(moved, full=False).sequence
            except NonGeneric:
                want = None
                nongeneric += 1
            assert loop.observe(u) == want
            compared += 1
    assert compared > 200 and nongeneric > 0


def test_pieces_between_start_and_crossing_by_hand():
    """The pieces a mover passes, both directions, from inside a piece or from a candidate, with wrap-around."""
    from bisect import bisect_right
    from fractions import Fraction as F

    from lts2smv.validating.certificates import _pieces

    class Cuts:  # the part of a Loop that _pieces reads: candidates 0, 1, 2, 3 on a boundary of length 4
        n, cuts = 4, [F(0), F(1), F(2), F(3)]

        def index(self, u):
            i = bisect_right(self.cuts, u) - 1
            return i, self.cuts[i] == u

    loop = Cuts()
    assert _pieces(loop, F(1, 2), 1, F(3, 2)) == ([0, 1], 2)  # cw to the candidate 2
    assert _pieces(loop, F(1, 2), 1, F(2)) == ([0, 1, 2], 2)  # cw to inside piece 2
    assert _pieces(loop, F(5, 2), -1, F(3, 2)) == ([2, 1], 0)  # ccw to the candidate 1
    assert _pieces(loop, F(2), -1, F(1)) == ([1], 0)  # ccw from a candidate
    assert _pieces(loop, F(2), 1, F(1)) == ([2], 3)  # cw from a candidate
    assert _pieces(loop, F(7, 2), 1, F(1)) == ([3, 4], 0)  # cw across p1 (piece 4 is piece 0)
    assert _pieces(loop, F(1, 2), -1, F(1)) == ([0, -1], 3)  # ccw across p1
    pieces, target = _pieces(loop, F(1, 2), 1, F(39, 10))  # all the way round into piece 0 again
    assert [p % 4 for p in pieces] == [0, 1, 2, 3] and target == 0
