"""PRISM-style quantitative queries on the product MDP, checked with Storm.

``Pmax=? [F covering]``, ``Pmin=? [G connectivity]``, ``P>=0.9 [F<=20 covering]``,
``Pmin=? [connectivity U covering]``, ``R{"moves"}min=? [F covering]``. State formulas inside are
propositional formulas over the product's propositions, in the property syntax of docs/models.md.
"""
from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass
from fractions import Fraction
from typing import Callable

import numpy as np

from lts2smv.errors import CheckerError, PropertyError
from lts2smv.exporting.common import names_for
from lts2smv.exporting.storm import storm_labeling
from lts2smv.exporting.formulas import prism_syntax
from lts2smv.lts import LTS
from lts2smv.properties import parse_property
from lts2smv.algorithms.mdp import rows
from lts2smv.algorithms.product import Product
from lts2smv.algorithms.skeleton import product_lts

_HEAD = re.compile(r'^\s*(?P<op>P|R\s*\{\s*"(?P<reward>[A-Za-z_]+)"\s*\})\s*(?P<opt>min|max)?\s*'
                   r'(?:(?P<ask>=\s*\?)|(?P<cmp>>=|<=|>|<)\s*(?P<bound>[0-9]+(?:\.[0-9]+|/[0-9]+)?))\s*\[(?P<path>.*)\]\s*$')
_LEAD = re.compile(r"^\s*(?P<op>F|G|X)(?![A-Za-z0-9_])\s*(?:<=\s*(?P<k>[0-9]+))?\s*(?P<rest>.*)$", re.S)
REWARDS = ("moves", "steps")


@dataclass(frozen=True, slots=True)
class Query:
    """A parsed query: ``storm`` is its Storm text (labels mapped), ``asks`` a value (``=?``)."""

    text: str
    kind: str  # "P" or "R"
    reward: str | None
    opt: str | None
    asks: bool
    cmp: str | None
    bound: Fraction | None
    path: tuple  # ("F"|"G"|"X", k, formula) or ("U", k, left, right)
    storm: str


def _top_level_until(text: str) -> int | None:
    depth, quote = 0, False
    for m in re.finditer(r'"|\(|\)|(?<![A-Za-z0-9_])U(?![A-Za-z0-9_])', text):
        tok = m.group(0)
        if tok == '"':
            quote = not quote
        elif quote:
            continue
        elif tok == "(":
            depth += 1
        elif tok == ")":
            depth -= 1
        elif depth == 0:
            return m.start()
    return None


def parse_query(text: str, propositions, dtmc: bool) -> Query:
    """Parse one query; PropertyError (one line, with the query) on any problem."""
    where = f"--query {text!r}"
    m = _HEAD.match(text)
    if not m:
        raise PropertyError(f"{where}: expected P=? [ … ], Pmin=? [ … ], Pmax=? [ … ], P>=b [ … ] or R{{\"moves\"}}min=? [ F … ]")
    kind = "P" if m.group("op") == "P" else "R"
    reward = m.group("reward")
    if kind == "R" and reward not in REWARDS:
        raise PropertyError(f"{where}: unknown reward {reward!r}; rewards: {', '.join(REWARDS)}")
    opt = m.group("opt")
    if opt is None and not dtmc and m.group("cmp"):
        opt = "min" if m.group("cmp") in (">=", ">") else "max"  # a bound holds for all schedulers (as PRISM)
    if opt is None and not dtmc:
        raise PropertyError(f"{where}: the model is an MDP (nondeterministic scheduler or geometry); say {kind}min or {kind}max")
    bound = None
    if m.group("bound"):
        bound = Fraction(m.group("bound"))
        if kind == "P" and not 0 <= bound <= 1:
            raise PropertyError(f"{where}: a probability bound is in [0, 1], got {m.group('bound')}")
    body = m.group("path")
    props = list(propositions)
    state = lambda t: parse_property(t.strip(), "invar", props, where=where).formula
    lead = _LEAD.match(body)
    if lead:
        op, k = lead.group("op"), lead.group("k")
        if op == "X" and k:
            raise PropertyError(f"{where}: X takes no step bound")
        path = (op, int(k) if k else None, state(lead.group("rest")))
    else:
        u = _top_level_until(body)
        if u is None:
            raise PropertyError(f"{where}: the path formula must be F φ, G φ, X φ or φ U ψ (optionally F<=n, G<=n, U<=n)")
        after = re.match(r"U\s*(?:<=\s*([0-9]+))?(.*)$", body[u:], re.S)
        path = ("U", int(after.group(1)) if after.group(1) else None, state(body[:u]), state(after.group(2)))
    if kind == "R" and (path[0] != "F" or path[1] is not None):
        raise PropertyError(f"{where}: a reward query is R{{\"{reward}\"}}min=? [ F φ ] (expected reward until φ)")
    q = Query(text, kind, reward, None if dtmc else opt, m.group("ask") is not None, m.group("cmp"), bound, path, "")
    return q


