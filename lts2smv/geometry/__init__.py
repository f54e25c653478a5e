"""Exact geometry: rational predicates, windows, quadratic and Moebius numbers."""
