"""Controller synthesis on the free LTS: goals, the exact two-player game, the algorithm file."""