def storm_text(q: Query, ids) -> str:
    head = "P" if q.kind == "P" else f'R{{"{q.reward}"}}'
    head += q.opt or ""
    head += "=?" if q.asks else f"{q.cmp}{float(q.bound)!r}"
    op, k = q.path[0], q.path[1]
    bound = f"<={k}" if k is not None else ""
    if op == "U":
        body = f"{prism_syntax(q.path[2], ids, True)} U{bound} {prism_syntax(q.path[3], ids, True)}"
    else:
        body = f"{op}{bound} {prism_syntax(q.path[2], ids, True)}"
    return f"{head} [ {body} ]"


def storm_model(product: Product, exact: bool = False, lts: LTS | None = None):
    """The product as a stormpy sparse MDP (or DTMC) with labels and reward models moves, steps;
    ``exact``: values are Storm rationals (exact arithmetic), else doubles. ``lts``: the product's
    skeleton when the caller has it (it is not rebuilt)."""
    import stormpy
    from stormpy.datastructures import SparseMatrixBuilder
    from stormpy.models import SparseDtmc, SparseMdp, SparseModelComponents, SparseRewardModel

    lts = lts if lts is not None else product_lts(product)
    r = rows(product)
    n, m = lts.num_states, len(r.src)
    row_of = np.repeat(np.arange(m), np.diff(r.starts))
    dtmc = product.is_dtmc
    groups = np.searchsorted(r.src, np.arange(n)).tolist()
    V = stormpy.Rational if exact else float
    num = (lambda a, d: [stormpy.Rational(f"{x}/{d}") for x in a.tolist()]) if exact else (lambda a, d: (a / d).tolist())
    builder = SparseMatrixBuilder[V](rows=m, columns=n, entries=len(r.cols), force_dimensions=True,
                                         has_custom_row_grouping=not dtmc, row_groups=0 if dtmc else n)
    vals = num(r.nums, r.denominator)
    builder.add_next_values(row_of.tolist(), r.cols.tolist(), vals, [] if dtmc else groups)
    labeling = storm_labeling(lts)
    idle = product.action_names.index("idle") if "idle" in product.action_names else -1
    steps = (r.name != idle).astype(np.int64)
    rewards = {"moves": SparseRewardModel[V](optional_state_action_reward_vector=num(r.moves, r.denominator)),
               "steps": SparseRewardModel[V](optional_state_action_reward_vector=num(steps, 1))}
    comps = SparseModelComponents[V](transition_matrix=builder.build(), state_labeling=labeling, reward_models=rewards)
    return (SparseDtmc[V] if dtmc else SparseMdp[V])(comps), names_for(lts, "prism")


@dataclass(frozen=True, slots=True)
class QueryResult:
    query: Query
    backend: str
    value: float | bool | Fraction
    seconds: float


def run_queries(product: Product, queries: list[Query], exact: bool = False, lts: LTS | None = None) -> list[QueryResult]:
    """Check every query on one Storm model built in memory (``exact``: rational arithmetic, values as Fraction)."""
    try:
        import stormpy
    except ImportError as err:
        raise CheckerError("quantitative queries need Storm: pip install 'lts2smv[storm]'") from err
    start = time.perf_counter()
    try:
        from stormpy.environments import exact as exact_env, sound

        model, names = storm_model(product, exact, lts)
        env = exact_env() if exact else sound()  # sound: the error bound is guaranteed, not just a convergence test
        out = []
        build = time.perf_counter() - start
        for q in queries:
            t = time.perf_counter()
            formula = stormpy.parse_properties(storm_text(q, names.ids))[0]
            result = stormpy.model_checking(model, formula, only_initial_states=True, environment=env)
            value = result.get_value(0) if hasattr(result, "get_value") else result[0]
            if q.asks and exact:
                value = _fraction(value)
            elif q.asks:
                value = float(value)
            else:
                value = bool(value)
            out.append(QueryResult(q, "storm", value,
                                   time.perf_counter() - t + build / max(1, len(queries))))
    except (RuntimeError, ValueError) as err:
        msg = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise CheckerError(f"Storm failed: {msg}") from err
    return out


def scheduler_run(product: Product, q: Query, lts: LTS | None = None) -> tuple[float, Callable[[int], int]]:
    """(value in the initial state, the optimal memoryless scheduler's local choice per state) from Storm."""
    try:
        import stormpy
    except ImportError as err:
        raise CheckerError("a scheduler path needs Storm: pip install 'lts2smv[storm]'") from err
    from stormpy.environments import sound

    try:
        model, names = storm_model(product, lts=lts)
        formula = stormpy.parse_properties(storm_text(q, names.ids))[0]
        result = stormpy.model_checking(model, formula, only_initial_states=False, extract_scheduler=not product.is_dtmc,
                                        environment=sound())
        value = float(result.get_value(0))
        if product.is_dtmc:
            return value, lambda s: 0
        scheduler = result.get_scheduler()
        if not scheduler.deterministic or not scheduler.memoryless:
            raise CheckerError(f"Storm's scheduler for {q.text!r} is not memoryless and deterministic")
    except (RuntimeError, ValueError) as err:
        msg = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise CheckerError(f"Storm failed: {msg}") from err
    return value, lambda s: scheduler.get_choice(s).get_deterministic_choice()


def _fraction(value) -> Fraction | float:
    text = str(value)
    if text in ("inf", "infinity"):
        return math.inf
    return Fraction(text)


def format_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, Fraction):
        return str(v)
    if math.isinf(v):
        return "inf"
    return f"{v:.10g}"
