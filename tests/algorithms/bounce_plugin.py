"""The bounce algorithm of examples/algorithms/bounce.toml as a Python controller class (test plugin)."""


class Bounce:
    def __init__(self, robot, names):
        self.robot, self.names = robot, names

    def modes(self):
        return ["forward", "backward"]

    def initial_mode(self):
        return "forward"

    def choices(self, mode, obs):
        sees_all = len(obs.sees) == len(self.names) - 1
        if mode == "forward":
            return [("cw", "forward", None)] if sees_all else [("ccw", "backward", None)]
        return [("ccw", "backward", None)] if sees_all else [("cw", "forward", None)]


class Broken(Bounce):
    def choices(self, mode, obs):
        return [("jump", mode, None)]
