"""The simulator as gymnasium environments (the ``gym`` extra): a policy opens a new door try by
try, seeing its passive views (RGB, and on request depth and segmentation) and its tries so far.

Importing this package registers the environments with gymnasium::

    import gymnasium, doors.env
    env = gymnasium.make("ssnp_doors/OpenDoor-v0")                     # analytic model, busybox
    env = gymnasium.make("ssnp_doors/OpenDoor-v0", executor="pybullet")
    env = gymnasium.make("doors.env:ssnp_doors/OpenSlider-v0")          # imports doors.env itself
    envs = gymnasium.make_vec("ssnp_doors/OpenDoor-v0", num_envs=256,
                              vectorization_mode="vector_entry_point")  # the native vector env

- ``ssnp_doors/OpenDoor-v0``: doors, tried with arcs (``(psi, radius, goal)``);
- ``ssnp_doors/OpenSlider-v0``: sliders, tried with lines (``(psi, radius, goal, primitive)``;
  ``primitives=("arc", "line")`` lets a policy try the wrong one);
- ``ssnp_doors/OpenMechanism-v0``: a door or a slider, drawn per episode, with both primitives.

Every keyword of :class:`~doors.env.env.OpenDoorEnv` passes through ``gymnasium.make``. The
contract (observation, action, reward, termination, the optimum): docs/env.md.
"""

from __future__ import annotations

from doors.cli import needs_extra

with needs_extra(__name__, "gym"):
    import gymnasium

    from doors.env.env import OpenDoorEnv, nearest_valid
    from doors.env.vector import OpenDoorVectorEnv

NAMESPACE = "ssnp_doors"
ENV_IDS: dict[str, dict] = {
    f"{NAMESPACE}/OpenDoor-v0": {"mechanisms": ("door",)},
    f"{NAMESPACE}/OpenSlider-v0": {"mechanisms": ("slider",)},
    f"{NAMESPACE}/OpenMechanism-v0": {"mechanisms": ("door", "slider")},
}
"""Each registered id and its default keywords."""

for _id, _kwargs in ENV_IDS.items():
    if _id not in gymnasium.registry:
        gymnasium.register(
            id=_id,
            entry_point="doors.env.env:OpenDoorEnv",
            vector_entry_point="doors.env.vector:OpenDoorVectorEnv",
            kwargs=dict(_kwargs),
        )

__all__ = ["ENV_IDS", "NAMESPACE", "OpenDoorEnv", "OpenDoorVectorEnv", "nearest_valid"]
