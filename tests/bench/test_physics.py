"""The PyBullet cross-check: its door and gripper against closed forms, and the CLI end to end."""

import json
import math

import numpy as np
import pinocchio as pin
import pybullet as p
import pytest

import doors
from bench.physics import coast_angle, cross_check, main, run_pair
from planning import optimal_action
from planning.bullet import BulletDoorSim
from planning.contact import ContactModel
from planning.rollout import rollout


def door(seed: int, hinge_side: str) -> doors.DoorParams:
    return doors.DoorParams.sample(np.random.default_rng(seed), "busybox").replace(
        hinge_side=hinge_side
    )


@pytest.fixture(scope="module")
def sim():
    with BulletDoorSim() as simulator:
        yield simulator


@pytest.mark.parametrize("hinge_side", ["left", "right"])
def test_the_optimal_action_opens_the_door_in_pybullet_too(sim, hinge_side):
    params = door(1, hinge_side)
    planned = rollout(params, optimal_action(params), preset="busybox")
    tolerance = ContactModel.for_preset("busybox").grasp_tolerance
    result = sim.run(params, planned.times, planned.gripper, tolerance)
    chord = 2 * params.handle_grasp_radius * math.sin(params.opening_limit / 2)
    assert result.release_time is None  # held from start to end
    assert result.displacement == pytest.approx(chord, rel=2e-3)
    assert result.q_final == pytest.approx(params.opening_limit, abs=5e-3)


def test_an_axis_on_the_wrong_side_slips_early_in_pybullet(sim):
    params = door(2, "left")
    action = optimal_action(params)
    action[0] = 0.0  # the hinge hypothesised on the right of the handle: the arc turns away
    pair = run_pair(sim, params, action, "busybox")
    assert pair.physics.release_time is not None
    assert pair.physics.release_time < 0.5 * pair.physics_optimum.steps * sim.constants.time_step
    assert pair.physics.displacement < 0.3 * pair.optimum
    assert pair.analytic < 0.3 * pair.optimum


def _spin_down(params: doors.DoorParams, speed: float) -> float:
    """Start the door at ``speed`` [rad/s] with nothing attached; return its angle at rest."""
    with BulletDoorSim() as simulator:
        body, hinge, _ = simulator._load_door(params)
        p.resetJointState(body, hinge, 0.0, speed, physicsClientId=simulator.client)
        for _ in range(5000):
            p.stepSimulation(physicsClientId=simulator.client)
            q, qdot = p.getJointState(body, hinge, physicsClientId=simulator.client)[:2]
            if abs(qdot) < 1e-6:
                return q
    raise AssertionError("the door did not come to rest")


def test_the_urdf_damping_and_friction_act_on_the_hinge():
    """A spinning door stops where I dω/dt = -c ω - f says (bench.physics.coast_angle): both
    terms of the URDF act on the hinge."""
    params = door(3, "left").replace(opening_limit=math.pi)
    kinematics = doors.DoorKinematics(params)
    inertia = pin.crba(kinematics.model, kinematics.data, np.zeros(1))[0, 0]
    # Chosen so that the door coasts about a radian: long enough to be resolved by the steps.
    speed = 1.0
    c = inertia * speed / 1.5
    f = 0.5 * c * speed
    params = params.replace(damping=c, friction=f)
    angle = _spin_down(params, speed)
    assert angle == pytest.approx(coast_angle(inertia, c, f, speed), rel=0.01)
    no_friction = _spin_down(params.replace(friction=0.0), speed)
    assert no_friction == pytest.approx(coast_angle(inertia, c, 0.0, speed), rel=0.01)
    no_damping = _spin_down(params.replace(damping=0.0), speed)
    assert no_damping == pytest.approx(coast_angle(inertia, 0.0, f, speed), rel=0.01)


def test_coast_angle_limits():
    """The closed form tends to its two one-term limits, and needs a positive speed."""
    inertia, speed = 2e-3, 1.5
    assert coast_angle(inertia, 1e-3, 1e-9, speed) == pytest.approx(
        inertia * speed / 1e-3, rel=1e-4
    )
    assert coast_angle(inertia, 1e-9, 1e-3, speed) == pytest.approx(
        inertia * speed**2 / 2e-3, rel=1e-4
    )
    assert coast_angle(inertia, 1e-3, 1e-3, -1.0) == 0.0
    assert coast_angle(inertia, 0.0, 0.0, speed) == math.inf


def test_cross_check_of_three_pairs():
    results, rankings, summary = cross_check(3, seed=4, rank_doors=1, rank_actions=3)
    assert summary.pairs == len(results) == 3
    assert len(rankings) == 1 and rankings[0].physics.shape == (3,)
    assert summary.optimum_ratio_min > 0.99
    for r in results:
        assert 0.0 <= r.physics.displacement <= 1.01 * r.physics_optimum.displacement
    assert -1.0 <= summary.spearman <= 1.0
    assert summary.seconds_per_action_physics > summary.seconds_per_action_analytic_batched > 0


def test_cli_writes_the_documented_json_and_the_plot(tmp_path, capsys):
    out, figures = tmp_path / "physics.png", tmp_path / "physics.json"
    args = ["--pairs", "3", "--rank-doors", "1", "--rank-actions", "2", "--worst", "2"]
    assert main([*args, "--out", str(out), "--json", str(figures)]) == 0
    data = json.loads(figures.read_text())
    for key in (
        "spearman",
        "success_agreement",
        "mean_abs_diff",
        "pairs",
        "seconds_per_action_analytic",
        "seconds_per_action_physics",
    ):
        assert key in data
    assert data["pairs"] == 3
    assert out.read_bytes().startswith(b"\x89PNG")
    printed = capsys.readouterr().out
    assert "Spearman rank correlation" in printed and "Worst 2 disagreements" in printed


@pytest.mark.parametrize(
    "args, message",
    [
        (["--pairs", "1"], "--pairs must be at least 2"),
        (["--preset", "castle"], "unknown preset"),
        (["--slide-fraction", "0"], "--slide-fraction must be positive"),
        (["--out", "/no/such/dir/x.png"], "does not exist"),
    ],
)
def test_cli_bad_input_is_one_line_and_status_2(args, message, cli_error):
    assert message in cli_error(main, args)
