"""From a robot system to its abstract states: events, walker, labels, policies, build, count."""
