"""planning.executors: the analytic model, PyBullet and MuJoCo execute the same planned tries."""

from __future__ import annotations

import numpy as np
import pytest

import doors
import planning
from planning.errors import EngineRunError, UnknownExecutor
from planning.executors import EXECUTORS, AnalyticExecutor, make_executor


def door(seed: int) -> doors.DoorParams:
    return doors.DoorParams.sample(np.random.default_rng(seed), preset="busybox")


def tries(params: doors.DoorParams, n: int, seed: int) -> np.ndarray:
    """``n`` random actions and the door's optimal one: rewards from none to the best."""
    drawn = planning.ActionSpace("busybox").sample(np.random.default_rng(seed), n)
    return np.vstack([drawn, planning.optimal_action(params)[None]])


def ranks(values: np.ndarray) -> np.ndarray:
    return np.argsort(np.argsort(values)).astype(float)


def test_the_analytic_executor_is_planning_rewards():
    params = door(1)
    actions = tries(params, 8, 0)
    with make_executor("analytic") as execute:
        assert execute.name == "analytic"
        assert np.array_equal(execute.rewards(params, actions), planning.rewards(params, actions))


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_an_engine_ranks_the_tries_as_the_analytic_model_does(engine):
    analytic, bullet = [], []
    with make_executor(engine) as execute:
        for seed in (2, 3, 4):
            params = door(seed)
            actions = tries(params, 11, seed)
            bullet.append(execute.rewards(params, actions))
            analytic.append(AnalyticExecutor().rewards(params, actions))
    for a, b in zip(analytic, bullet, strict=True):
        assert np.argmax(b) == np.argmax(a) or b[np.argmax(a)] >= 0.9 * b.max()
    a, b = np.concatenate(analytic), np.concatenate(bullet)
    spearman = np.corrcoef(ranks(a), ranks(b))[0, 1]
    assert spearman > 0.7, spearman  # docs/physics.md: 0.898 over 300 planned paths


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_an_engine_gives_each_try_a_fresh_world(engine):
    first, other = door(5), door(6)
    action = planning.optimal_action(first)[None]
    with make_executor(engine) as execute:
        before = execute.rewards(first, action)
        execute.rewards(other, tries(other, 3, 1))
        assert np.array_equal(execute.rewards(first, action), before)


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_a_failed_engine_run_is_an_error_naming_the_try(engine, monkeypatch):
    params = door(7)
    with make_executor(engine) as execute:
        result = execute.sim.run

        def unstable(*args, **kwargs):
            return type(result(*args, **kwargs))(
                **{**vars(result(*args, **kwargs)), "displacement": float("nan")}
            )

        monkeypatch.setattr(execute.sim, "run", unstable)
        with pytest.raises(EngineRunError, match=f"{engine} returned nan for action"):
            execute.rewards(params, planning.optimal_action(params)[None])


def test_an_unknown_executor_names_the_known_ones():
    with pytest.raises(UnknownExecutor, match="analytic, pybullet, mujoco"):
        make_executor("gazebo")
    assert set(EXECUTORS) == {"analytic", "pybullet", "mujoco"}


# Sliders ---------------------------------------------------------------------------------------
def slider(seed: int, preset: str = "busybox") -> doors.SliderParams:
    return doors.SliderParams.sample(np.random.default_rng(seed), preset)


def slider_tries(params: doors.SliderParams, n: int, seed: int) -> np.ndarray:
    space = planning.ActionSpace("busybox", primitives=("arc", "line"))
    drawn = space.sample(np.random.default_rng(seed), n)
    return np.vstack([drawn, planning.optimal_action(params)[None]])


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_an_engine_opens_a_slider_as_far_as_the_analytic_optimum_and_ranks_its_tries(engine):
    analytic, simulated = [], []
    with make_executor(engine) as execute:
        for seed in (2, 3, 4):
            params = slider(seed)
            actions = slider_tries(params, 11, seed)
            b = execute.rewards(params, actions)
            a = AnalyticExecutor().rewards(params, actions)
            assert b[-1] == pytest.approx(a[-1], rel=0.05)  # the optimum: its whole reach
            assert b[-1] >= 0.9 * b.max()
            analytic.append(a)
            simulated.append(b)
    a, b = np.concatenate(analytic), np.concatenate(simulated)
    assert np.corrcoef(ranks(a), ranks(b))[0, 1] > 0.7  # docs/physics.md: 0.906, 0.976 (lines)


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_an_engine_gives_each_slider_try_a_fresh_world_and_names_a_failed_one(engine, monkeypatch):
    first, other = slider(5), slider(6)
    action = planning.optimal_action(first)[None]
    with make_executor(engine) as execute:
        before = execute.rewards(first, action)
        execute.rewards(other, slider_tries(other, 3, 1))
        assert np.array_equal(execute.rewards(first, action), before)
        result = execute.sim.run
        monkeypatch.setattr(
            execute.sim,
            "run",
            lambda *args: type(result(*args))(**{**vars(result(*args)), "displacement": np.nan}),
        )
        with pytest.raises(EngineRunError, match="returned nan for action .* on the slider"):
            execute.rewards(first, action)


def _creep_speed(params: doors.SliderParams, stiffened: bool) -> float:
    """The carriage's speed [m/s] after 1 s under gravity alone in the MJCF, with MuJoCo's
    default slide friction or the sim's stiffened one (planning.mujoco_grasp)."""
    import mujoco

    from planning import mujoco_grasp

    model = mujoco.MjModel.from_xml_string(doors.mechanism_mjcf(params))
    model.opt.timestep = mujoco_grasp.TIME_STEP
    if stiffened:
        model.dof_solref[0] = mujoco_grasp.FRICTION_SOLREF
        model.dof_solimp[0] = mujoco_grasp.FRICTION_SOLIMP
    data = mujoco.MjData(model)
    for _ in range(int(1.0 / mujoco_grasp.TIME_STEP)):
        mujoco.mj_step(model, data)
    return abs(float(data.qvel[0]))


def test_the_sims_slide_friction_holds_a_tilted_carriage_that_mujocos_default_lets_creep():
    from planning.grasp import GripperConstants

    rest = GripperConstants().rest_speed
    tilted = next(
        s for s in (slider(seed) for seed in range(50)) if abs(np.sin(s.axis_angle)) > 0.7
    )
    assert _creep_speed(tilted, stiffened=False) > rest > 10 * _creep_speed(tilted, stiffened=True)


def _touches_its_board(params: doors.SliderParams) -> bool:
    """Whether MuJoCo finds a contact anywhere along the slider's travel (5 points)."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(doors.mechanism_mjcf(params))
    data = mujoco.MjData(model)
    for q in np.linspace(params.lower, params.upper, 5):
        data.qpos[0] = q
        mujoco.mj_forward(model, data)
        if data.ncon:
            return True
    return False


def test_the_rail_keeps_every_carriage_off_its_board_which_a_flush_carriage_touches(monkeypatch):
    sliders = [slider(seed) for seed in range(10)]
    assert not any(_touches_its_board(s) for s in sliders)
    monkeypatch.setattr(doors.slider, "RAIL_FRACTION", 0.0)  # the carriage flush on the board
    assert any(_touches_its_board(s) for s in sliders)
