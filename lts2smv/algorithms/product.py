"""The product of a free geometric LTS with an algorithm's controllers: an MDP with exact probabilities.

A product state is (free state, modes). In each one the scheduler picks a robot (or the central
controller picks one), the robot's first matching rule gives its choices, a random choice is drawn
(or picked nondeterministically), and the adversary picks among the geometric exits of the move.
The adversary's choice after the draw is folded into the MDP action: one action per tuple of
exits (see docs/algorithms.md), so every MDP step is one robot step. Probabilities are integers
over one common denominator, so sums are exact. Exploration is breadth-first by levels, with
numpy over the whole frontier.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Callable

import numpy as np

from lts2smv.errors import InputError
from lts2smv.lts import LTS
from lts2smv.algorithms.frontier import Options, rule_options, schedule
from lts2smv.algorithms.model import Algorithm, Controller
from lts2smv.algorithms.observations import ObservationTable, evaluate

IDLE = -1
MAX_KEYS = 600_000_000


@dataclass(frozen=True, slots=True)
class Component:
    """One controller of the product: its robot (None: central) and its mode radix."""

    robot: int | None
    controller: Controller
    radix: int


@dataclass(frozen=True, slots=True)
class Product:
    """The reachable product MDP.

    States 0..n-1 in BFS order (0 is initial): ``free_state[p]`` and ``modes[p, c]`` (mode index of
    component c). Actions sorted by source: ``act_src``, ``act_name`` (index into ``action_names``),
    ``act_moves`` (expected number of cw/ccw moves, over ``denominator``). Entries of actions:
    ``ent_act`` (sorted), ``ent_dst``, ``ent_num`` (probability = ent_num / denominator), and
    ``ent_move`` (robot * 3 + move code, or IDLE). Two entries of one action may share a
    destination (different moves, or equal choices); exports to probabilistic formats sum them.
    """

    algorithm: Algorithm
    free: LTS
    components: tuple[Component, ...]
    free_state: np.ndarray
    modes: np.ndarray
    act_src: np.ndarray
    act_name: np.ndarray
    act_moves: np.ndarray
    action_names: tuple[str, ...]
    ent_act: np.ndarray
    ent_dst: np.ndarray
    ent_num: np.ndarray
    ent_move: np.ndarray
    denominator: int

    @property
    def num_states(self) -> int:
        return len(self.free_state)

    @property
    def names(self) -> tuple[str, ...]:
        return self.free.names

    @property
    def is_dtmc(self) -> bool:
        return len(self.act_src) == self.num_states

    @property
    def deadlocks(self) -> np.ndarray:
        """Boolean vector: states whose only action is idle."""
        dead = np.zeros(self.num_states, dtype=bool)
        idle = self.ent_move == IDLE
        dead[self.act_src[self.ent_act[idle]]] = True
        return dead

    def mode_names(self, state: int) -> tuple[str, ...]:
        return tuple(c.controller.modes[int(m)] for c, m in zip(self.components, self.modes[state]))

    def prob(self, entry: int) -> Fraction:
        return Fraction(int(self.ent_num[entry]), self.denominator)


def components_for(algorithm: Algorithm, names: tuple[str, ...]) -> tuple[Component, ...]:
    """Bind the controllers to the system's robots; unknown or missing robots are errors."""
    src = algorithm.source
    if algorithm.kind == "central":
        ctrl = dict(algorithm.controllers)["central"]
        for rules in ctrl.rules:
            for rule in rules:
                for ch in rule.choices:
                    if ch.robot not in names:
                        raise InputError(f"{src}: {rule.where}: unknown robot {ch.robot!r}; the system's robots are {', '.join(names)}")
        return (Component(None, ctrl, 1),)
    for key, _ in algorithm.controllers:
        if key != "default" and key not in names:
            raise InputError(f"{src}: robots.{key}: the system has no robot {key!r} (robots: {', '.join(names)}); rename the table or use robots.default")
    comps, radix = [], 1
    for r, name in enumerate(names):
        ctrl = algorithm.controller_for(name)
        if ctrl is None:
            raise InputError(f"{src}: robot {name!r} has no controller; add [robots.{name}] or [robots.default]")
        comps.append(Component(r, ctrl, radix))
        radix *= len(ctrl.modes)
    return tuple(comps)


def _rule_tables(comps, table: ObservationTable, src: str) -> list[np.ndarray]:
    """Per component: (modes, N) int16 array of the first matching rule, -1 where none."""
    out = []
    for c in comps:
        arr = np.full((len(c.controller.modes), table.size), -1, dtype=np.int16)
        for m, (mode, rules) in enumerate(zip(c.controller.modes, c.controller.rules)):
            free = np.ones(table.size, dtype=bool)
            for i, rule in enumerate(rules):
                hit = free & evaluate(rule.guard, table, c.robot, mode, f"{src}: {rule.where}")
                arr[m, hit] = i
                free &= ~hit
        out.append(arr)
    return out


