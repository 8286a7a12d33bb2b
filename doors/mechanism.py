"""The mechanism kinds, and the one place that maps a kind's name to its parameter class.

``Mechanism`` is the union of the parameter records (:class:`doors.DoorParams`,
:class:`doors.SliderParams`); code that takes either asks :func:`mechanism_kind` which it holds.
Nothing outside ``doors`` tests a mechanism's name: it goes through this table.
"""

from __future__ import annotations

from typing import Any, TypeAlias

import numpy as np

from doors.errors import UnknownMechanism
from doors.params import PRESETS, DoorParams
from doors.slider import SLIDER_PRESETS, SliderParams

Mechanism: TypeAlias = DoorParams | SliderParams
"""The parameters of one articulated mechanism of any kind."""

MECHANISM_CLASSES: dict[str, type[DoorParams] | type[SliderParams]] = {
    "door": DoorParams,
    "slider": SliderParams,
}
"""Each kind's parameter record, by the kind's name."""
MECHANISMS = tuple(MECHANISM_CLASSES)
"""The kinds: ``door`` (revolute) and ``slider`` (prismatic)."""
MECHANISM_PRESETS: dict[str, tuple[str, ...]] = {
    "door": tuple(PRESETS),
    "slider": tuple(SLIDER_PRESETS),
}
"""The presets each kind can be sampled from."""


def check_mechanism(kind: object) -> str:
    """``kind`` if it is one of :data:`MECHANISMS`, else :class:`UnknownMechanism`."""
    if kind not in MECHANISM_CLASSES:
        raise UnknownMechanism(kind, MECHANISMS)
    return str(kind)


def mechanism_kind(params: Mechanism) -> str:
    """The kind of the record ``params`` (``"door"`` or ``"slider"``); a TypeError for anything
    else."""
    for kind, cls in MECHANISM_CLASSES.items():
        if isinstance(params, cls):
            return kind
    raise TypeError(f"expected DoorParams or SliderParams, got {type(params).__name__}")


def mechanism_class(kind: str) -> type[DoorParams] | type[SliderParams]:
    """The parameter record of ``kind``."""
    return MECHANISM_CLASSES[check_mechanism(kind)]


def sample_mechanism(kind: str, rng: np.random.Generator, preset: str = "busybox") -> Mechanism:
    """Draw a mechanism of ``kind`` from ``preset``'s distribution for that kind."""
    return mechanism_class(kind).sample(rng, preset)


def mechanism_from_dict(kind: str, data: dict[str, Any]) -> Mechanism:
    """The record of ``kind`` from its ``to_dict`` output."""
    return mechanism_class(kind).from_dict(data)
