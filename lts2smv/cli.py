"""Console entry point: importing the command modules registers their commands on ``app``."""
from .app import app
from . import cli_core, cli_models, cli_show, cli_synthesize, cli_validate  # noqa: F401  (registration)

__all__ = ["app"]
