"""One level of the product's breadth-first exploration: each component's options, then the scheduler's actions.

An option is one alternative distribution of a component at a frontier position; its entries are
(destination key, integer probability numerator, move code). All arrays are columnar numpy.
"""
from __future__ import annotations

import math

import numpy as np

from lts2smv.errors import InputError
from lts2smv.algorithms.model import Rule

MOVE_CODES = {"cw": 0, "ccw": 1, "stay": 2}


class Options:
    """Alternative distributions of one component for frontier positions (columnar)."""

    def __init__(self):
        self.pos, self.ents = [], []  # per option: position; per entry: (option, dst_key, num, move)

    def add(self, pos, ent_opt, dst_key, num, move):
        base = sum(len(p) for p in self.pos)
        self.pos.append(pos)
        self.ents.append((ent_opt + base, dst_key, num, move))

    def arrays(self):
        if not self.pos:
            z = np.zeros(0, np.int64)
            return z, z, z, z, z
        pos = np.concatenate(self.pos)
        eo, ed, en, em = (np.concatenate([e[i] for e in self.ents]) for i in range(4))
        # options sorted by position (stable: rule order, then exit tuple order)
        order = np.argsort(pos, kind="stable")
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        eo = rank[eo]
        eorder = np.argsort(eo, kind="stable")
        return pos[order], eo[eorder], ed[eorder], en[eorder], em[eorder]


def _exits(free_dst, offs, states, robot, move, A):
    """Start index into free_dst and number of geometric exits of a move from each state."""
    if move == "stay":
        return None, np.ones(len(states), dtype=np.int64)
    a = 2 * robot + MOVE_CODES[move]
    key = states * A + a
    start = offs[key]
    return start, offs[key + 1] - start


