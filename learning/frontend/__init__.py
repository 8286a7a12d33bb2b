"""The geometry front-end: views of a door in, its keypoints and geometry out.

A reader of the door's geometry trained on what the renderer knows (the keypoint labels of
:mod:`doors.data.keypoints` and the doors' parameters), not on interactions: simulator
supervision the paper's setting does not have, as a robot gets it from a detector trained in
simulation (DOPE, Tremblay et al., 2018). Only the models named for it (``ssnp-geo``, ``ns-geo``,
``probe-geo``) use it. Train one with ``python -m learning.frontend``; use it with::

    from learning.frontend import load_reader
    reader = load_reader("runs/frontend_s0")
    reading = reader.read(images)          # uint8 (B, m, 64, 64, 3) or (m, 64, 64, 3)
    reading.keypoints                      # (B, m, 5, 2) (column, row) [pixels]
    reading.visible                        # (B, m, 5) probability of each keypoint's visibility
    reading.geometry["handle_offset"]      # (B,) [m], and every name of GEOMETRY
                                           # (MIXED_GEOMETRY on a store with sliders)

The networks are in :mod:`learning.frontend.model`, training and its report in
:mod:`learning.frontend.train`, the reader in :mod:`learning.frontend.reader`. The names that
need torch are imported on first use (PEP 562), so that ``python -m learning.frontend`` can say
in one line that the ``learning`` extra is missing.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from doors.data.keypoints import KEYPOINTS
from doors.lazy import lazy_getattr

if TYPE_CHECKING:
    from learning.frontend.model import GEOMETRY, MIXED_GEOMETRY, geometry_names
    from learning.frontend.reader import (
        GeometryReader,
        GeometryReading,
        load_frontend,
        load_reader,
    )

__all__ = [
    "GEOMETRY",
    "KEYPOINTS",
    "MIXED_GEOMETRY",
    "GeometryReader",
    "GeometryReading",
    "load_frontend",
    "geometry_names",
    "load_reader",
]

_LAZY = {
    "GEOMETRY": "learning.frontend.model",
    "MIXED_GEOMETRY": "learning.frontend.model",
    "geometry_names": "learning.frontend.model",
    "GeometryReader": "learning.frontend.reader",
    "GeometryReading": "learning.frontend.reader",
    "load_frontend": "learning.frontend.reader",
    "load_reader": "learning.frontend.reader",
}

__getattr__ = lazy_getattr(__name__, _LAZY)
