"""The error hierarchy of the planning package.

Every error is a ``ValueError`` so that callers that only know "bad input" can catch that,
while callers that care can catch the specific class.
"""

from __future__ import annotations


class PlanningError(ValueError):
    """Base class of every error raised by ``planning``."""


class ActionError(PlanningError):
    """An action array has the wrong shape, a non-finite entry, or a value out of bounds."""


class PresetError(PlanningError):
    """An unknown preset name was given."""


class PlannerError(PlanningError):
    """Ruckig refused the trajectory (invalid limits or targets), or the limits are invalid."""


class ContactError(PlanningError):
    """Contact-model parameters (grasp tolerance, friction coefficient) are invalid."""
