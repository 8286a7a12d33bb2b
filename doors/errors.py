"""One error hierarchy for the door package.

Callers catch :class:`DoorError` for anything this package raises on purpose, or a specific
subclass for what they can handle. :class:`InvalidDoorParams` is also a ``ValueError`` so that code
written against plain Python conventions keeps working.
"""


class DoorError(Exception):
    """Base class of every error raised on purpose by :mod:`doors`."""


class InvalidDoorParams(DoorError, ValueError):
    """A door parameter is missing, non-finite, out of range or inconsistent with another.

    ``field`` names the offending parameter (or ``"preset"``), ``reason`` says what is wrong.
    """

    def __init__(self, field: str, reason: str):
        self.field = field
        self.reason = reason
        super().__init__(f"{field}: {reason}")


class UnknownPreset(InvalidDoorParams):
    """The preset name is not one of :data:`doors.PRESETS`."""

    def __init__(self, name: str, known: tuple[str, ...]):
        super().__init__("preset", f"unknown preset {name!r} (known: {', '.join(known)})")


class URDFGenerationError(DoorError):
    """The URDF template could not be found or rendered."""


class KinematicsError(DoorError):
    """Pinocchio could not build the door model, or a query was malformed."""


class DatasetError(DoorError, ValueError):
    """The path is not a complete door store of the expected schema, or an argument is bad."""


class DamagedStore(DatasetError):
    """A block of a store cannot be decoded or no longer matches its digest (doors.integrity).

    ``store``, ``split`` and ``block`` name it; the message ends with the repair command.
    """

    def __init__(self, store: object, split: str, block: int, reason: str):
        self.store, self.split, self.block = str(store), split, int(block)
        super().__init__(
            f"{store}: {split} block {block} is damaged ({reason}); repair it with "
            f"python -m doors.generate --out {store} --resume --repair"
        )


class EngineError(DoorError):
    """An engine (doors.engine) could not run the work it was given."""


class EngineUnavailable(EngineError):
    """The engine asked for cannot start: Ray is not installed, or its cluster is unreachable."""


class TaskFailed(EngineError):
    """A unit of work kept failing on the Ray engine, after its retries; the message names it."""
