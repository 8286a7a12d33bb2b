"""The install lines of the README and docs/urdf.md, run as written into fresh venvs: from a
checkout (the core), and a wheel built from it (with ``[sim]``). The wheel holds the three
packages users import and the URDF templates as package data, nothing else; the core install
generates URDFs from outside the checkout with numpy and Jinja2 only, every CLI names the extra it
lacks in one line, and the line it prints installs that extra; with ``[sim]`` the kinematics,
rewards and the rollout CLI work.

The checkout is copied first (its files, as a fresh clone has them), because setuptools packs
whatever an earlier build left in a checkout's build/. The two venvs take about 20 s each to
install on a busy 2-core machine (pin is ~400 MB); the whole file about a minute.
"""

import json
import re
import shlex
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from _clis import CLIS, HEAVY

import doors
import planning

ROOT = Path(__file__).resolve().parents[1]
SIM_HINT = "install it with: pip install 'ssnp-doors[sim]'"
CORE_SIZE_LIMIT = 150e6  # [bytes] the whole venv, its own pip included (issue 13)

CHECKOUT = "/path/to/ssnp-doors"
"""How the README and docs/urdf.md write the path of a checkout."""
WHEEL_NAME = "ssnp_doors-0.1.0-py3-none-any.whl"
INSTALL_LINES = {
    "checkout": f"pip install '{CHECKOUT}'",
    "checkout extras": f"pip install '{CHECKOUT}[sim]'",
    "wheel": f"pip wheel --no-deps -w dist {CHECKOUT}",
    "wheel extras": f"pip install 'dist/{WHEEL_NAME}[sim]'",
}
"""The install lines of the README and docs/urdf.md, as written there."""
TOP_LEVEL = {"doors", "planning", "learning"}
"""What the wheel installs at the top level of site-packages (besides its .dist-info)."""
PACKAGES = ("doors", "planning", "learning")
"""The checkout's folders the wheel carries, every module of them."""
INSTALLED_CLIS = [module for module in CLIS if module.partition(".")[0] in PACKAGES]
"""The CLIs the wheel installs (bench/ stays in the repository)."""


def run(*args, **kwargs):
    return subprocess.run(args, capture_output=True, text=True, **kwargs)


def pip_line(python: Path, line: str, checkout: Path, cwd: Path) -> None:
    """Run one documented ``pip`` line with ``python``'s pip, ``/path/to/ssnp-doors`` being
    ``checkout``."""
    args = shlex.split(line.replace(CHECKOUT, str(checkout)))
    assert args[0] == "pip"
    result = run(str(python), "-m", "pip", *args[1:], "-q", cwd=cwd)
    assert result.returncode == 0, result.stderr


def new_venv(path: Path) -> Path:
    """A venv at ``path`` without this environment's packages; returns its python."""
    run(sys.executable, "-m", "venv", str(path), check=True)
    return path / "bin" / "python"


def copy_checkout(target: Path) -> Path:
    """The checkout's files (tracked, or new and not ignored: what a commit of it would hold)."""
    listing = run("git", "ls-files", "-z", "--cached", "--others", "--exclude-standard", cwd=ROOT)
    assert listing.returncode == 0, listing.stderr
    for name in filter(None, listing.stdout.split("\0")):
        source = ROOT / name
        if source.is_file():  # not a file deleted from the work tree
            (target / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target / name)
    return target


@pytest.fixture(scope="module")
def checkout(tmp_path_factory) -> Path:
    return copy_checkout(tmp_path_factory.mktemp("ssnp-doors"))


@pytest.fixture(scope="module")
def wheel(checkout, tmp_path_factory) -> Path:
    """Built as the README says, into ``dist/`` under the working directory."""
    cwd = tmp_path_factory.mktemp("elsewhere")
    pip_line(Path(sys.executable), INSTALL_LINES["wheel"], checkout, cwd)
    (built,) = (cwd / "dist").glob("*.whl")
    assert built.name == WHEEL_NAME
    return built


@pytest.fixture(scope="module")
def core(checkout, tmp_path_factory) -> Path:
    """The core installed from the checkout, as the README says."""
    python = new_venv(tmp_path_factory.mktemp("core") / "venv")
    pip_line(python, INSTALL_LINES["checkout"], checkout, python.parents[2])
    return python


@pytest.fixture(scope="module")
def sim(wheel, tmp_path_factory) -> Path:
    """The wheel installed with its ``sim`` extra, as the README says."""
    python = new_venv(tmp_path_factory.mktemp("sim") / "venv")
    pip_line(python, INSTALL_LINES["wheel extras"], Path(CHECKOUT), wheel.parents[1])
    return python


def python_in(python: Path, code: str, cwd: Path) -> subprocess.CompletedProcess:
    return run(str(python), "-c", code, cwd=cwd)


@pytest.mark.parametrize("page", ["README.md", "docs/urdf.md"])
def test_the_docs_show_the_tested_install_lines(page):
    text = (ROOT / page).read_text(encoding="utf-8")
    for line in INSTALL_LINES.values():
        assert line in text, f"{page} lacks {line!r}"
    assert "pip install ssnp-doors " not in text  # no such distribution on the package index


