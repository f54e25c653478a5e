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


def algorithm_text(lts: LTS, strategy: Strategy, name: str, source: str) -> str:
    """The TOML algorithm file: one rule per state the strategy can reach, then ``halt``."""
    words = move_words(lts)
    reach = reachable_under(lts, strategy)
    states = np.flatnonzero(reach & (strategy.action >= 0)).tolist()
    goal = display(strategy.goal.prop.formula)
    description = "\n".join([
        "Central controller over the global state, written by lts2smv synthesize: it is not a local",
        "algorithm; it sees the whole boundary sequence and picks which robot moves and where.",
        f"Goal: {strategy.goal.text} (parsed: {goal}), for {source}.",
        "Sure winning: the move of each rule achieves the goal whatever first exit the geometry takes.",
        f"The goal can be forced from {int(strategy.winning.sum())} of {lts.num_states} free states; "
        f"this controller visits {len(states)} of them.",
    ])
    lines = [
        f"# {_comment('lts2smv synthesize --goal ' + strategy.goal.text)}",
        f"# central controller (kind = \"central\"): one rule per reachable state, named by its sequence",
        f"schema = {_basic(ALGORITHM_SCHEMA)}",
        f"name = {_basic(name)}",
        'kind = "central"',
        f"description = {_basic(description)}",
        "",
        "[central]",
        f"initial = {_basic(MODE)}",
        "",
        "[central.modes]",
        f"{MODE} = [",
    ]
    for s in states:
        labels = " ".join(lts.state_labels(s)) or "no labels"
        lines.append(f"  # state {s}: {_comment(labels)}")
        rule = f'when at "{" ".join(lts.sequences[s])}" -> {words[int(strategy.action[s])]}'
        lines.append(f"  {_literal(rule)},")
    lines.append("  # any other state: the goal is already met there, or cannot be forced any more")
    lines.append("  'when true -> halt',")
    lines.append("]")
    return "\n".join(lines) + "\n"


def winning_json(lts: LTS, strategy: Strategy, source: str) -> str:
    """The winning region, one state per line: id and sequence."""
    states = np.flatnonzero(strategy.winning).tolist()
    head = {
        "schema": WINNING_SCHEMA,
        "system": source,
        "goal": strategy.goal.text,
        "initial_wins": strategy.wins,
        "num_states": lts.num_states,
        "num_winning": len(states),
    }
    dump = lambda obj: json.dumps(obj, separators=(",", ":"), ensure_ascii=True, sort_keys=True)
    rows = [dump({"id": s, "sequence": " ".join(lts.sequences[s])}) for s in states]
    body = ",\n".join(rows)
    return dump(head)[:-1] + ',"winning":[\n' + body + ("\n" if rows else "") + "]}\n"
