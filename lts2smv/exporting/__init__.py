"""From an LTS to checker input files: one module per format family, identifiers, templates."""
