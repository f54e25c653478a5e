"""A refined shard task walks only the boxes of its unsure states, near their intervals and (four
robots) one plain sample per class, from its plain shard file's Space, and gives the part the whole
shard's hooked walk gives (old_refined_part.py: the routine before)."""
from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from lts2smv.abstraction.events import compute_events
from lts2smv.abstraction.refined import RefineRecorder
from lts2smv.abstraction.refined4 import hooked_samples
from lts2smv.abstraction.refined_shards import _within, near_unsure, refined_part, run_refined_shard, walked_groups
from lts2smv.abstraction.refined_walks import Hook
from lts2smv.abstraction.shard_files import ShardFileError, add_states, read_shard, shard_name
from lts2smv.abstraction.shards import MANIFEST, ShardJob, plan_shards, run_shard, shard_job
from lts2smv.abstraction.statespace import Walker
from lts2smv.system import load_system
from old_refined_part import old_refined_part
from repo_paths import EXAMPLES, POLYGONS, ROOT
from spread_systems import spread_system


def shard_data(tmp_path, example, n):
    """(events, k, [(intervals, plain shard data)]) of the example cut into n shards."""
    system = load_system(EXAMPLES / example)
    ev = compute_events(system)
    plan = plan_shards(system, ev, n)
    out = []
    for i, intervals in enumerate(plan.shards):
        run_shard(ShardJob(system, plan.build, i, intervals, str(tmp_path / shard_name(i))))
        out.append((intervals, read_shard(tmp_path / shard_name(i), {})[0]))
    return ev, len(system.robots), out


def assert_parts_as_before(ev, k, shards) -> None:
    with_pieces = 0
    for intervals, data in shards:
        old = old_refined_part(ev, k, intervals, data.unsure, len(data.keys), len(data.rows))
        new = refined_part(ev, k, intervals, data)
        assert (new.keys, new.configs, new.n_walk) == (old.keys, old.configs, old.n_walk)
        assert (new.found, new.f_walk, new.triples, new.n_plain) == (old.found, old.f_walk, old.triples, old.n_plain)
        with_pieces += len(old.found) > 0
    assert with_pieces >= 2


def test_lemma1_three_robots(tmp_path):
    assert_parts_as_before(*shard_data(tmp_path, "lemma1_counterexample.json", 4))


def test_twisted_star_four_robots(tmp_path):
    assert_parts_as_before(*shard_data(tmp_path, "twisted_star4.json", 4))


def test_moves_or_states_missing_from_the_shard_file_are_refused(tmp_path):
    ev, k, shards = shard_data(tmp_path, "lemma1_counterexample.json", 2)
    intervals, data = next((iv, d) for iv, d in shards if len(d.unsure))
    x = int(data.unsure[0])
    lost = np.flatnonzero(data.rows[:, 0] == x)[:1]  # a move of a split state: its box is walked
    with pytest.raises(ShardFileError, match="moves the plain walks missed"):
        refined_part(ev, k, intervals, replace(data, rows=np.delete(data.rows, lost, axis=0)))
    box = data.keys[x, 1:k]
    last = int(np.flatnonzero((data.keys[:, 1:k] == box).all(axis=1))[-1])  # the box's last state, dropped
    keep = (data.rows[:, [0, 2]] < last).all(axis=1)
    short = replace(data, keys=data.keys[:last], witness=data.witness[:last], rows=data.rows[keep],
                    unsure=data.unsure[data.unsure < last])
    assert x < last
    with pytest.raises(ShardFileError, match="plain states"):
        refined_part(ev, k, intervals, short)



def test_within_is_membership_of_every_row():
    """``_within`` against a set of rows written out by hand: repeats and any order are fine, one row
    of another state, action or destination is not, nor any row when none is known."""
    known = np.array([[2, 3, 0], [0, 0, 1], [0, 1, 2]])
    assert _within(known[[2, 0, 2, 1]], known, 3)
    assert _within(np.zeros((0, 3), np.int64), known, 3)
    for row in ([0, 0, 2], [0, 2, 2], [1, 0, 1], [2, 3, 2], [2, 4, 0]):
        assert not _within(np.array([[0, 1, 2], row]), known, 3), row
    assert not _within(known[:1], known[:0], 3)
    assert _within(known[:0], known[:0], 3)


def left_out_add_nothing(ev, k, intervals, data) -> int:
    """Walk every plain sample of the shard's hooked walks in order; each one ``hooked_samples`` leaves
    out must add no refined state and no row. The number left out."""
    walker = Walker(ev, k)
    add_states(walker.space, data, "shard")
    rec = RefineRecorder(ev, k, walker.space)
    rec.candidates = frozenset(data.unsure.tolist())
    walker.recorder = Hook(rec)
    near = near_unsure(data.keys[data.unsure, :k], len(ev.intervals))
    groups = walked_groups(rec, data, near, k)
    left_out = 0
    for b in intervals:
        samples = list(walker.samples_of_others(b, within=near))
        kept = {id(s) for s in hooked_samples(walker, groups, samples)}
        for sample in samples:
            before = len(rec.keys), len(rec.found)
            walker.walk(0, dict(zip(range(1, k), sample)), within=near[tuple(c for c, _ in sample)])
            if id(sample) not in kept:
                left_out += 1
                assert (len(rec.keys), len(rec.found)) == before, sample
    return left_out


@pytest.mark.slow
def test_hooked_walks_left_out_in_d_with_four_robots_would_record_nothing_new(tmp_path):
    """Polygon (d) with four robots, robot 1 in interval 17 (events do not depend on where the robots
    start): over a tenth of its 8,579 hooked walks are left out, and none of them would add anything.
    Without the roots placed against the quiet intervals' middles two of them would."""
    system, ev = spread_system(json.loads((POLYGONS / "fig1d.json").read_text())["polygon"], 4)
    path = tmp_path / shard_name(0)
    run_shard(ShardJob(system, "test", 0, (17,), str(path)))
    data = read_shard(path, {})[0]
    assert left_out_add_nothing(ev, 4, (17,), data) > 700


def test_the_refined_part_benchmark_recomputes_each_shard_on_its_own_intervals(tmp_path):
    """benchmarks/refined_part.py gives each shard the intervals of the folder's manifest: with four
    shards of the twisted star, a shard holds three or four intervals, and every recomputed part must
    equal the refined file the shard task wrote (given one interval, three of the four did not)."""
    system = load_system(EXAMPLES / "twisted_star4.json")
    plan = plan_shards(system, compute_events(system), 4)
    assert all(len(s) > 1 for s in plan.shards)
    (tmp_path / MANIFEST).write_text(json.dumps(plan.manifest(system)), encoding="utf-8")
    for i in range(len(plan.shards)):
        job = shard_job(system, plan, tmp_path, i)
        run_shard(job)
        run_refined_shard(job)
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "refined_part.py"), str(EXAMPLES / "twisted_star4.json"),
                          str(tmp_path), "0,1,2,3"], capture_output=True, text=True, check=True).stdout
    lines = [json.loads(line) for line in out.splitlines()]
    assert [line["shard"] for line in lines] == [0, 1, 2, 3]
    assert all(line["same_as_file"] for line in lines), lines
    assert sum(line["refined"] for line in lines) > 0
