"""PyBullet's misses of the same best try on ``bench.executors``' sliders, and how each ended.

    .venv/bin/python -m bench.slider_miss [--doors 30] [--actions 11] [--seed 0]

The tries of ``bench.executors.door_tries`` (the defaults: docs/results/executors/
agreement_slider.json's). A miss: PyBullet's reward of the analytic best try is below
``NEAR_BEST`` of its own best. Printed for each (its index 0-based, in the order sampled): when
PyBullet's gripper let go, the planned gripper point across and ahead of the knob then and the
carriage's displacement; when the analytic carriage stopped; PyBullet's reward of the optimum.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import planning
from bench.executors import NEAR_BEST, door_tries
from doors.cli import needs_extra, options_parser, run_cli
from doors.config_flags import from_flags
from doors.slider import SliderParams
from planning.contact import ContactModel
from planning.rollout import rollout

with needs_extra(__name__, "physics"):
    from planning.bullet import BulletDoorSim


@dataclass(frozen=True)
class Options:
    """The flags of ``python -m bench.slider_miss``."""

    doors: int = 30
    """BusyBox sliders"""
    actions: int = 11
    """random lines per slider"""
    seed: int = 0
    """sliders' and lines' seed"""


def main(argv: list[str] | None = None) -> int:
    parser = options_parser(
        Options(), prog="python -m bench.slider_miss", description=__doc__.split("\n")[0]
    )
    args = from_flags(parser, parser.parse_args(argv), Options)
    tolerance = ContactModel.for_preset("busybox").grasp_tolerance
    with BulletDoorSim() as sim:
        tries = door_tries(args.doors, args.actions, args.seed, "slider")
        for index, (params, actions) in enumerate(tries):
            assert isinstance(params, SliderParams)  # door_tries of "slider"
            best = int(np.argmax(planning.rewards(params, actions, preset="busybox")))
            plans = [rollout(params, action, preset="busybox") for action in actions]
            runs = [sim.run(params, p.times, p.gripper, tolerance) for p in plans]
            reward = np.array([run.displacement for run in runs])
            if reward[best] >= NEAR_BEST * reward.max():
                continue
            run, plan = runs[best], plans[best]
            print(
                f"slider {index}: PyBullet's reward of the analytic best try {best} is"
                f" {reward[best] / reward.max():.0%} of its own best"
            )
            if run.release_time is not None and run.release_step is not None:
                gripper = [np.interp(run.release_time, plan.times, x) for x in plan.gripper.T]
                offset = gripper - params.position(float(run.q[run.release_step]))
                ahead = float(offset @ params.axis)
                across = float(np.linalg.norm(offset - ahead * params.axis))
                print(
                    f"  let go at {run.release_time:.2f} s: the planned gripper point"
                    f" {1000 * across:.1f} mm across and {1000 * ahead:.1f} mm ahead of the"
                    f" knob, the carriage at {1000 * run.q[run.release_step]:.1f} mm"
                )
            if plan.event_time is not None:
                print(f"  the analytic carriage stops ({plan.outcome}) at {plan.event_time:.2f} s")
            print(
                f"  PyBullet's reward of the optimal action {1000 * reward[-1]:.1f} mm,"
                f" of the analytic best {1000 * reward[best]:.1f} mm"
            )
    return 0


if __name__ == "__main__":
    run_cli(main, "physics")
