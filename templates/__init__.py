"""Jinja templates of the exporters (package data, loaded by lts2smv.exporting.render)."""
