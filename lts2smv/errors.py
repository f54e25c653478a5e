"""The project's exceptions: every message names the file, the item and the fix."""


class Lts2SmvError(Exception):
    """Base class of all user-facing errors; the CLI prints the message and exits 2."""


class InputError(Lts2SmvError):
    """A robot system or LTS file is malformed or describes a non-generic configuration."""


class PropertyError(Lts2SmvError):
    """A temporal-logic property does not parse or names an unknown proposition."""


class CheckerError(Lts2SmvError):
    """An external model checker is missing or failed."""


class ExportError(Lts2SmvError):
    """A model cannot be written in the requested format."""


class NotGenericError(InputError):
    """A robot stands exactly on an event point."""


class CoveringUndeterminedError(Lts2SmvError):
    """Covering differs between configurations of one state (three windows turn concurrent)."""


class ShardError(Lts2SmvError):
    """A sharded build cannot run or complete: bad options, a cluster out of reach, a failed or foreign shard."""