@pytest.mark.slow
def test_the_wheel_holds_the_three_packages_and_the_templates_only(wheel, checkout):
    names = set(zipfile.ZipFile(wheel).namelist())
    top = {name.split("/")[0] for name in names} - {"ssnp_doors-0.1.0.dist-info"}
    assert top == TOP_LEVEL  # no bench, no urdf_templates: generic names, nothing to import
    modules = {
        path.relative_to(checkout).as_posix()
        for package in PACKAGES
        for path in (checkout / package).rglob("*.py")
    }
    assert modules <= names, f"missing from pyproject.toml's packages: {sorted(modules - names)}"
    templates = {f"doors/urdf_templates/{p.name}" for p in (checkout / "urdf_templates").glob("*")}
    assert templates <= names and "doors/urdf_templates/door.urdf.j2" in templates


@pytest.mark.slow
def test_the_core_generates_a_urdf_from_its_packaged_templates(core, tmp_path):
    result = run(str(core), "-m", "doors.urdf", "--seed", "3", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout == doors.door_urdf(doors.DoorParams.sample(np.random.default_rng(3)))
    code = "import doors.urdf as u; print(u.__file__); print(u.template_folder())"
    where, templates = python_in(core, code, tmp_path).stdout.splitlines()
    venv = core.parents[1]
    assert str(ROOT) not in where and str(venv) in where
    assert Path(templates) == Path(where).parents[1] / "urdf_templates"  # doors/urdf_templates


@pytest.mark.slow
def test_core_install_is_numpy_and_jinja2_and_names_the_missing_extra(core, tmp_path):
    venv = core.parents[1]
    size = sum(f.stat().st_size for f in venv.rglob("*") if f.is_file() and not f.is_symlink())
    assert size <= CORE_SIZE_LIMIT, f"the core venv is {size / 1e6:.0f} MB"
    code = f"""
import importlib.util, sys
import numpy as np
import doors, planning, learning
from doors.errors import MissingExtra
heavy = {HEAVY!r}
print("installed:", [m for m in heavy if importlib.util.find_spec(m) is not None])
print("imported:", [m for m in heavy if m in sys.modules])
print("top level:", [m for m in ("bench", "urdf_templates") if importlib.util.find_spec(m)])
params = doors.DoorParams.sample(np.random.default_rng(3), preset="busybox")
text = doors.door_urdf(params)
assert '<joint name="hinge"' in text and doors.write_urdf(params, "door.urdf").read_text() == text
try:
    doors.DoorKinematics
except MissingExtra as error:
    print(error)
try:
    import doors.data.render
except MissingExtra as error:
    print(error)
"""
    result = python_in(core, code, tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == [
        "installed: []",
        "imported: []",
        "top level: []",
        f"pinocchio is not installed; {SIM_HINT}",
        "pyrender is not installed; install it with: pip install 'ssnp-doors[render]'",
    ]


@pytest.mark.slow
@pytest.mark.parametrize("module", sorted(INSTALLED_CLIS))
def test_every_cli_of_the_core_install_names_its_extra_in_one_line(core, module, tmp_path):
    argv, _, _, extra = CLIS[module]
    result = run(str(core), "-m", module, *argv, cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    message = rf"\w+ is not installed; install it with: pip install 'ssnp-doors\[{extra}\]'"
    assert re.fullmatch(rf"python -m {module}: error: {message}\n", result.stderr), result.stderr


@pytest.mark.slow
@pytest.mark.parametrize(
    "line", [SIM_HINT.removeprefix("install it with: "), INSTALL_LINES["checkout extras"]]
)
def test_the_extras_lines_add_the_extra_to_an_installed_core(core, checkout, line, tmp_path):
    """The line a missing extra prints (pip takes ssnp-doors from the venv and adds the extra's
    dependencies), and the checkout's line with an extra, resolved by pip (``--dry-run``)."""
    args = shlex.split(line.replace(CHECKOUT, str(checkout)))
    result = run(str(core), "-m", "pip", *args[1:], "--dry-run", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    (would,) = [line for line in result.stdout.splitlines() if line.startswith("Would install")]
    installs = {name.rsplit("-", 1)[0] for name in would.split()[2:]}
    assert {"pin", "ruckig"} <= installs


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


@pytest.mark.slow
@pytest.mark.parametrize("module", sorted(m for m in INSTALLED_CLIS if CLIS[m][3] != "sim"))
def test_every_cli_beyond_sim_names_its_extra_in_one_line(sim, module, tmp_path):
    argv, _, _, extra = CLIS[module]
    result = run(str(sim), "-m", module, *argv, cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    message = rf"\w+ is not installed; install it with: pip install 'ssnp-doors\[{extra}\]'"
    assert re.fullmatch(rf"python -m {module}: error: {message}\n", result.stderr), result.stderr