def rule_options(opts: Options, rule: Rule, comp, pos, states, codes, digit, ctx) -> None:
    """Add the options of ``rule`` for the frontier positions ``pos`` (states, mode codes)."""
    free_dst, offs, A, M, den, src, _names = ctx
    if not rule.choices:
        return
    chs = rule.choices
    exits = []
    for ch in chs:
        robot = comp.robot if comp.robot is not None else ctx_robot(ctx, ch.robot)
        start, cnt = _exits(free_dst, offs, states, robot, ch.move, A)
        if np.any(cnt == 0):
            bad = int(states[np.flatnonzero(cnt == 0)[0]])
            raise InputError(f"{src}: {rule.where}: move {ch.move} of {ctx[6][robot]} has no successor in free state {bad}; "
                             f"the free LTS is incomplete, rebuild it (--no-cache)")
        new_code = codes if ch.goto is None else codes + (comp.controller.mode_index(ch.goto) - digit) * comp.radix
        exits.append((robot, start, cnt, new_code, ch))
    if rule.probabilistic:
        total = np.ones(len(pos), dtype=np.int64)
        for e in exits:
            total *= e[2]
        opt = np.repeat(np.arange(len(pos)), total)
        local = np.arange(len(opt)) - np.repeat(np.cumsum(total) - total, total)
        stride = np.ones(len(opt), dtype=np.int64)
        ent = ([], [], [], [])
        for robot, start, cnt, new_code, ch in exits:
            c = cnt[opt]
            d = (local // stride) % c
            stride *= c
            dst = states[opt] if start is None else free_dst[start[opt] + d]
            ent[0].append(np.arange(len(opt)))
            ent[1].append(dst * M + new_code[opt])
            ent[2].append(np.full(len(opt), int(ch.prob * den), dtype=np.int64))
            ent[3].append(np.full(len(opt), robot * 3 + MOVE_CODES[ch.move], dtype=np.int64))
        opts.add(pos[opt], *(np.concatenate(x) for x in ent))
    else:
        for robot, start, cnt, new_code, ch in exits:
            opt = np.repeat(np.arange(len(pos)), cnt)
            local = np.arange(len(opt)) - np.repeat(np.cumsum(cnt) - cnt, cnt)
            dst = states[opt] if start is None else free_dst[start[opt] + local]
            opts.add(pos[opt], np.arange(len(opt)), dst * M + new_code[opt],
                     np.full(len(opt), den, dtype=np.int64), np.full(len(opt), robot * 3 + MOVE_CODES[ch.move], dtype=np.int64))


def ctx_robot(ctx, name: str) -> int:
    return ctx[6].index(name)


def schedule(per_comp, npos: int, uniform: bool, k: int, den: int):
    """MDP actions of the frontier: the union of the components' options, or (uniform) their
    products weighted 1/(number of enabled robots). Returns action positions, labels and entries."""
    if not uniform:
        a_pos, a_label, eo, ed, en, em = [], [], [], [], [], []
        base = 0
        for pos, e_opt, e_dst, e_num, e_move in per_comp:
            a_pos.append(pos)
            a_label.append(_labels(e_opt, e_move, len(pos), k))
            eo.append(e_opt + base)
            ed.append(e_dst)
            en.append(e_num)
            em.append(e_move)
            base += len(pos)
        cat = lambda xs: np.concatenate(xs) if xs else np.zeros(0, np.int64)
        return cat(a_pos), cat(a_label), cat(eo), cat(ed), cat(en), cat(em)
    counts = np.stack([np.bincount(p, minlength=npos) for p, *_ in per_comp])  # (C, npos)
    starts = [np.searchsorted(p, np.arange(npos)) for p, *_ in per_comp]
    enabled = (counts > 0).sum(axis=0)
    total = np.prod(np.maximum(counts, 1), axis=0)
    total[enabled == 0] = 0
    if np.any(total > 4096):
        raise InputError("uniform scheduler: more than 4096 combinations of the robots' choices and geometric exits in one state; "
                         "use scheduler = \"nondeterministic\"")
    opt = np.repeat(np.arange(npos), total)
    local = np.arange(len(opt)) - np.repeat(np.cumsum(total) - total, total)
    stride = np.ones(len(opt), dtype=np.int64)
    eo, ed, en, em = [], [], [], []
    weight_den = math.lcm(*range(1, k + 1))
    for (pos, e_opt, e_dst, e_num, e_move), cnt, start in zip(per_comp, counts, starts):
        c = cnt[opt]
        on = c > 0
        d = np.where(on, (local // stride) % np.maximum(c, 1), 0)
        stride *= np.maximum(c, 1)
        chosen = (start[opt] + d)[on]
        comb = np.flatnonzero(on)
        e_start = np.searchsorted(e_opt, np.arange(len(pos) + 1))
        n_e = e_start[chosen + 1] - e_start[chosen]
        rep = np.repeat(np.arange(len(chosen)), n_e)
        idx = np.repeat(e_start[chosen], n_e) + (np.arange(len(rep)) - np.repeat(np.cumsum(n_e) - n_e, n_e))
        w = weight_den // enabled[opt[comb]]
        eo.append(comb[rep])
        ed.append(e_dst[idx])
        en.append(e_num[idx] * w[rep] // weight_den)
        em.append(e_move[idx])
    cat = lambda xs: np.concatenate(xs) if xs else np.zeros(0, np.int64)
    eo, ed, en, em = cat(eo), cat(ed), cat(en), cat(em)
    return opt, np.full(len(opt), 4 * k + 1, np.int64), eo, ed, en, em


def _labels(e_opt, e_move, n_opt: int, k: int) -> np.ndarray:
    """Label code per option (see _action_label), from the moves of its entries."""
    if n_opt == 0:
        return np.zeros(0, np.int64)
    lo = np.full(n_opt, np.iinfo(np.int64).max)
    hi = np.full(n_opt, np.iinfo(np.int64).min)
    np.minimum.at(lo, e_opt, e_move)
    np.maximum.at(hi, e_opt, e_move)
    return np.where(lo == hi, lo, np.where(lo // 3 == hi // 3, 3 * k + lo // 3, 4 * k))
