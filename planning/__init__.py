"""Door-opening actions, the Ruckig arc planner and the slip/jam contact model.

Quick start::

    import numpy as np
    import doors, planning

    params = doors.DoorParams.sample(np.random.default_rng(3), preset="busybox")
    actions = planning.ActionSpace("busybox").sample(np.random.default_rng(0), 100)
    planning.rewards(params, actions)                              # (100,) [m]
    planning.rollout(params, planning.optimal_action(params)).outcome  # "completed"

Note that ``planning.rollout`` is the function; the module of the same name (and of the
``python -m planning.rollout`` CLI) is ``sys.modules["planning.rollout"]``.
"""

import warnings

# ``python -m planning.rollout`` runs the module as __main__ after this package has imported it
# (to export the ``rollout`` function under the same name); runpy warns about that, harmlessly.
warnings.filterwarnings(
    "ignore", message="'planning.rollout' found in sys.modules", category=RuntimeWarning
)

from planning.actions import ActionSpace, optimal_action  # noqa: E402
from planning.contact import OUTCOMES, ContactModel  # noqa: E402
from planning.errors import (  # noqa: E402
    ActionError,
    ContactError,
    PlannerError,
    PlanningError,
    PresetError,
)
from planning.planner import GripperLimits  # noqa: E402
from planning.rollout import Rollout, rewards, rollout  # noqa: E402

__all__ = [
    "OUTCOMES",
    "ActionError",
    "ActionSpace",
    "ContactError",
    "ContactModel",
    "GripperLimits",
    "PlannerError",
    "PlanningError",
    "PresetError",
    "Rollout",
    "optimal_action",
    "rewards",
    "rollout",
]
