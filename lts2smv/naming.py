"""The one definition of the names derived from robot names: actions, propositions, observables."""
from __future__ import annotations

from typing import Sequence


def propositions(names: Sequence[str]) -> tuple[str, ...]:
    k = len(names)
    see = [f"see_{names[i]}_{names[j]}" for i in range(k) for j in range(i + 1, k)]
    return ("connectivity", "covering", *see, "deadlock")


def actions(names: Sequence[str]) -> tuple[str, ...]:
    return tuple(f"{r}_{d}" for r in names for d in ("cw", "ccw"))


def derived_names(names: Sequence[str]) -> list[str]:
    """Every identifier a model declares for these robots (exporters add edge_r and interval_r)."""
    return [*actions(names), *propositions(names), *(f"edge_{r}" for r in names), *(f"interval_{r}" for r in names)]
