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


class RenderError(DoorError):
    """The renderer could not be created, or a render request (or a camera) is malformed."""


class KinematicsError(DoorError):
    """Pinocchio could not build the door model, or a query was malformed."""


class GenerateError(DoorError):
    """A bad generator configuration, or an output path that cannot be used as asked."""


class InvalidConfig(GenerateError, ValueError):
    """A generator configuration value is out of range; ``field`` names it."""

    def __init__(self, field: str, reason: str):
        self.field = field
        self.reason = reason
        super().__init__(f"{field}: {reason}")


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


class MissingExtra(DoorError, ImportError):
    """A feature needs an optional dependency group (a pip extra) that is not installed.

    ``extra`` names the group; the message ends with the install command.
    """

    def __init__(self, feature: str, extra: str):
        self.extra = extra
        install = f"pip install 'ssnp-doors[{extra}]'"
        super().__init__(f"{feature} needs the '{extra}' extra: install it with: {install}")
