"""An independent, deliberately naive product construction and exact value iteration for tests.

It interprets an algorithm state by state with plain Python (dicts, Fractions, itertools), reading
observations straight from the LTS (labels, edges, intervals, sequences), and shares nothing with
lts2smv.algorithms.product / observations except the parsed rule trees.
"""
from __future__ import annotations

import itertools
from collections import defaultdict
from fractions import Fraction

from lts2smv.algorithms.model import Bin, Const, Not, Obs


def _kind(tok, names):
    if tok in names:
        return tok
    parts = tok.split("=")
    return "vertex" if any(">" not in p for p in parts) else "projection"


def observe(lts, s, me, mode, names, atom):
    """Truth of one atom for robot index ``me`` (None: central) in free state s."""
    subj = me if atom.subject is None else names.index(atom.subject)
    labels = set(lts.state_labels(s))
    if atom.what == "mode":
        return atom.arg == mode
    if atom.what == "label":
        return atom.arg in labels
    if atom.what == "at":
        return tuple(lts.sequences[s]) == tuple(atom.arg)
    if atom.what in ("sees", "seen_by"):
        def see(a, b):
            x, y = sorted((a, b))
            return f"see_{names[x]}_{names[y]}" in labels
        others = [o for o in range(len(names)) if o != subj]
        if atom.arg == "any":
            return any(see(subj, o) for o in others)
        if atom.arg == "all":
            return all(see(subj, o) for o in others)
        return see(subj, names.index(atom.arg))
    if atom.what == "edge":
        return int(lts.robot_edges[s, subj]) + 1 == atom.arg
    if atom.what == "interval":
        return int(lts.robot_intervals[s, subj]) == atom.arg
    seq = list(lts.sequences[s])
    i = seq.index(names[subj])
    tok = seq[(i + 1) % len(seq)] if atom.what == "next_is" else seq[(i - 1) % len(seq)]
    kind = _kind(tok, names)
    if atom.arg == "robot":
        return kind in names
    return kind == atom.arg


def holds(guard, lts, s, me, mode, names):
    if isinstance(guard, Const):
        return guard.value
    if isinstance(guard, Not):
        return not holds(guard.arg, lts, s, me, mode, names)
    if isinstance(guard, Bin):
        a, b = holds(guard.left, lts, s, me, mode, names), holds(guard.right, lts, s, me, mode, names)
        return {"&": a and b, "|": a or b, "->": (not a) or b, "<->": a == b}[guard.op]
    assert isinstance(guard, Obs)
    return observe(lts, s, me, mode, names, guard)


def naive_product(lts, algorithm):
    """{(free state, modes tuple): [distribution as frozenset of ((free, modes), Fraction)]} (reachable part)."""
    names = list(lts.names)
    succ = defaultdict(list)
    for s, a, d in lts.transitions.tolist():
        succ[(s, lts.actions[a])].append(d)
    if algorithm.kind == "central":
        ctrls = [(None, dict(algorithm.controllers)["central"])]
    else:
        ctrls = [(r, algorithm.controller_for(n)) for r, n in enumerate(names)]

    def exits(s, robot, move):
        return [s] if move == "stay" else sorted(succ[(s, f"{names[robot]}_{move}")])

    def options(s, modes, c):
        robot, ctrl = ctrls[c]
        mode = modes[c]
        rules = ctrl.rules[ctrl.modes.index(mode)]
        rule = next(r for r in rules if holds(r.guard, lts, s, robot, mode, names))
        out = []
        def target(d, ch):
            m = list(modes)
            if ch.goto:
                m[c] = ch.goto
            return (d, tuple(m))
        if not rule.choices:
            return []
        if rule.choices[0].prob is not None:
            lists = [exits(s, robot if ch.robot is None else names.index(ch.robot), ch.move) for ch in rule.choices]
            for tup in itertools.product(*lists):
                dist = defaultdict(Fraction)
                for d, ch in zip(tup, rule.choices):
                    dist[target(d, ch)] += ch.prob
                out.append(dict(dist))
        else:
            for ch in rule.choices:
                for d in exits(s, robot if ch.robot is None else names.index(ch.robot), ch.move):
                    out.append({target(d, ch): Fraction(1)})
        return out

    init = (lts.initial, tuple(c.initial for _, c in ctrls))
    seen, todo, model = {init}, [init], {}
    while todo:
        st = todo.pop()
        s, modes = st
        per = [options(s, modes, c) for c in range(len(ctrls))]
        if algorithm.kind == "robots" and algorithm.scheduler == "uniform":
            on = [p for p in per if p]
            dists = []
            for tup in itertools.product(*on) if on else []:
                dist = defaultdict(Fraction)
                for opt in tup:
                    for k, v in opt.items():
                        dist[k] += v / len(on)
                dists.append(dict(dist))
        else:
            dists = [d for p in per for d in p]
        if not dists:
            dists = [{st: Fraction(1)}]
        model[st] = [frozenset(d.items()) for d in dists]
        for d in dists:
            for t in d:
                if t not in seen:
                    seen.add(t)
                    todo.append(t)
    return model, init


def bounded_reach(model, targets, steps, maximise):
    """Exact Pmax/Pmin of reaching ``targets`` within ``steps`` steps (value iteration on Fractions)."""
    value = {s: Fraction(1 if s in targets else 0) for s in model}
    for _ in range(steps):
        new = {}
        for s, dists in model.items():
            if s in targets:
                new[s] = Fraction(1)
                continue
            vals = [sum(p * value[t] for t, p in d) for d in dists]
            new[s] = max(vals) if maximise else min(vals)
        value = new
    return value