def _denominator(comps, uniform: bool, k: int) -> int:
    den = 1
    for c in comps:
        for rules in c.controller.rules:
            for rule in rules:
                for ch in rule.choices:
                    if ch.prob is not None:
                        den = math.lcm(den, ch.prob.denominator)
    if uniform:
        den *= math.lcm(*range(1, k + 1))
    return den


def build_product(free: LTS, algorithm: Algorithm, table: ObservationTable | None = None,
                  warn: Callable[[str], None] | None = None, rule_tables: list[np.ndarray] | None = None) -> Product:
    """Explore the product reachable from (free initial state, initial modes).

    ``rule_tables`` (plugins): the first matching rule per component, mode and free state, given.
    """
    names = free.names
    src = algorithm.source
    k = len(names)
    comps = components_for(algorithm, names)
    table = table or ObservationTable(free)
    rules_of = rule_tables if rule_tables is not None else _rule_tables(comps, table, src)
    uniform = algorithm.kind == "robots" and algorithm.scheduler == "uniform"
    den = _denominator(comps, uniform, k)
    M = 1
    for c in comps:
        M *= len(c.controller.modes)
    ctx = _free_moves(free, src, M, den)
    n_free = free.num_states
    ident = np.full(n_free * M, -1, dtype=np.int32 if n_free * M < 2**31 else np.int64)
    init_code = sum(c.controller.mode_index(c.controller.initial) * c.radix for c in comps)
    keys = [np.array([free.initial * M + init_code], dtype=np.int64)]
    ident[keys[0]] = 0
    count = 1
    level_start = 0
    A_src, A_name, A_moves, E_act, E_dst, E_num, E_move = [], [], [], [], [], [], []
    n_actions = 0
    frontier = keys[0]
    while len(frontier):
        states, codes = frontier // M, frontier % M
        per_comp = [_component_options(c, rules_of[ci], states, codes, ctx, table) for ci, c in enumerate(comps)]
        acts = _with_idle(frontier, schedule(per_comp, len(frontier), uniform, k, den), k, den)
        a_pos, a_label, a_moves, e_opt, e_dst, e_num, e_move = _ordered(*acts)
        # new product states, numbered in order of first appearance
        uniq, first = np.unique(e_dst, return_index=True)
        fresh = uniq[ident[uniq] < 0]
        fresh = fresh[np.argsort(first[np.searchsorted(uniq, fresh)], kind="stable")]
        ident[fresh] = np.arange(count, count + len(fresh))
        count += len(fresh)
        A_src.append(level_start + a_pos)
        A_name.append(a_label)
        A_moves.append(a_moves)
        E_act.append(n_actions + e_opt)
        E_dst.append(ident[e_dst].astype(np.int64))
        E_num.append(e_num)
        E_move.append(e_move)
        n_actions += len(a_pos)
        level_start += len(frontier)
        keys.append(fresh)
        frontier = fresh
    product = _assemble(algorithm, free, comps, M, den, np.concatenate(keys), A_src, A_name, A_moves, E_act, E_dst, E_num, E_move)
    _check_moves(product, src, warn)
    return product


def _free_moves(free: LTS, src: str, M: int, den: int) -> tuple:
    """The exploration context: free successors indexed by (state, move), sizes, the source name."""
    n_free = free.num_states
    A = 2 * len(free.names)
    if n_free * M > MAX_KEYS:
        raise InputError(f"{src}: {n_free} free states x {M} mode combinations is too large a product; use fewer modes or robots")
    trans = free.transitions
    if np.any(trans[:, 1] >= A):
        raise InputError(f"{src}: the free LTS has moves other than cw/ccw (policy {free.policy!r}); build the product on the free LTS")
    key = trans[:, 0] * A + trans[:, 1]
    offs = np.searchsorted(key, np.arange(n_free * A + 1))
    free_dst = trans[:, 2].astype(np.int64)
    return (free_dst, offs, A, M, den, src, free.names)


