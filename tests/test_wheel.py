"""The built wheel carries urdf_templates/: install it into a fresh venv and generate a URDF from
outside the checkout."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run(*args, **kwargs):
    return subprocess.run(args, capture_output=True, text=True, **kwargs)


@pytest.mark.slow
def test_wheel_ships_templates_and_generates_a_urdf(tmp_path):
    dist = tmp_path / "dist"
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
    wheel = next(dist.glob("*.whl"))
    venv = tmp_path / "venv"
    run(sys.executable, "-m", "venv", str(venv), check=True)
    python = venv / "bin" / "python"
    # The new venv sees this environment's dependencies (pin, jinja2, ...) after its own
    # site-packages, where the wheel goes; `where` below checks that the checkout is not used.
    ours = run(sys.executable, "-c", "import site; print(site.getsitepackages()[0])").stdout
    theirs = run(str(python), "-c", "import site; print(site.getsitepackages()[0])").stdout
    Path(theirs.strip(), "parent.pth").write_text(
        f"import site; site.addsitedir({ours.strip()!r})\n"
    )
    install = run(str(python), "-m", "pip", "install", "--no-deps", "-q", str(wheel))
    assert install.returncode == 0, install.stderr
    result = run(str(python), "-m", "doors.urdf", "--seed", "3", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert '<joint name="hinge" type="revolute">' in result.stdout
    where = run(str(python), "-c", "import doors; print(doors.__file__)", cwd=tmp_path).stdout
    assert str(ROOT) not in where and str(venv) in where
