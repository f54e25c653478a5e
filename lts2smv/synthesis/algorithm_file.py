"""A strategy as a central-controller algorithm file (schema lts2smv-algorithm/1, TOML), and the
winning region as JSON; both deterministic text (sorted by state number, no timestamps)."""
from __future__ import annotations

import json

import numpy as np

from lts2smv.lts import LTS
from lts2smv.properties import display
from lts2smv.synthesis.strategy import Strategy, reachable_under

ALGORITHM_SCHEMA = "lts2smv-algorithm/1"
WINNING_SCHEMA = "lts2smv-winning/1"
MODE = "run"


def _basic(text: str) -> str:
    """A TOML basic string (JSON's escapes are a subset of TOML's; 7-bit ASCII)."""
    return json.dumps(text, ensure_ascii=True)


def _literal(text: str) -> str:
    """A TOML literal string when possible (no quote escaping needed for rule text), else basic."""
    if "'" not in text and all(" " <= ch <= "~" for ch in text):
        return f"'{text}'"
    return _basic(text)


def move_words(lts: LTS) -> dict[int, str]:
    """LTS action index -> ``robot move`` as a central-controller rule writes it."""
    words = {}
    for robot in lts.names:
        for move in ("cw", "ccw"):
            if f"{robot}_{move}" in lts.actions:
                words[lts.actions.index(f"{robot}_{move}")] = f"{robot} {move}"
    return words


def _comment(text: str) -> str:
    return "".join(ch if " " <= ch <= "~" else "?" for ch in text)


def _description(lts: LTS, goal, source: str, winning: int, visited: int, fair: bool) -> str:
    lines = [
        "Central controller over the global state, written by lts2smv synthesize: it is not a local",
        "algorithm; it sees the whole boundary sequence and picks which robot moves and where.",
        f"Goal: {goal.text} (parsed: {display(goal.prop.formula)}), for {source}.",
        "Sure winning: the move of each rule achieves the goal whatever first exit the geometry takes.",
    ]
    if fair:
        lines.append("Fair: every robot also moves infinitely often; the mode is the next obligation "
                     "(want_goal: the G F target, want_<robot>: a move of that robot).")
    lines.append(f"The goal can be forced from {winning} of {lts.num_states} free states; "
                 f"this controller visits {visited} (state, mode) pairs." if fair else
                 f"The goal can be forced from {winning} of {lts.num_states} free states; "
                 f"this controller visits {visited} of them.")
    return "\n".join(lines)


def central_file(lts: LTS, goal, name: str, description: str, modes: list[tuple[str, list[tuple[int, int, str | None]]]]) -> str:
    """TOML of a central controller: per mode, one rule per (state, action, next mode or None)."""
    words = move_words(lts)
    lines = [
        f"# {_comment('lts2smv synthesize --goal ' + goal.text)}",
        "# central controller (kind = \"central\"): one rule per reachable state, named by its sequence",
        f"schema = {_basic(ALGORITHM_SCHEMA)}",
        f"name = {_basic(name)}",
        'kind = "central"',
        f"description = {_basic(description)}",
        "",
        "[central]",
        f"initial = {_basic(modes[0][0])}",
        "",
        "[central.modes]",
    ]
    for mode, rules in modes:
        lines.append(f"{mode} = [")
        for s, a, nxt in rules:
            labels = " ".join(lts.state_labels(s)) or "no labels"
            lines.append(f"  # state {s}: {_comment(labels)}")
            rule = f'when at "{" ".join(lts.sequences[s])}" -> {words[a]}' + (f" goto {nxt}" if nxt and nxt != mode else "")
            lines.append(f"  {_literal(rule)},")
        lines.append("  # any other state: the goal is already met there, or cannot be forced any more")
        lines.append("  'when true -> halt',")
        lines.append("]")
    return "\n".join(lines) + "\n"


def algorithm_text(lts: LTS, strategy: Strategy, name: str, source: str) -> str:
    """The TOML algorithm file: one rule per state the strategy can reach, then ``halt``."""
    reach = reachable_under(lts, strategy)
    states = np.flatnonzero(reach & (strategy.action >= 0)).tolist()
    description = _description(lts, strategy.goal, source, int(strategy.winning.sum()), len(states), fair=False)
    rules = [(s, int(strategy.action[s]), None) for s in states]
    return central_file(lts, strategy.goal, name, description, [(MODE, rules)])


def fair_mode_names(lts: LTS) -> list[str]:
    return ["want_goal", *(f"want_{r}" for r in lts.names)]


def fair_algorithm_text(lts: LTS, strategy, name: str, source: str) -> str:
    """The fair strategy's file: mode j = the next obligation; rules only for visited pairs."""
    from lts2smv.synthesis.fair import reachable_fair

    layers = strategy.layers
    names = fair_mode_names(lts)
    visited = np.flatnonzero(reachable_fair(lts, strategy) & (strategy.action >= 0))
    modes = []
    for j in range(layers):
        here = visited[visited % layers == j]
        modes.append((names[j], [(int(e // layers), int(strategy.action[e]), names[int(strategy.next_layer[e])]) for e in here.tolist()]))
    description = _description(lts, strategy.goal, source, int(strategy.free_winning().sum()), len(visited), fair=True)
    return central_file(lts, strategy.goal, name, description, modes)


def winning_json(lts: LTS, strategy, source: str, fair: bool = False) -> str:
    """The winning region (free states; for a fair strategy: with the counter at its start),
    one state per line: id and sequence."""
    winning = strategy.free_winning() if fair else strategy.winning
    states = np.flatnonzero(winning).tolist()
    head = {
        "schema": WINNING_SCHEMA,
        "system": source,
        "goal": strategy.goal.text,
        "fair": fair,
        "initial_wins": strategy.wins,
        "num_states": lts.num_states,
        "num_winning": len(states),
    }
    dump = lambda obj: json.dumps(obj, separators=(",", ":"), ensure_ascii=True, sort_keys=True)
    rows = [dump({"id": s, "sequence": " ".join(lts.sequences[s])}) for s in states]
    body = ",\n".join(rows)
    return dump(head)[:-1] + ',"winning":[\n' + body + ("\n" if rows else "") + "]}\n"