def _component_options(c: Component, first_rule: np.ndarray, states, codes, ctx, table: ObservationTable):
    """Options of component ``c`` at every frontier position, from its first matching rules."""
    src, names = ctx[5], ctx[6]
    digit = (codes // c.radix) % len(c.controller.modes)
    rule = first_rule[digit, states]
    missing = np.flatnonzero(rule < 0)
    if len(missing):
        s, d = int(states[missing[0]]), int(digit[missing[0]])
        mode = c.controller.modes[d]
        who = f"robot {names[c.robot]}" if c.robot is not None else "the central controller"
        raise InputError(f"{src}: {c.controller.where}.modes.{mode}: no rule matches the observation of {who} "
                         f"in free state {s} ({table.describe(s, c.robot)}); add a rule for it, "
                         f"or end the mode with 'when true -> …'")
    opts = Options()
    for d in range(len(c.controller.modes)):
        for i, r in enumerate(c.controller.rules[d]):
            sel = np.flatnonzero((digit == d) & (rule == i))
            if len(sel):
                rule_options(opts, r, c, sel, states[sel], codes[sel], d, ctx)
    return opts.arrays()


def _with_idle(frontier, acts, k: int, den: int) -> tuple:
    """Deadlocks: positions without any action get one idle self-loop."""
    a_pos, a_label, e_opt, e_dst, e_num, e_move = acts
    has = np.zeros(len(frontier), dtype=bool)
    has[a_pos] = True
    dead = np.flatnonzero(~has)
    if len(dead):
        base = len(a_pos)
        a_pos = np.concatenate([a_pos, dead])
        a_label = np.concatenate([a_label, np.full(len(dead), _IDLE_LABEL(k), np.int64)])
        e_opt = np.concatenate([e_opt, base + np.arange(len(dead))])
        e_dst = np.concatenate([e_dst, frontier[dead]])
        e_num = np.concatenate([e_num, np.full(len(dead), den, np.int64)])
        e_move = np.concatenate([e_move, np.full(len(dead), IDLE, np.int64)])
    return a_pos, a_label, e_opt, e_dst, e_num, e_move


def _ordered(a_pos, a_label, e_opt, e_dst, e_num, e_move) -> tuple:
    """Actions ordered by position, entries by (action, destination, move); the moving mass per action."""
    order = np.argsort(a_pos, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    e_opt = rank[e_opt]
    eorder = np.lexsort((e_move, e_dst, e_opt))
    e_opt, e_dst, e_num, e_move = e_opt[eorder], e_dst[eorder], e_num[eorder], e_move[eorder]
    a_pos = a_pos[order]
    a_label = a_label[order]
    moved = np.where((e_move >= 0) & (e_move % 3 != 2), e_num, 0)
    a_moves = np.zeros(len(a_pos), dtype=np.int64)
    np.add.at(a_moves, e_opt, moved)
    return a_pos, a_label, a_moves, e_opt, e_dst, e_num, e_move


def _assemble(algorithm: Algorithm, free: LTS, comps, M: int, den: int, allkeys, A_src, A_name, A_moves,
              E_act, E_dst, E_num, E_move) -> Product:
    """The Product of the explored levels: states, modes, actions with their used labels, entries."""
    names = free.names
    cat = lambda xs, dt: np.concatenate(xs).astype(dt) if xs else np.zeros(0, dt)
    modes = np.stack([(allkeys % M // c.radix) % len(c.controller.modes) for c in comps], axis=1).astype(np.int16)
    codes = cat(A_name, np.int64)
    used = np.flatnonzero(np.bincount(codes)) if len(codes) else codes  # label codes are small non-negative ints
    labels = tuple(_action_label(int(c), names) for c in used.tolist())
    A_name = [np.searchsorted(used, codes)]
    return Product(algorithm, free, comps, (allkeys // M).astype(np.int64), modes, cat(A_src, np.int64),
                   cat(A_name, np.int32), cat(A_moves, np.int64), labels, cat(E_act, np.int64),
                   cat(E_dst, np.int64), cat(E_num, np.int64), cat(E_move, np.int64), den)


def _check_moves(product: Product, src: str, warn: Callable[[str], None] | None) -> None:
    """Some robot must move somewhere; deadlocks are reported through ``warn``."""
    ent_move = product.ent_move
    if not np.any((ent_move >= 0) & (ent_move % 3 != 2)):
        raise InputError(f"{src}: under this algorithm no robot ever moves (cw or ccw) from the initial state; "
                         f"check the rules and initial modes")
    dead = int(product.deadlocks.sum())
    if dead and warn:
        warn(f"{dead} reachable product state(s) where no robot can move; they are labelled 'deadlock' and loop on 'idle'")


def _IDLE_LABEL(k: int) -> int:
    return 4 * k + 2


def _action_label(code: int, names) -> str:
    """Label codes: 3r+m the move m of robot r (all outcomes make it), 3k+r robot r, 4k ``ctrl``
    (moves of several robots), 4k+1 ``sched`` (uniform scheduler), 4k+2 ``idle``."""
    k = len(names)
    if code < 3 * k:
        r, m = divmod(code, 3)
        return f"{names[r]}_{('cw', 'ccw', 'stay')[m]}"
    if code < 4 * k:
        return names[code - 3 * k]
    return {4 * k: "ctrl", 4 * k + 1: "sched", 4 * k + 2: "idle"}[code]


