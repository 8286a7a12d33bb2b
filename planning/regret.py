"""How far an executed action falls short of the mechanism's optimum: the regret, and when a door
counts as opened. One home for both, read by ``learning.adapt`` and the gymnasium environments
(``doors.env``)."""

from __future__ import annotations

import numpy as np

OPENED_REGRET = 0.05
"""A try whose regret is below this opens the door: it moved the handle to within 5 % of what
the optimum does (Moses et al., ICRA 2020, count the tries until then)."""
TRY_CAP = 100
"""The most tries a robot gets on one door (an unsolved door counts as this many)."""


def regret_against(optimum: np.ndarray, reward: np.ndarray) -> np.ndarray:
    """``(r* - r) / r*`` elementwise, 0 where the optimum ``r*`` is not positive (every choice
    is then optimal); negative where ``r`` beats ``r*``."""
    return np.where(optimum > 0, (optimum - reward) / np.where(optimum > 0, optimum, 1.0), 0.0)
