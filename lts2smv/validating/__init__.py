"""Independent exact geometry that samples configurations and checks an LTS against them."""
