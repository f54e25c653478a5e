"""Commands: placeholder until implemented."""
from .app import app  # noqa: F401
