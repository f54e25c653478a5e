"""From (robot system or free LTS file, algorithm file) to the product, through the free-LTS cache."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from lts2smv.errors import InputError
from lts2smv.lts import LTS, read_lts
from lts2smv.algorithms.cache import free_table
from lts2smv.algorithms.model import GLOBAL_OBS, atoms
from lts2smv.algorithms.observations import ObservationTable
from lts2smv.algorithms.parser import load_algorithm
from lts2smv.algorithms.product import Product, build_product
from lts2smv.algorithms.skeleton import product_lts


@dataclass(frozen=True, slots=True)
class Loaded:
    """The product MDP and its skeleton LTS (what NuSMV and the qualitative exports see)."""

    product: Product
    lts: LTS


def global_atoms(algorithm) -> list[str]:
    """Global observations used by a per-robot controller (shown to the user: not local)."""
    if algorithm.kind == "central":
        return []
    out = []
    for _, ctrl in algorithm.controllers:
        for rules in ctrl.rules:
            for rule in rules:
                for a in atoms(rule.guard):
                    if a.what in GLOBAL_OBS:
                        text = a.arg if a.what == "label" else "at \"…\""
                        if text not in out:
                            out.append(text)
    return out


def free_observations(source: Path, *, nudge: bool = False, cache_dir: Path | None = None, use_cache: bool = True,
                      warn: Callable[[str], None] | None = None,
                      free: Callable[[], LTS] | None = None) -> ObservationTable:
    """The free LTS of a robot-system file (cached), or of an LTS file built with policy free.

    ``free`` builds a robot system's free LTS when the cache lacks it (default: ``build_lts`` in this
    process; ``build --shards`` passes the sharded build, whose LTS is the same byte for byte)."""
    from lts2smv.abstraction.build import build_lts
    from lts2smv.abstraction.events import compute_events
    from lts2smv.system import parse_system, read_json

    source = Path(source)
    if source.suffix == ".npz":
        lts = read_lts(source)
    else:
        head = read_json(source)
        if isinstance(head, dict) and "schema" in head:
            lts = read_lts(source)
        else:
            system = parse_system(head, str(source))

            def build() -> LTS:
                return build_lts(system, policy="free", nudge=nudge, warn=warn, events=compute_events(system))

            return free_table(system, free or build, cache_dir, use_cache, nudge, warn)
    if lts.policy != "free":
        raise InputError(f"{source}: an algorithm runs on the free LTS, but this LTS was built with policy {lts.policy!r}; "
                         f"pass the robot system file or an LTS built with --policy free")
    return ObservationTable(lts)


def load_product(source: Path, algorithm: Path, *, nudge: bool = False, cache_dir: Path | None = None,
                 use_cache: bool = True, warn: Callable[[str], None] | None = None,
                 free: Callable[[], LTS] | None = None) -> Loaded:
    """Parse the algorithm first (cheap, catches mistakes early), then build the product.

    ``algorithm`` is a file, or ``package.module:Class`` for a Python plugin (arbitrary code);
    ``free``: as for ``free_observations``.
    """
    text = str(algorithm)
    if not Path(text).exists() and ":" in text and "/" not in text:
        from lts2smv.algorithms.plugin import plugin_algorithm

        table = free_observations(source, nudge=nudge, cache_dir=cache_dir, use_cache=use_cache, warn=warn, free=free)
        alg, tables = plugin_algorithm(text, table)
        product = build_product(table.lts, alg, table, warn, rule_tables=tables)
        return Loaded(product, product_lts(product))
    alg = load_algorithm(algorithm)
    uses = global_atoms(alg)
    if uses and warn:
        warn(f"{algorithm}: uses global observations: {', '.join(uses)}")
    table = free_observations(source, nudge=nudge, cache_dir=cache_dir, use_cache=use_cache, warn=warn, free=free)
    product = build_product(table.lts, alg, table, warn)
    return Loaded(product, product_lts(product))
