"""One error hierarchy for the door package.

Callers catch :class:`DoorError` for anything this package raises on purpose, or a specific
subclass for what they can handle. The convention, the same in ``planning`` and ``learning``
(docs/conventions.md): one base per package deriving from ``Exception``, every class in the
package's ``errors.py``, and the errors about a bad value (:class:`InvalidDoorParams`,
:class:`InvalidName`, :class:`InvalidConfig`, :class:`DatasetError`) also ``ValueError``, so that
code written against plain Python conventions keeps working. :class:`UnknownPreset` is the one
error for an unknown preset, wherever it is checked. :class:`MissingExtra` (from :func:`require`)
says which ``pip install 'ssnp-doors[extra]'`` brings a missing dependency.
"""

from __future__ import annotations

import importlib
from types import ModuleType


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
    """The preset name is not one of :data:`doors.PRESETS` (of :data:`doors.SLIDER_PRESETS`,
    for a slider)."""

    def __init__(self, name: str, known: tuple[str, ...]):
        super().__init__("preset", f"unknown preset {name!r} (known: {', '.join(known)})")


class InvalidSliderParams(InvalidDoorParams):
    """A slider parameter (:class:`doors.SliderParams`) is missing, out of range or inconsistent:
    an ``InvalidDoorParams``, so code that catches a bad door's parameters catches a slider's."""


class UnknownMechanism(InvalidDoorParams):
    """The mechanism kind is not one of :data:`doors.MECHANISMS`."""

    def __init__(self, name: object, known: tuple[str, ...]):
        super().__init__("mechanism", f"unknown mechanism {name!r} (known: {', '.join(known)})")


class URDFGenerationError(DoorError):
    """The URDF template could not be found or rendered."""


class InvalidName(URDFGenerationError, ValueError):
    """The robot (MJCF: model) name of a URDF is not an XML name (``doors.urdf.is_xml_name``)."""

    def __init__(self, name: object):
        self.value = name
        super().__init__(
            f"name {name!r} is not an XML name (a letter, '_' or ':' first, then also digits, "
            "'-' and '.'; no spaces, quotes or '<&>')"
        )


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
    """A block of a store cannot be decoded or no longer matches its digest
    (:mod:`doors.data.integrity`).

    ``store``, ``split`` and ``block`` name it; the message ends with the repair command.
    """

    def __init__(self, store: object, split: str, block: int, reason: str):
        self.store, self.split, self.block = str(store), split, int(block)
        super().__init__(
            f"{store}: {split} block {block} is damaged ({reason}); repair it with "
            f"python -m doors.generate --out {store} --resume --repair"
        )


class MissingExtra(DoorError, ImportError):
    """A module this feature needs is not installed: the message names the extra that brings it.

    ``module`` is the missing module, ``extra`` the ``ssnp-doors`` extra that installs it. Also an
    ``ImportError``, so code that guards optional imports in the usual way keeps working.
    """

    def __init__(self, module: str, extra: str):
        self.module, self.extra = module, extra
        super().__init__(
            f"{module} is not installed; install it with: pip install 'ssnp-doors[{extra}]'",
            name=module,
        )


def require(module: str, extra: str) -> ModuleType:
    """Import ``module``, or raise :class:`MissingExtra` naming the ``extra`` that installs it.

    Only the absence of ``module`` itself (or of its top-level package) is translated; a module
    that is installed but fails to import raises its own error.
    """
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as error:
        if error.name is None or not (module + ".").startswith(error.name + "."):
            raise
        raise MissingExtra(module, extra) from None


class EngineError(DoorError):
    """An engine (doors.engine) could not run the work it was given."""


class EngineUnavailable(EngineError):
    """The engine asked for cannot start: Ray is not installed, or its cluster is unreachable."""


class TaskFailed(EngineError):
    """A unit of work kept failing on the Ray engine, after its retries; the message names it."""

    exit_status = 1
    """The exit status for it (doors.cli.reports_errors): the work, not the flags, failed."""
