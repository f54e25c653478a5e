"""Hand-made sample LTSs for the model tests, and the golden-file regenerator.

Regenerate the golden files (then review ``git diff tests/golden``):

    python -m tests.regen_golden
"""
from __future__ import annotations

import sys
from pathlib import Path

from fractions import Fraction

import numpy as np

from lts2smv.geometry.exact import format_number
from lts2smv.lts import LTS
from lts2smv.properties import parse_property

GOLDEN = Path(__file__).resolve().parent / "golden"


def square_one_robot() -> LTS:
    """Convex square, one robot r1: 4 states on a cycle, r1_cw e→e+1, r1_ccw e→e-1.

    ``covering`` holds on edges 1 and 2 (drawn by hand, not computed), ``connectivity`` everywhere.
    """
    n = 4
    trans = [(e, 0, (e + 1) % n) for e in range(n)] + [(e, 1, (e - 1) % n) for e in range(n)]
    mids = (("1", "0"), ("2", "1"), ("1", "2"), ("0", "1"))
    return LTS(
        polygon=(("0", "0"), ("2", "0"), ("2", "2"), ("0", "2")),
        robots=(("1", "0"),),
        names=("r1",),
        policy="free",
        actions=("r1_cw", "r1_ccw"),
        propositions=("connectivity", "covering", "deadlock"),
        sequences=tuple((f"e{e}",) for e in range(n)),
        labels=np.array([[1, 0, 0], [1, 1, 0], [1, 1, 0], [1, 0, 0]], dtype=bool),
        robot_edges=np.arange(n).reshape(n, 1),
        robot_intervals=np.zeros((n, 1)),
        witnesses=tuple((m,) for m in mids),
        initial=0,
        transitions=np.array(trans),
    )


def two_robots_deadlock() -> LTS:
    """Two robots, 6 states; states 0 and 3 lack connectivity, state 5 is a deadlock with ``idle``.

    Moves (by hand): 0 -r1_cw-> 1 -r2_cw-> 2 -r1_cw-> 3 -r2_ccw-> 4 -r1_cw-> 5 (deadlock);
    back moves 1 -r1_ccw-> 0, 2 -r2_ccw-> 1, 3 -r1_ccw-> 2, 4 -r2_cw-> 3, and 2 -r2_cw-> 0.
    The initial state is 2 (not 0), to exercise renumbering in formats that need initial 0.
    """
    a = {"r1_cw": 0, "r1_ccw": 1, "r2_cw": 2, "r2_ccw": 3, "idle": 4}
    trans = [
        (0, a["r1_cw"], 1), (1, a["r2_cw"], 2), (2, a["r1_cw"], 3), (3, a["r2_ccw"], 4), (4, a["r1_cw"], 5),
        (1, a["r1_ccw"], 0), (2, a["r2_ccw"], 1), (3, a["r1_ccw"], 2), (4, a["r2_cw"], 3), (2, a["r2_cw"], 0),
        (5, a["idle"], 5),
    ]
    #          connectivity covering see_r1_r2 see_r2_r1 deadlock
    labels = [
        [0, 0, 0, 0, 0],
        [1, 0, 1, 1, 0],
        [1, 1, 1, 1, 0],
        [0, 1, 0, 0, 0],
        [1, 0, 1, 1, 0],
        [1, 1, 1, 1, 1],
    ]
    edges = [[0, 2], [1, 2], [1, 3], [2, 3], [2, 2], [3, 2]]
    third = lambda k: format_number(Fraction(k, 3))
    wit = tuple(((third(s), "0"), ("4", format_number(Fraction(s + 1, 2)))) for s in range(6))
    return LTS(
        polygon=(("0", "0"), ("4", "0"), ("4", "4"), ("0", "4")),
        robots=(("1/3", "0"), ("4", "1/2")),
        names=("r1", "r2"),
        policy="free",
        actions=tuple(a),
        propositions=("connectivity", "covering", "see_r1_r2", "see_r2_r1", "deadlock"),
        sequences=tuple((f"q{s}",) for s in range(6)),
        labels=np.array(labels, dtype=bool),
        robot_edges=np.array(edges),
        robot_intervals=np.array([[s % 2, s // 2] for s in range(6)]),
        witnesses=wit,
        initial=2,
        transitions=np.array(trans),
    )


SYSTEMS = {"square1": square_one_robot, "two2": two_robots_deadlock}

GOLDEN_PROPERTIES = {
    "square1": [("ltl", "G F covering"), ("ctl", "AG EF covering"), ("invar", "connectivity"), ("ltl", "X !covering U covering")],
    "two2": [("ltl", "G connectivity"), ("ctl", "EF deadlock"), ("ctl", "A[ !deadlock U covering ]"), ("ltl", "F G deadlock")],
}

EXTENSIONS = {"nusmv": [".smv"], "prism": [".tra", ".sta", ".lab", ".props"], "prism-lang": [".prism"], "drn": [".drn"], "aut": [".aut"], "dot": [".dot"]}


def golden_properties(name: str, lts: LTS):
    return [parse_property(text, kind, lts.propositions) for kind, text in GOLDEN_PROPERTIES[name]]


def write_all(folder: Path) -> list[Path]:
    """Export every sample system in every format into ``folder``; return the files written."""
    from lts2smv.choices import FORMATS
    from lts2smv.exporting.formats import export

    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name, make in SYSTEMS.items():
        lts = make()
        props = golden_properties(name, lts)
        for fmt in FORMATS:
            stem = folder / f"{name}.{fmt}"
            out = stem if fmt == "prism" else stem.with_name(stem.name + EXTENSIONS[fmt][0])
            written += list(export(lts, fmt, out, props))  # NuSMV: the default (factored) encoding
        written += list(export(lts, "nusmv", folder / f"{name}.nusmv-flat.smv", props, encoding="flat"))
    return sorted(written)


def main() -> int:
    for path in write_all(GOLDEN):
        print(path.relative_to(GOLDEN.parent.parent))
    return 0


if __name__ == "__main__":
    sys.exit(main())


def random_lts(n: int, seed: int, degree: int = 2, robots: int = 2) -> LTS:
    """A random total LTS for agreement tests: every state has 1..degree moves, random labels."""
    rng = np.random.default_rng(seed)
    names = tuple(f"r{i + 1}" for i in range(robots))
    actions = tuple(f"{r}_{d}" for r in names for d in ("cw", "ccw"))
    trans = []
    for s in range(n):
        for a in rng.choice(len(actions), size=int(rng.integers(1, degree + 1)), replace=False).tolist():
            trans.append((s, a, int(rng.integers(0, n))))
    props = ("connectivity", "covering", "deadlock")
    labels = rng.random((n, len(props))) < 0.5
    labels[:, 2] = False
    return LTS(
        polygon=(("0", "0"), ("1", "0"), ("1", "1"), ("0", "1")),
        robots=tuple(("0", "0") for _ in names),
        names=names,
        policy="free",
        actions=actions,
        propositions=props,
        sequences=tuple((str(s),) for s in range(n)),
        labels=labels,
        robot_edges=rng.integers(0, 4, (n, robots)),
        robot_intervals=rng.integers(0, 3, (n, robots)),
        witnesses=tuple(tuple((str(s), str(r)) for r in range(robots)) for s in range(n)),
        initial=int(rng.integers(0, n)),
        transitions=np.array(trans),
    )
