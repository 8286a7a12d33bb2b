"""Door-opening actions, the Ruckig arc planner and the slip/jam contact model.

Quick start::

    import numpy as np
    import doors, planning

    params = doors.DoorParams.sample(np.random.default_rng(3), preset="busybox")
    actions = planning.ActionSpace("busybox").sample(np.random.default_rng(0), 100)
    planning.rewards(params, actions)                              # (100,) [m]
    planning.rollout(params, planning.optimal_action(params)).outcome  # "completed"

Note that ``planning.rollout`` is the function; the package of the same name (whose
``__main__.py`` is the ``python -m planning.rollout`` CLI) is ``sys.modules["planning.rollout"]``.
"""

from planning.actions import ActionSpace, optimal_action
from planning.contact import OUTCOMES, ContactModel
from planning.errors import ActionError, ContactError, PlannerError, PlanningError
from planning.planner import GripperLimits
from planning.rollout import Rollout, rewards, rollout

__all__ = [
    "OUTCOMES",
    "ActionError",
    "ActionSpace",
    "ContactError",
    "ContactModel",
    "GripperLimits",
    "PlannerError",
    "PlanningError",
    "Rollout",
    "optimal_action",
    "rewards",
    "rollout",
]
