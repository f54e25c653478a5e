"""A tiny independent model checker for tests: CTL by graph fixpoints, LTL on lassos.

It shares nothing with the exporters but the formula tree of ``lts2smv.properties``.
CTL is exact. LTL is decided by enumerating every lasso (a path from the initial state plus a
back edge) of at most ``bound`` states: a violating lasso proves failure; none found within the
bound is taken as "holds", which is exact when ``bound`` is large enough for the formula.
"""
from __future__ import annotations

from lts2smv.properties import Bin, Const, Ctl, CtlUntil, Not, Prop, Temporal, Until


class Graph:
    """Successor lists and label sets of an LTS (states 0..n-1)."""

    def __init__(self, lts):
        self.n = lts.num_states
        self.initial = lts.initial
        self.succ = [set() for _ in range(self.n)]
        for s, _, d in lts.transitions.tolist():
            self.succ[s].add(d)
        self.succ = [sorted(x) for x in self.succ]
        self.pred = [[] for _ in range(self.n)]
        for s in range(self.n):
            for d in self.succ[s]:
                self.pred[d].append(s)
        self.props = {p: {s for s in range(self.n) if lts.labels[s, i]} for i, p in enumerate(lts.propositions)}


# ---------------------------------------------------------------- CTL

def sat(g: Graph, f) -> set[int]:
    """States satisfying a CTL (state) formula."""
    every = set(range(g.n))
    if isinstance(f, Prop):
        return set(g.props[f.name])
    if isinstance(f, Const):
        return every if f.value else set()
    if isinstance(f, Not):
        return every - sat(g, f.arg)
    if isinstance(f, Bin):
        a, b = sat(g, f.left), sat(g, f.right)
        return {"&": a & b, "|": a | b, "->": (every - a) | b, "<->": (a & b) | ((every - a) - b)}[f.op]
    if isinstance(f, Ctl):
        a = sat(g, f.arg)
        q, op = f.op
        if op == "X":
            return {s for s in every if (any if q == "E" else all)(d in a for d in g.succ[s])}
        if op == "F":
            return _eu(g, every, a) if q == "E" else _au(g, every, a)
        # G: EG a = not AF not a; AG a = not EF not a
        return every - (_au(g, every, every - a) if q == "E" else _eu(g, every, every - a))
    if isinstance(f, CtlUntil):
        a, b = sat(g, f.left), sat(g, f.right)
        return _eu(g, a, b) if f.quant == "E" else _au(g, a, b)
    raise ValueError(f"not a CTL state formula: {f!r}")


def _eu(g: Graph, a: set[int], b: set[int]) -> set[int]:
    result = set(b)
    work = list(b)
    while work:
        s = work.pop()
        for p in g.pred[s]:
            if p not in result and p in a:
                result.add(p)
                work.append(p)
    return result


def _au(g: Graph, a: set[int], b: set[int]) -> set[int]:
    result = set(b)
    changed = True
    while changed:
        changed = False
        for s in range(g.n):
            if s not in result and s in a and g.succ[s] and all(d in result for d in g.succ[s]):
                result.add(s)
                changed = True
    return result


def check_ctl(g: Graph, f) -> bool:
    return g.initial in sat(g, f)


# ---------------------------------------------------------------- LTL on lassos

def holds_on_lasso(g: Graph, f, states: list[int], loop: int) -> bool:
    """Does the word states[0..k] (states[loop..k])^omega satisfy LTL formula f at position 0?"""
    return _lasso(g, f, states, loop)[0]


def _lasso(g: Graph, f, w: list[int], loop: int) -> list[bool]:
    k = len(w)
    nxt = lambda i: i + 1 if i + 1 < k else loop
    if isinstance(f, Prop):
        return [s in g.props[f.name] for s in w]
    if isinstance(f, Const):
        return [f.value] * k
    if isinstance(f, Not):
        return [not v for v in _lasso(g, f.arg, w, loop)]
    if isinstance(f, Bin):
        a, b = _lasso(g, f.left, w, loop), _lasso(g, f.right, w, loop)
        op = {"&": lambda x, y: x and y, "|": lambda x, y: x or y, "->": lambda x, y: (not x) or y, "<->": lambda x, y: x == y}[f.op]
        return [op(x, y) for x, y in zip(a, b)]
    if isinstance(f, Temporal):
        a = _lasso(g, f.arg, w, loop)
        if f.op == "X":
            return [a[nxt(i)] for i in range(k)]
        if f.op == "F":
            return _lasso(g, Until(Const(True), f.arg), w, loop)
        return [not v for v in _lasso(g, Until(Const(True), Not(f.arg)), w, loop)]
    if isinstance(f, Until):
        a, b = _lasso(g, f.left, w, loop), _lasso(g, f.right, w, loop)
        # least fixpoint: iterate backwards around the loop twice to propagate through it
        val = [False] * k
        for _ in range(2):
            for i in reversed(range(k)):
                val[i] = b[i] or (a[i] and val[nxt(i)])
        return val
    raise ValueError(f"not an LTL formula: {f!r}")


def lassos(g: Graph, bound: int):
    """Every (states, loop) lasso from the initial state with at most ``bound`` states."""
    path = [g.initial]

    def extend():
        last = path[-1]
        for d in g.succ[last]:
            for j, s in enumerate(path):
                if s == d:
                    yield list(path), j
        if len(path) < bound:
            for d in g.succ[last]:
                path.append(d)
                yield from extend()
                path.pop()

    yield from extend()


def check_ltl(g: Graph, f, bound: int | None = None) -> bool:
    """True when no lasso of at most ``bound`` states (default 2n + 2) violates f."""
    bound = bound or 2 * g.n + 2
    return all(holds_on_lasso(g, f, states, loop) for states, loop in lassos(g, bound))


def check(lts, prop, bound: int | None = None) -> bool:
    """Verdict of a parsed Property on an LTS."""
    g = Graph(lts)
    if prop.kind == "ctl":
        return check_ctl(g, prop.formula)
    if prop.kind == "invar":
        return check_ctl(g, Ctl("AG", prop.formula))
    return check_ltl(g, prop.formula, bound)
