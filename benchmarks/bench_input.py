"""Input-side scaling: `info` and `count -k 1` on large polygons -> benchmarks/results/input.md.

Polygons: a convex one (vertices (i, i^2) on a parabola, closed by one long edge) and a comb
(n/4 teeth, every tooth two reflex vertices), both with one robot on the first edge.
Run: python benchmarks/bench_input.py [sizes...]   (default 250 1000 5000)
"""
from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

OUT = Path(__file__).parent / "results" / "input.md"


def convex(n: int) -> dict:
    pts = [[i, i * i] for i in range(n)]
    return {"polygon": pts, "robots": [["1/2", "1/2"]]}


def comb(n: int) -> dict:
    teeth = max(2, n // 4)
    pts = [[0, 0], [2 * teeth - 1, 0]]
    for t in reversed(range(teeth)):
        pts += [[2 * t + 1, 10], [2 * t, 10]]
        if t:
            pts += [[2 * t, 1], [2 * t - 1, 1]]
    return {"polygon": pts, "robots": [["1/2", 0]]}


def run(args: list[str]) -> tuple[float, int, str]:
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "lts2smv", *args], capture_output=True, text=True, timeout=600)
    out = (proc.stdout + proc.stderr).strip().splitlines()
    return time.perf_counter() - start, proc.returncode, out[-1] if out else ""


def main(sizes: list[int]) -> None:
    rows = ["| polygon | vertices | command | exit | wall s | last line |", "|---|---:|---|---:|---:|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        for name, make in (("convex", convex), ("comb", comb)):  # comb: reflex-rich, refused above the documented limit
            for n in sizes:
                doc = make(n)
                path = Path(tmp) / f"{name}{n}.json"
                path.write_text(json.dumps(doc))
                for cmd in (["info", str(path)], ["count", str(path), "-k", "1"]):
                    secs, code, last = run(cmd)
                    rows.append(f"| {name} | {len(doc['polygon'])} | {cmd[0]}{' -k 1' if cmd[0] == 'count' else ''} | {code} | {secs:.1f} | {last[:70].replace('|', '/')} |")
                    print(rows[-1], flush=True)
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text("# Input-side scaling\n\n`python benchmarks/bench_input.py " + " ".join(map(str, sizes)) + "` (wall time of one CLI process, Python start-up included).\n\n" + "\n".join(rows) + "\n")


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or [250, 1000, 5000])
