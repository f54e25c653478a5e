"""The repository's folders, so that tests pass from any working directory."""
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
POLYGONS = ROOT / "benchmarks" / "polygons"
