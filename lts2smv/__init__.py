"""lts2smv: exact discrete state spaces of robots moving on a polygon boundary."""
from lts2smv.lts import LTS, read_lts, write_json, write_npz

__all__ = ["LTS", "read_lts", "write_json", "write_npz"]
__version__ = "0.1.0"
