"""Adaptive deployment: choose actions on new doors one interaction at a time, with the model.

``python -m learning.adapt --run RUN --data DIR [--strategy greedy ucb thompson random]``.

For each test door the robot first sees only the door's images. At every step it draws fresh
candidate actions (``planning.ActionSpace(preset).sample``), picks one with a strategy, executes
it in the simulator (``planning.rewards``) and adds (action, reward) to the model's context:

* ``greedy``: the highest predicted mean;
* ``ucb``: the highest ``mean + beta * std`` (``std`` as ``predict`` returns it);
* ``thompson``: the highest reward of one sample of the model's predictive distribution
  (``sample``, which draws the action latent ``c_a`` of the latent NP);
* ``random``: a uniformly random candidate, the model-free reference.

Per step we report the regret of the executed action against the door's true optimum,
``(r_opt - r) / r_opt`` with ``r_opt`` from ``test/optimal_reward`` (the "simple regret" of the
step), the best regret so far, and the cumulative reward [m]. As in Moses et al., "Visual
Prediction of Priors for Articulated Object Interaction" (ICRA 2020), we also report the number
of interactions until an executed action first has regret below ``threshold`` (0.05): median and
quartiles over doors, a door that never gets there within ``cap`` (100) attempts counting as
``cap``. Doors keep interacting past ``--steps`` until they succeed or reach the cap, so the
median is not cut short by the length of the reported curves. Candidates are drawn from a
random stream that depends only on the seed and the step, so every strategy faces the same
candidate sets (common random numbers). Contexts grow past the 10 actions of training when a
door needs more than 10 interactions; the set encoders' mean-pooling accepts any size.

One job per module: ``config`` (:class:`AdaptConfig`, the strategies), ``loop`` (the
deployment loop), ``store`` (the test doors, the run opened on them, the files written) and
``__main__`` (the command line). The statistics are :mod:`learning.metrics`', the figure and
tables :mod:`learning.report.adapt`'s. The names below need torch (the ``learning`` extra)
and are imported on first use (PEP 562), so that ``python -m learning.adapt`` can say in one
line that the extra is missing.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from doors.lazy import lazy_getattr

if TYPE_CHECKING:  # for type checkers and editors; at run time see __getattr__ below
    from learning.adapt.config import DEFAULTS, RESIDUALS, AdaptConfig
    from learning.adapt.loop import (
        Doors,
        Episodes,
        Sampler,
        Simulator,
        choose,
        deploy,
        next_action,
        run_episodes,
    )
    from learning.adapt.record import DOOR_FIELDS, adapt_run, door_table
    from learning.adapt.store import (
        adapt_run_dir,
        doors_preset,
        load_test_doors,
    )
    from learning.strategies import DEFAULT_STRATEGY, MOSES_REFERENCE, STRATEGIES

__all__ = [
    "AdaptConfig",
    "DEFAULTS",
    "DEFAULT_STRATEGY",
    "DOOR_FIELDS",
    "Doors",
    "Episodes",
    "MOSES_REFERENCE",
    "RESIDUALS",
    "STRATEGIES",
    "Sampler",
    "Simulator",
    "adapt_run",
    "adapt_run_dir",
    "choose",
    "deploy",
    "door_table",
    "doors_preset",
    "load_test_doors",
    "next_action",
    "run_episodes",
]

_LAZY = {
    "DEFAULT_STRATEGY": "learning.strategies",
    "DEFAULTS": "learning.adapt.config",
    "MOSES_REFERENCE": "learning.strategies",
    "RESIDUALS": "learning.adapt.config",
    "STRATEGIES": "learning.strategies",
    "AdaptConfig": "learning.adapt.config",
    "DOOR_FIELDS": "learning.adapt.record",
    "Doors": "learning.adapt.loop",
    "Episodes": "learning.adapt.loop",
    "Sampler": "learning.adapt.loop",
    "Simulator": "learning.adapt.loop",
    "adapt_run": "learning.adapt.record",
    "choose": "learning.adapt.loop",
    "deploy": "learning.adapt.loop",
    "door_table": "learning.adapt.record",
    "next_action": "learning.adapt.loop",
    "run_episodes": "learning.adapt.loop",
    "adapt_run_dir": "learning.adapt.store",
    "doors_preset": "learning.adapt.store",
    "load_test_doors": "learning.adapt.store",
}
"""Each public name and its module: imported on first access."""

__getattr__ = lazy_getattr(__name__, _LAZY)
