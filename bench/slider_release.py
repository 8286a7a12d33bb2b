"""A slider left to gravity in PyBullet: with the default motor, freed, and with its friction.

    .venv/bin/python -m bench.slider_release [--preset busybox] [--seed 3] [--seconds 1]

For docs/urdf.md: the slider of ``default_rng(seed)``, loaded with ``URDF_USE_INERTIA_FROM_FILE``
and stepped under gravity from ``q = 0`` at PyBullet's default time step, with the default motor,
freed (``force=0``) and with the force bound at its friction (as ``planning/bullet.py`` does): ``q``
at the end of each run, and when it first reached the lower limit."""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import doors
from doors.cli import needs_extra, options_parser, random_seed, run_cli
from doors.config_flags import from_flags

with needs_extra(__name__, "physics"):
    import pybullet as p


@dataclass(frozen=True)
class Options:
    """The flags of ``python -m bench.slider_release``."""

    preset: str = "busybox"
    """slider preset"""
    seed: int = 3
    """the slider's seed"""
    seconds: float = 1.0
    """simulated time of each run [s]"""

    def __post_init__(self) -> None:
        if not self.seconds > 0:
            raise ValueError(f"seconds must be positive, got {self.seconds!r}")


def release(path: Path, lower: float, force: float | None, seconds: float) -> tuple:
    """(q at the end [m], when q first reached ``lower`` [s] or None) of one run."""
    client = p.connect(p.DIRECT)  # a fresh one: PyBullet caches a URDF by its path
    p.setGravity(0, 0, -doors.slider.GRAVITY)
    body = p.loadURDF(str(path), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE)
    if force is not None:  # joint 0 is the slide
        p.setJointMotorControl2(body, 0, p.VELOCITY_CONTROL, targetVelocity=0, force=force)
    step = p.getPhysicsEngineParameters()["fixedTimeStep"]
    reached, q = None, 0.0
    for index in range(1, round(seconds / step) + 1):
        p.stepSimulation()
        q = p.getJointState(body, 0)[0]
        if reached is None and q <= lower:
            reached = index * step
    p.disconnect(client)
    return q, reached


def main(argv: list[str] | None = None) -> int:
    parser = options_parser(
        Options(), prog="python -m bench.slider_release", description=__doc__.split("\n")[0],
        choices={"preset": sorted(doors.SLIDER_PRESETS)}, types={"seed": random_seed},
    )  # fmt: skip
    options = from_flags(parser, parser.parse_args(argv), Options)
    params = doors.SliderParams.sample(np.random.default_rng(options.seed), options.preset)
    print(f"{options.preset} slider, limits [{params.lower:.4f}, {params.upper:.4f}] m")
    with tempfile.TemporaryDirectory() as folder:
        doors.write_urdf(params, path := Path(folder) / "slider.urdf")
        runs = {"default motor": None, "freed": 0.0, "force=friction": params.friction}
        for name, force in runs.items():
            q, reached = release(path, params.lower, force, options.seconds)
            when = "never" if reached is None else f"after {reached:.2f} s"
            print(f"{name}: q = {q:.4g} m after {options.seconds:g} s; lower limit {when}")
    return 0


if __name__ == "__main__":
    run_cli(main, "physics")
