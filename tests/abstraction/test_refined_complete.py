"""Completeness of refined transitions: the walks from the refined arrangement's cells find real
transitions that the plain cells alone miss (docs/refinement.md, "Complete refined transitions")."""
from __future__ import annotations

import pytest

from lts2smv.abstraction.build import initial_configuration
from lts2smv.abstraction.events import compute_events
from lts2smv.abstraction.refined_build import build_refined
from lts2smv.system import load_system, parse_system
from lts2smv.validating import certificates as vc
from lts2smv.validating.context import Context

from refined_brute import brute_rows, job_of, lts_rows, random_configurations
from repo_paths import EXAMPLES

# A cross-shaped 12-gon with four reflex vertices; three robots (found by a scan over small systems).
CROSS = {"polygon": [[0, 0], [8, 0], [8, 2], [5, 2], [5, 6], [8, 6], [8, 8], [0, 8], [0, 6], [3, 6], [3, 2], [0, 2]],
         "robots": [["8", "2/7"], ["8", "44/7"], ["48/7", "0"]]}


def _both(system):
    ev = compute_events(system)
    intervals, params = initial_configuration(system, ev, True)
    config0 = tuple(zip(intervals, params))
    return (build_refined(system, ev, "free", config0, certify=True, complete=False),
            build_refined(system, ev, "free", config0, certify=True, complete=True))


@pytest.mark.slow
@pytest.mark.parametrize("system", [load_system(EXAMPLES / "lemma1_counterexample.json"), parse_system(CROSS, "cross")],
                         ids=["lemma1", "cross"])
def test_transitions_only_in_refined_cells_are_found_and_real(system):
    before, after = _both(system)
    old, new = lts_rows(before), lts_rows(after)
    assert old <= new  # the extra walks only add
    extra = new - old
    assert extra  # before this change, these refined transitions were missing
    # Each added transition is real: its certificate replays with validate's independent geometry,
    job = vc._Job(ctx=Context.of(after), rows=[tuple(map(int, r)) for r in after.transitions], certificates=after.certificates,
                  actions=after.actions, sequences=[tuple(q) for q in after.sequences])
    seqs = job.sequences
    added = [i for i, (s, a, d) in enumerate(job.rows) if (seqs[s], after.actions[a], seqs[d]) in extra]
    assert len(added) == len(extra)
    for i in added:
        assert vc.check_one(job, i) is None, job.rows[i]
    # and exact motion from its certificate's configuration finds it (brute force, no builder logic).
    configs = [[job.ctx.geo.spot_of(vc._locate(job, p)[0]) for p in after.certificates[i][0]] for i in added]
    found = brute_rows(job_of(after), configs, [(after.actions[job.rows[i][1]],) for i in added])
    assert {(seqs[job.rows[i][0]], after.actions[job.rows[i][1]], seqs[job.rows[i][2]]) for i in added} <= found
    # and random configurations agree with the completed LTS.
    assert brute_rows(job_of(after), random_configurations(job_of(after), 200, 1)) <= new
