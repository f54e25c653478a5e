"""lts2smv: exact discrete state spaces of robots moving on a polygon boundary.

The names below are the public API; everything else lives in subpackages named after the
pipeline stage they implement (geometry, abstraction, exporting, checking, validating, pictures, cli).
"""
from lts2smv.api import build_lts, check, count_states, draw, export, load_system, properties_of, validate
from lts2smv.errors import CheckerError, CoveringUndeterminedError, ExportError, InputError, Lts2SmvError, NotGenericError, PropertyError
from lts2smv.lts import LTS, read_lts
from lts2smv.lts_writers import write_json, write_npz
from lts2smv.system import RobotSystem, parse_system

__all__ = [
    "LTS", "RobotSystem",
    "load_system", "parse_system", "build_lts", "count_states", "properties_of", "export", "check", "validate", "draw",
    "read_lts", "write_json", "write_npz",
    "Lts2SmvError", "InputError", "NotGenericError", "PropertyError", "CheckerError", "ExportError", "CoveringUndeterminedError",
]
__version__ = "0.1.0"
