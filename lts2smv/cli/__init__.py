"""Console entry point: importing the command modules registers their commands on ``app``."""
from lts2smv.cli.app import app
from lts2smv.cli import core, models, show, synthesize, validate  # noqa: F401  (registration)

__all__ = ["app"]
