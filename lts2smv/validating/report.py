"""The report of ``lts2smv validate`` and the witness system files of its violations."""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

from lts2smv.errors import InputError
from lts2smv.lts import LTS
from lts2smv.validating.context import KINDS


@dataclass
class Report:
    samples: int
    steps: int
    events: int
    nongeneric: int
    num_states: int
    states_hit: int
    counts: dict[str, int]
    witnesses: dict[str, list[dict]]
    checked: list[str]
    transitions_checked: bool
    seconds: float
    workers: int

    @property
    def violations(self) -> int:
        return sum(self.counts.values())

    def to_dict(self) -> dict:
        return {
            "samples": self.samples,  # random configurations and checked state witnesses
            "steps": self.steps,
            "events": self.events,
            "nongeneric_draws": self.nongeneric,
            "num_states": self.num_states,
            "states_hit": self.states_hit,
            "states_hit_fraction": self.states_hit / self.num_states if self.num_states else 0.0,
            "checked_propositions": self.checked,
            "transitions_checked": self.transitions_checked,
            "violations": self.violations,
            "violations_by_kind": self.counts,
            "witnesses": {k: [{x: v for x, v in rec.items() if x != "key"} for rec in recs] for k, recs in self.witnesses.items() if recs},
            "seconds": round(self.seconds, 3),
            "workers": self.workers,
        }


def witness_systems(lts: LTS, report: Report) -> Iterable[tuple[str, dict]]:
    """(file stem, system document) for every kept witness; loadable by ``lts2smv info``."""
    polygon = [list(p) for p in lts.polygon]
    names = list(lts.names)
    number = 0
    for kind in KINDS:
        for rec in report.witnesses[kind]:
            number += 1
            stem = f"violation-{number:03d}-{kind}"
            if "before" in rec:
                yield stem + "-before", {"polygon": polygon, "robots": rec["before"]["robots"], "names": names}
                yield stem + "-after", {"polygon": polygon, "robots": rec["after"]["robots"], "names": names}
            else:
                yield stem, {"polygon": polygon, "robots": rec["robots"], "names": names}


def write_witnesses(lts: LTS, report: Report, folder: Path) -> list[Path]:
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        written = []
        for stem, doc in witness_systems(lts, report):
            path = folder / f"{stem}.json"
            path.write_text(json.dumps(doc, indent=1) + "\n")
            written.append(path)
    except OSError as err:
        raise InputError(f"{folder}: cannot write witness files ({err.strerror}); choose another --witness-dir") from err
    return written
