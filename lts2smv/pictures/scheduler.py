"""Frames of a most likely path under an optimal scheduler: each state's witness, the modes, the chosen move."""
from __future__ import annotations

from lts2smv.errors import InputError
from lts2smv.lts import LTS
from lts2smv.system import RobotSystem
from lts2smv.algorithms.likely import LikelyPath
from lts2smv.algorithms.product import Product
from lts2smv.algorithms.traces import step_modes
from lts2smv.pictures.picture import Picture, check_on_boundary, same_polygon, witness_points
from lts2smv.pictures.traces import Trace, TraceStep, trace_frames


def arriving_text(action: str | None, moves: tuple[str, ...], prob) -> str:
    """What the scheduler chose and which of its outcomes the path takes, e.g. ``r1 -> r1 cw (p 1/2)``."""
    return f"{action} -> {' | '.join(moves)} (p {prob})"


def path_trace(system: RobotSystem, product: Product, lts: LTS, path: LikelyPath) -> Trace:
    """The path as a trace: witness positions of each product state, the move that led there, the modes."""
    if not same_polygon(lts.polygon, system):
        raise InputError(f"the product was built for another system than {system.source}")
    steps = []
    for i, step in enumerate(path.steps):
        where = f"product state {step.state}"
        robots = witness_points(lts.witnesses[step.state], where)
        check_on_boundary(robots, system, where)
        before = path.steps[i - 1] if i else None
        action = arriving_text(before.action, before.moves, before.prob) if before else None
        steps.append(TraceStep(step.state, action, robots, lts.state_labels(step.state),
                               tuple(step_modes(product, step.state).items())))
    end = "the target holds in the last frame" if path.end == "target" else "the last frame repeats an earlier state"
    return Trace(lts.names, f"most likely path under Storm's optimal scheduler for {path.query} = {path.value:.6g}; {end}",
                 tuple(steps))


def path_frames(system: RobotSystem, product: Product, lts: LTS, path: LikelyPath) -> tuple[tuple[Picture, ...], str]:
    """(one frame per path state, the heading)."""
    trace = path_trace(system, product, lts, path)
    return trace_frames(system, trace), trace.heading
