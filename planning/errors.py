"""The error hierarchy of the planning package (the convention is in docs/conventions.md).

:class:`PlanningError` is the base of every error ``planning`` raises on purpose; the errors
about a bad value (an action, a limit, a contact parameter) are also ``ValueError``, so callers
that only know "bad input" can catch that. An unknown preset raises the one error the project
has for it, :class:`doors.errors.UnknownPreset` (also a ``ValueError``).
"""

from __future__ import annotations


class PlanningError(Exception):
    """Base class of every error raised on purpose by ``planning``."""


class ActionError(PlanningError, ValueError):
    """An action array has the wrong shape, a non-finite entry, or a value out of bounds."""


class PlannerError(PlanningError, ValueError):
    """Ruckig refused the trajectory (invalid limits or targets), or the limits are invalid."""


class ContactError(PlanningError, ValueError):
    """Contact-model parameters (grasp tolerance, friction coefficient) are invalid."""


class PhysicsSetupError(PlanningError, RuntimeError):
    """PyBullet's door disagrees with the planned path (the path must start at the grasp point)."""


class EngineRunError(PlanningError, RuntimeError):
    """A physics engine's run of a try failed (an unstable simulation, a NaN): the message names
    the door and the action."""


class UnknownExecutor(PlanningError, ValueError):
    """An executor name that ``planning.executors.EXECUTORS`` does not hold."""
