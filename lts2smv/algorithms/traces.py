"""Counterexample traces of a product: each step also names every robot's (or the central) mode."""
from __future__ import annotations

from lts2smv.algorithms.product import Product


def step_modes(product: Product, state: int) -> dict[str, str]:
    names = product.names
    return {(names[c.robot] if c.robot is not None else "central"): m
            for c, m in zip(product.components, product.mode_names(state))}


def add_modes(product: Product, records: list[dict]) -> list[dict]:
    """Copies of the trace records with ``"modes": {robot: mode}`` in every step."""
    out = []
    for rec in records:
        steps = [dict(step, modes=step_modes(product, step["state"])) for step in rec["steps"]]
        out.append(dict(rec, steps=steps, algorithm=product.algorithm.name))
    return out
