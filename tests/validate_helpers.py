"""Hand-made LTSs of convex polygons for the validate tests (no builder, no validate code).

In a convex polygon no vertex is reflex, so a state is just the clockwise order of vertices
and robots from p1, every pair of robots sees each other, and P is always covered. A robot
moving clockwise swaps with its successor; past the last position it reappears right after p1.
"""
from __future__ import annotations

import itertools

import numpy as np

from lts2smv.lts import LTS


def convex_lts(polygon_cw: list[tuple[str, str]], names: tuple[str, ...]) -> LTS:
    n, k = len(polygon_cw), len(names)
    verts = [f"p{i + 1}" for i in range(n)]
    sequences: list[tuple[str, ...]] = []
    # choose for every robot a slot (after vertex i) and an order inside each slot
    for perm in itertools.permutations(names):
        for slots in itertools.combinations_with_replacement(range(n), k):
            seq: list[str] = []
            robots = list(perm)
            for i in range(n):
                seq.append(verts[i])
                while robots and slots[len(perm) - len(robots)] == i:
                    seq.append(robots.pop(0))
            sequences.append(tuple(seq))
    sequences = sorted(set(sequences))
    index = {s: i for i, s in enumerate(sequences)}
    actions = tuple(f"{r}_{d}" for r in names for d in ("cw", "ccw")) + ("idle",)
    transitions = []
    for s, seq in enumerate(sequences):
        for r in names:
            i = seq.index(r)
            rest = list(seq)
            # clockwise
            cw = list(seq)
            if i + 1 < len(seq):
                cw[i], cw[i + 1] = cw[i + 1], cw[i]
            else:
                cw.pop(i)
                cw.insert(1, r)
            ccw = list(seq)
            if i > 1:
                ccw[i], ccw[i - 1] = ccw[i - 1], ccw[i]
            else:
                ccw.pop(i)
                ccw.append(r)
            transitions.append((s, actions.index(f"{r}_cw"), index[tuple(cw)]))
            transitions.append((s, actions.index(f"{r}_ccw"), index[tuple(ccw)]))
            del rest
    props = tuple(f"see_{a}_{b}" for a, b in itertools.combinations(names, 2)) + ("connectivity", "covering", "deadlock")
    labels = np.ones((len(sequences), len(props)), dtype=bool)
    labels[:, -1] = False
    edges = np.zeros((len(sequences), k), dtype=np.int32)
    for s, seq in enumerate(sequences):
        edge = -1
        for tok in seq:
            if tok in verts:
                edge += 1
            else:
                edges[s, names.index(tok)] = edge
    return LTS(
        polygon=tuple(polygon_cw),
        robots=(),
        names=tuple(names),
        policy="free",
        actions=actions,
        propositions=props,
        sequences=tuple(sequences),
        labels=labels,
        robot_edges=edges,
        robot_intervals=np.zeros((len(sequences), k), dtype=np.int32),
        witnesses=tuple(() for _ in sequences),
        initial=0,
        transitions=np.array(transitions, dtype=np.int64).reshape(-1, 3),
    )


def replace(lts: LTS, **changes) -> LTS:
    fields = {f: getattr(lts, f) for f in LTS.__dataclass_fields__}
    fields.update(changes)
    return LTS(**fields)
