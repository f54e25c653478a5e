"""`python -m lts2smv`: the console entry point."""
from lts2smv.cli import app

app(prog_name="lts2smv")
