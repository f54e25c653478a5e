"""NPZ layout 2 (sequences and witnesses as id tables): the same LTS as the JSON and schema-1 files.

For several systems (free, one-direction policy, with certificates, an algorithm's product) the
LTS read from the new file equals the one read from the JSON file (whose writer is unchanged)
and from a schema-1 ``.npz`` (written the plain way, ``old_npz``), and every export of them is
byte-identical. The file is deterministic, rewriting a read file gives its bytes, and every
kind of damage to the new members is one error line.
"""
from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest
from typer.testing import CliRunner

from lts2smv.abstraction.build import build_lts
from lts2smv.cli import app
from lts2smv.errors import InputError
from lts2smv.exporting.formats import export
from lts2smv.lts import LTS, read_lts
from lts2smv.lts_writers import write_json, write_npz
from lts2smv.properties import parse_property
from old_npz import write_old_npz
from repo_paths import EXAMPLES, POLYGONS
from spread_systems import spread_system
from test_reliability import assert_one_error

LSHAPE = json.loads((EXAMPLES / "lshape.json").read_text())["polygon"]
FIG1B = json.loads((POLYGONS / "fig1b.json").read_text())["polygon"]


def same_lts(a: LTS, b: LTS) -> None:
    for field in ("polygon", "robots", "names", "policy", "actions", "propositions", "initial", "certificates"):
        assert getattr(a, field) == getattr(b, field), field
    for field in ("labels", "robot_edges", "robot_intervals", "transitions"):
        x, y = getattr(a, field), getattr(b, field)
        assert x.dtype == y.dtype and np.array_equal(x, y), field
    assert list(a.sequences) == list(b.sequences) and list(a.witnesses) == list(b.witnesses)
    n = a.num_states
    for s in {0, 1, n // 2, n - 1}:
        assert a.sequences.json(s) == json.dumps(list(b.sequences[s]), separators=(",", ":"))
        assert a.witnesses.json(s) == json.dumps([list(p) for p in b.witnesses[s]], separators=(",", ":"))


def exports(lts: LTS, folder) -> dict[str, bytes]:
    folder.mkdir()
    props = [parse_property("G connectivity", "ltl", lts.propositions)]
    out = {}
    for fmt in ("nusmv", "prism", "prism-lang", "aut"):
        for path in export(lts, fmt, folder / f"m.{fmt}", props):
            out[path.name] = path.read_bytes()
    write_json(lts, folder / "m.lts.json")
    out["json"] = (folder / "m.lts.json").read_bytes()
    return out


@pytest.fixture(scope="module", params=[(LSHAPE, 2, "free", False), (LSHAPE, 3, "free", False), (FIG1B, 2, "cw", False),
                                        (LSHAPE, 2, "free", True)], ids=["lshape2", "lshape3", "fig1b2cw", "certified"])
def built(request):
    polygon, k, policy, certify = request.param
    system, ev = spread_system(polygon, k)
    return build_lts(system, policy=policy, nudge=True, events=ev, certify=certify)


def test_new_old_and_json_files_hold_the_same_lts(tmp_path, built):
    new, old, js = tmp_path / "n.lts.npz", tmp_path / "o.lts.npz", tmp_path / "j.lts.json"
    write_npz(built, new)
    write_old_npz(built, old)
    write_json(built, js)
    with np.load(new) as data:
        assert json.loads(data["header"].tobytes())["schema"] == "lts2smv-lts/2"
        assert data["transitions"].dtype == np.int32 and data["sequence_ids"].dtype == np.int32
    a, b, c = read_lts(new), read_lts(old), read_lts(js)
    same_lts(a, c)
    same_lts(b, c)
    assert list(a.sequences) == list(built.sequences) and list(a.witnesses) == list(built.witnesses)
    assert exports(a, tmp_path / "a") == exports(b, tmp_path / "b") == exports(c, tmp_path / "c")


def test_the_file_is_deterministic_and_rewritten_as_it_is(tmp_path, built):
    write_npz(built, tmp_path / "a.lts.npz")
    write_npz(built, tmp_path / "b.lts.npz")
    write_npz(read_lts(tmp_path / "a.lts.npz"), tmp_path / "c.lts.npz")
    first = (tmp_path / "a.lts.npz").read_bytes()
    assert (tmp_path / "b.lts.npz").read_bytes() == first and (tmp_path / "c.lts.npz").read_bytes() == first


def test_an_lts_of_plain_tuples_writes_the_same_lts(tmp_path, built):
    plain = LTS(polygon=built.polygon, robots=built.robots, names=built.names, policy=built.policy, actions=built.actions,
                propositions=built.propositions, sequences=tuple(built.sequences), labels=built.labels,
                robot_edges=built.robot_edges, robot_intervals=built.robot_intervals, witnesses=tuple(built.witnesses),
                initial=built.initial, transitions=built.transitions, certificates=built.certificates)
    write_npz(plain, tmp_path / "p.lts.npz")
    write_json(built, tmp_path / "j.lts.json")
    same_lts(read_lts(tmp_path / "p.lts.npz"), read_lts(tmp_path / "j.lts.json"))


def test_a_product_lts_reads_the_same(tmp_path):
    runner = CliRunner()
    algorithm = EXAMPLES / "algorithms" / "bounce.toml"
    for out in ("p.lts.npz", "p.lts.json"):
        res = runner.invoke(app, ["build", str(EXAMPLES / "lshape.json"), "--algorithm", str(algorithm), "-o", str(tmp_path / out)])
        assert res.exit_code == 0, res.stderr
    a, b = read_lts(tmp_path / "p.lts.npz"), read_lts(tmp_path / "p.lts.json")
    same_lts(a, b)
    assert exports(a, tmp_path / "a") == exports(b, tmp_path / "b")


def rewrite(src, dst, change) -> None:
    """Copy a layout-2 file with its members changed by ``change(arrays)`` (in place)."""
    with np.load(src) as z:
        arrays = {name: z[name].copy() for name in z.files}
    change(arrays)
    np.savez_compressed(dst, **arrays)


def _header(edit):
    def change(arrays):
        head = json.loads(arrays["header"].tobytes())
        edit(head)
        arrays["header"] = np.frombuffer(json.dumps(head).encode(), np.uint8)
    return change


def _set(name, value):
    def change(arrays):
        arrays[name] = value(arrays[name])
    return change


def _poke(name, index, value):
    def change(arrays):
        arrays[name][index] = value(arrays[name])
    return change


@pytest.mark.parametrize("change, needle", [
    (_poke("sequence_ids", 3, lambda a: 10**6), "is not a piece id"),
    (_poke("sequence_ids", 0, lambda a: -1), "sequence_ids[0] is not a piece id"),
    (_poke("sequence_offsets", 5, lambda a: a[7]), "sequence_offsets decrease at state 5"),
    (_poke("sequence_offsets", -1, lambda a: a[-1] - 1), "sequence_offsets must run from 0"),
    (_set("sequence_ids", lambda a: a.astype(np.int64)), "must be int32"),
    (_set("sequence_ids", lambda a: a.astype(float)), "sequence_ids must be a 1-d integer array"),
    (_set("witness_ids", lambda a: a[:-1]), "witness_ids must give 2 point ids"),
    (_set("witness_ids", lambda a: a.reshape(-1)), "witness_ids must be a 2-d integer array"),
    (_poke("witness_ids", (4, 1), lambda a: 10**6), "states[4].witness must list 2 points"),
    (_poke("witness_ids", (4, 1), lambda a: -1), "states[4].witness must list 2 points"),
    (lambda arrays: arrays.pop("witness_ids"), "the array 'witness_ids' is missing"),
    (lambda arrays: arrays.pop("sequence_offsets"), "the array 'sequence_offsets' is missing"),
    (lambda arrays: arrays.pop("sequence_ids"), "the array 'sequence_ids' is missing"),
    (lambda arrays: arrays.pop("transitions"), "the array 'transitions' is missing"),
    (lambda arrays: _header(lambda h: h["sequence_pieces"].__setitem__(int(arrays["sequence_ids"][0]), '[1'))(arrays),
     "states[0].sequence must be a list of strings"),
    (lambda arrays: _header(lambda h: h["sequence_pieces"].__setitem__(int(arrays["sequence_ids"][0]), '["p\\u0031"'))(arrays),
     "states[0].sequence must be a list of strings"),
    (_header(lambda h: h["sequence_pieces"].__setitem__(1, 7)), "sequence_pieces must be a list of strings"),
    (_header(lambda h: h["witness_points"].__setitem__(0, ["1"])), "witness_points must be a list of [x, y]"),
    (_header(lambda h: h.__setitem__("num_states", 3)), "num_states and num_transitions"),
    (_header(lambda h: h.__setitem__("schema", "lts2smv-lts/1")), "expected 'lts2smv-lts/2'"),
])
def test_a_damaged_file_is_one_error(tmp_path, change, needle):
    system, ev = spread_system(LSHAPE, 2)
    good, bad = tmp_path / "g.lts.npz", tmp_path / "bad.lts.npz"
    write_npz(build_lts(system, nudge=True, events=ev), good)
    rewrite(good, bad, change)
    with pytest.raises(InputError, match="not a readable lts2smv LTS file") as err:
        read_lts(bad)
    assert needle in str(err.value), str(err.value)
    res = CliRunner().invoke(app, ["export", str(bad), "-f", "aut", "-o", str(tmp_path / "o.aut")])
    assert_one_error(res, "bad.lts.npz", needle)
    assert not (tmp_path / "o.aut").exists()


def test_a_piece_that_splits_into_a_non_string_is_found(tmp_path):
    """A state's pieces each read fine but join to something else than a list of strings."""
    system, ev = spread_system(LSHAPE, 2)
    good, bad = tmp_path / "g.lts.npz", tmp_path / "bad.lts.npz"
    write_npz(build_lts(system, nudge=True, events=ev), good)
    with np.load(good) as z:
        ends = z["sequence_offsets"][1:]
        last = int(z["sequence_ids"][ends[2] - 1])  # the closing piece of state 2

    def change(arrays):
        arrays["sequence_ids"][ends[2] - 1] = arrays["sequence_ids"][0]  # state 2 opens again instead of closing
    rewrite(good, bad, change)
    assert last != 0
    with pytest.raises(InputError, match=r"states\[2\].sequence must be a list of strings"):
        read_lts(bad)


def test_members_are_deflated(tmp_path):
    system, ev = spread_system(LSHAPE, 3)
    write_npz(build_lts(system, nudge=True, events=ev), tmp_path / "a.lts.npz")
    with zipfile.ZipFile(tmp_path / "a.lts.npz") as zf:
        infos = zf.infolist()
    assert [i.filename for i in infos] == ["header.npy", "labels.npy", "robot_edges.npy", "robot_intervals.npy", "transitions.npy",
                                           "sequence_ids.npy", "sequence_offsets.npy", "witness_ids.npy"]
    assert all(i.compress_type == zipfile.ZIP_DEFLATED and i.compress_size < i.file_size for i in infos)


def test_storm_answers_the_same_on_both_layouts(tmp_path):
    from checker_tools import need_storm
    from lts2smv.checking.checkers import check

    need_storm()
    system, ev = spread_system(LSHAPE, 3)
    lts = build_lts(system, nudge=True, events=ev)
    write_npz(lts, tmp_path / "n.lts.npz")
    write_old_npz(lts, tmp_path / "o.lts.npz")
    write_json(lts, tmp_path / "j.lts.json")
    answers = []
    for name in ("n.lts.npz", "o.lts.npz", "j.lts.json"):
        read = read_lts(tmp_path / name)
        props = [parse_property(p, "ltl", read.propositions) for p in ("G connectivity", "F covering")]
        answers.append([(r.holds, r.backend) for r in check(read, props, backends=["storm"])])
    assert answers[0] == answers[1] == answers[2] and len(answers[0]) == 2


@pytest.mark.slow
def test_a_bigger_system_reads_the_same_from_every_file(tmp_path):
    """fig1b with three robots, one-direction policy (about 45 s): the larger piece tables and shared gaps."""
    system, ev = spread_system(FIG1B, 3)
    test_new_old_and_json_files_hold_the_same_lts(tmp_path, build_lts(system, policy="cw", nudge=True, events=ev))
