"""The product's PRISM explicit files are byte-identical to golden files (written before the writers were vectorised).

Regenerate (then review ``git diff tests/golden/algorithms``): ``python tests/algorithms/test_prism_golden.py``.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from repo_paths import EXAMPLES  # noqa: E402
from lts2smv.algorithms.load import load_product  # noqa: E402
from lts2smv.algorithms.mdp import export_prism  # noqa: E402
from lts2smv.properties import parse_property  # noqa: E402

GOLDEN = HERE.parent / "golden" / "algorithms"
LSHAPE = EXAMPLES / "lshape.json"
HEAD = 'schema = "lts2smv-algorithm/1"\nname = "{name}"\n'
THIRDS = HEAD.format(name="thirds") + 'scheduler = "uniform"\n[robots.default]\ninitial = "a"\n[robots.default.modes]\n' \
    'a = ["when sees any -> cw 1/3 goto b | ccw 2/3", "when true -> stay goto b"]\nb = ["when true -> ccw goto a"]\n'
CASES = {
    "lshape_random_walk": EXAMPLES / "algorithms" / "random_walk.toml",
    "lshape_bounce": EXAMPLES / "algorithms" / "bounce.toml",
    "lshape_thirds_uniform": THIRDS,
}


def export_case(name: str, folder: Path) -> list[Path]:
    alg = CASES[name]
    if isinstance(alg, str):
        path = folder / f"{name}.toml"
        path.write_text(alg)
        alg = path
    loaded = load_product(LSHAPE, alg, use_cache=False)
    props = [parse_property("G connectivity", "ltl", loaded.lts.propositions)]
    return sorted(export_prism(loaded.product, folder / name, props, loaded.lts))


@pytest.mark.parametrize("name", sorted(CASES))
def test_prism_explicit_files_match_the_golden_files(tmp_path, name):
    written = export_case(name, tmp_path)
    assert [p.suffix for p in written] == [".lab", ".props", ".sta", ".tra"]
    for path in written:
        assert path.read_bytes() == (GOLDEN / path.name).read_bytes(), path.name


if __name__ == "__main__":
    import tempfile

    GOLDEN.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for case in CASES:
            for p in export_case(case, Path(tmp)):
                (GOLDEN / p.name).write_bytes(p.read_bytes())
                print(GOLDEN / p.name)


class _Labels:
    """Just what the .lab writer reads."""

    def __init__(self, labels, initial):
        self.labels, self.initial, self.num_states = labels, initial, len(labels)


@pytest.mark.parametrize("width,initial", [(3, 0), (5, 7), (70, 3)])
def test_lab_lines_equal_the_per_state_definition(width, initial):
    """Random labels with empty rows, an unlabelled initial state and > 62 propositions, against the
    .lab definition written out state by state."""
    import numpy as np

    from lts2smv.algorithms.mdp import _lab_lines

    rng = np.random.default_rng(width)
    labels = rng.random((200_000 if width == 3 else 3000, width)) < 0.3
    labels[initial] = False
    want = []
    for s in range(len(labels)):
        ids = ([0] if s == initial else []) + [p + 1 for p in range(width) if labels[s, p]]
        if ids:
            want.append(f"{s}: {' '.join(map(str, ids))}\n")
    assert "".join(_lab_lines(_Labels(labels, initial))) == "".join(want)
