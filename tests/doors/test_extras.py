"""Optional dependencies: ``doors.errors.require`` names the extra of a missing module and nothing
else, and ``import doors, planning`` imports no extra's module even where all are installed
(test_wheel checks a real core install)."""

import json
import subprocess
import sys

import pytest
from _clis import HEAVY

import doors
from doors.errors import DoorError, MissingExtra, require


def test_require_returns_an_installed_module():
    assert require("json", "sim") is json


@pytest.mark.parametrize("module", ["no_such_module_13", "no_such_module_13.sub"])
def test_require_names_the_extra_of_a_missing_module(module):
    with pytest.raises(MissingExtra) as caught:
        require(module, "data")
    assert str(caught.value) == (
        f"{module} is not installed; install it with: pip install 'ssnp-doors[data]'"
    )
    assert isinstance(caught.value, DoorError) and isinstance(caught.value, ImportError)
    assert (caught.value.module, caught.value.extra, caught.value.name) == (module, "data", module)


def test_require_keeps_the_error_of_an_installed_module_that_fails_to_import(tmp_path, monkeypatch):
    (tmp_path / "broken_module_13.py").write_text("import no_such_dependency_13\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(ModuleNotFoundError) as caught:
        require("broken_module_13", "sim")
    assert not isinstance(caught.value, MissingExtra)
    assert caught.value.name == "no_such_dependency_13"


def test_import_doors_and_planning_loads_no_extra():
    code = (
        "import sys, json, doors, planning, doors.urdf.__main__, planning.rollout.__main__; "
        f"print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout) == []


def test_import_learning_loads_no_extra_and_its_public_names_on_first_use():
    """So that ``python -m learning.train`` without torch gets as far as naming the extra."""
    code = (
        "import sys, json, learning; "
        f"before = [m for m in {HEAVY!r} if m in sys.modules]; "
        "from learning.config import TrainConfig; from learning.predictor import load; "
        "print(json.dumps([before, learning.TrainConfig is TrainConfig, learning.load is load, "
        "sorted(n for n in learning.__all__ if not hasattr(learning, n))]))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout) == [[], True, True, []]


def test_door_kinematics_is_loaded_on_first_use():
    from doors.kinematics import DoorKinematics

    assert doors.DoorKinematics is DoorKinematics and "DoorKinematics" in doors.__all__
    with pytest.raises(AttributeError, match="has no attribute 'no_such_name'"):
        doors.no_such_name  # noqa: B018
