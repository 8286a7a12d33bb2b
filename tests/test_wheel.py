"""The built wheel, installed into fresh venvs from the package index: without extras it carries
urdf_templates/, generates URDFs from outside the checkout with numpy and Jinja2 only, and names the
extra (`sim`, `render`) that anything more needs; with `[sim]` the kinematics, rewards and the
rollout CLI work.

The wheel is built once; the two venvs take about 10 s and 15 s to install (pin is ~400 MB).
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import doors
import planning

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("pinocchio", "ruckig", "torch", "pyrender", "trimesh", "yourdfpy", "zarr", "matplotlib")
"""Modules of the extras, none of which the core install may bring."""
SIM_HINT = "install it with: pip install 'ssnp-doors[sim]'"
CORE_SIZE_LIMIT = 150e6  # [bytes] the whole venv, its own pip included (issue 13)


def run(*args, **kwargs):
    return subprocess.run(args, capture_output=True, text=True, **kwargs)


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    dist = tmp_path_factory.mktemp("dist")
    build = run(
        sys.executable,
        "-m",
        "pip",
        "wheel",
        "--no-deps",
        "--no-build-isolation",
        "-q",
        "-w",
        str(dist),
        str(ROOT),
    )
    assert build.returncode == 0, build.stderr
    return next(dist.glob("*.whl"))


def fresh_venv(path: Path, requirement: str) -> Path:
    """A venv at ``path`` without this environment's packages, ``requirement`` installed with its
    dependencies from the index; returns its python."""
    run(sys.executable, "-m", "venv", str(path), check=True)
    python = path / "bin" / "python"
    install = run(str(python), "-m", "pip", "install", "-q", requirement)
    assert install.returncode == 0, install.stderr
    return python


@pytest.fixture(scope="module")
def core(wheel, tmp_path_factory) -> Path:
    return fresh_venv(tmp_path_factory.mktemp("core") / "venv", str(wheel))


@pytest.fixture(scope="module")
def sim(wheel, tmp_path_factory) -> Path:
    return fresh_venv(tmp_path_factory.mktemp("sim") / "venv", f"{wheel}[sim]")


def python_in(python: Path, code: str, cwd: Path) -> subprocess.CompletedProcess:
    return run(str(python), "-c", code, cwd=cwd)


@pytest.mark.slow
def test_wheel_ships_templates_and_generates_a_urdf(core, tmp_path):
    result = run(str(core), "-m", "doors.urdf", "--seed", "3", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert '<joint name="hinge" type="revolute">' in result.stdout
    where = python_in(core, "import doors; print(doors.__file__)", tmp_path).stdout
    venv = core.parents[1]
    assert str(ROOT) not in where and str(venv) in where


@pytest.mark.slow
def test_core_install_is_numpy_and_jinja2_and_names_the_missing_extra(core, tmp_path):
    venv = core.parents[1]
    size = sum(f.stat().st_size for f in venv.rglob("*") if f.is_file() and not f.is_symlink())
    assert size <= CORE_SIZE_LIMIT, f"the core venv is {size / 1e6:.0f} MB"
    code = f"""
import importlib.util, sys
import numpy as np
import doors, planning
from doors.errors import MissingExtra
heavy = {HEAVY!r}
print("installed:", [m for m in heavy if importlib.util.find_spec(m) is not None])
print("imported:", [m for m in heavy if m in sys.modules])
params = doors.DoorParams.sample(np.random.default_rng(3), preset="busybox")
text = doors.door_urdf(params)
assert '<joint name="hinge"' in text and doors.write_urdf(params, "door.urdf").read_text() == text
try:
    doors.DoorKinematics
except MissingExtra as error:
    print(error)
try:
    import doors.render
except MissingExtra as error:
    print(error)
"""
    result = python_in(core, code, tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == [
        "installed: []",
        "imported: []",
        f"pinocchio is not installed; {SIM_HINT}",
        "pyrender is not installed; install it with: pip install 'ssnp-doors[render]'",
    ]
    cli = run(str(core), "-m", "planning.rollout", cwd=tmp_path)
    assert (cli.returncode, cli.stdout) == (2, "")
    assert (
        cli.stderr == f"python -m planning.rollout: error: pinocchio is not installed; {SIM_HINT}\n"
    )


@pytest.mark.slow
def test_sim_extra_runs_kinematics_rewards_and_the_rollout_cli(sim, tmp_path):
    """The installed wheel computes what the checkout computes."""
    code = """
import json
import numpy as np
import doors, planning
params = doors.DoorParams.sample(np.random.default_rng(3), preset="busybox")
optimal = planning.optimal_action(params)
print(json.dumps([
    doors.DoorKinematics(params).handle_position(1.0).tolist(),
    float(planning.rewards(params, optimal[None])[0]),
    planning.rollout(params, optimal).outcome,
]))
"""
    result = python_in(sim, code, tmp_path)
    assert result.returncode == 0, result.stderr
    grasp, reward, outcome = json.loads(result.stdout)
    params = doors.DoorParams.sample(np.random.default_rng(3), preset="busybox")
    optimal = planning.optimal_action(params)
    assert grasp == pytest.approx(doors.DoorKinematics(params).handle_position(1.0), abs=1e-12)
    assert reward == pytest.approx(planning.rewards(params, optimal[None])[0], abs=1e-12)
    assert outcome == planning.rollout(params, optimal).outcome == "completed"
    cli = run(str(sim), "-m", "planning.rollout", "--seed", "3", cwd=tmp_path)
    assert cli.returncode == 0, cli.stderr
    assert cli.stdout.splitlines()[1].startswith("optimal ")
