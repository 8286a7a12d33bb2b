"""doors.cli: one-line errors, seeds, and every CLI of the project under an install that lacks
its extra: one line naming the extra, exit status 2 (test_wheel runs them under a real core
install); a closed stdout ends a CLI without a traceback."""

import argparse
import os
import re
import subprocess
import sys
from importlib.machinery import ModuleSpec
from pathlib import Path
from types import ModuleType

import pytest
from _clis import CLIS

from doors.cli import CLOSED_STDOUT, fail, needs_extra, random_seed, reports_errors, run_cli
from doors.errors import MissingExtra, require

ROOT = Path(__file__).resolve().parents[2]

EXTRA_MODULES = {
    "sim": ("pinocchio", "ruckig"),
    "render": ("pyrender", "trimesh", "yourdfpy"),
    "data": ("zarr", "tqdm"),
    "learning": ("torch", "matplotlib"),
    "physics": ("pybullet", "mujoco"),
    "dev": ("scipy",),
    "ray": ("ray",),
    "gym": ("gymnasium",),
}
"""The modules each extra brings (pyproject.toml's optional dependencies, by import name)."""
INSTALLS = {
    "core": (),
    "sim": ("sim",),
    "data": ("sim", "render", "data"),
    "learning": ("sim", "render", "data", "learning"),
}
"""The extras an install has: ``[data]`` brings ``sim`` and ``render``, ``[learning]`` ``data``."""

RUNNER = """
import runpy, sys
for name in {blocked!r}:
    sys.modules[name] = None  # import name now raises ModuleNotFoundError, as if not installed
sys.argv = [{module!r}, *{argv!r}]
runpy.run_module({module!r}, run_name="__main__", alter_sys=True)
"""


def blocked(install: str) -> list[str]:
    """The modules an install lacks."""
    return [m for extra, ms in EXTRA_MODULES.items() if extra not in INSTALLS[install] for m in ms]


def checkout_env() -> dict[str, str]:
    """This checkout's packages first, whatever else is installed."""
    return {**os.environ, "PYTHONPATH": str(ROOT)}


def cli_modules() -> set[str]:
    """Every module of the project that runs as ``python -m``."""
    found = set()
    for package in ("doors", "planning", "learning", "bench"):
        for path in (ROOT / package).rglob("*.py"):
            if re.search(r'^if __name__ == "__main__":', path.read_text("utf-8"), re.MULTILINE):
                name = ".".join(path.relative_to(ROOT).with_suffix("").parts)
                found.add(name.removesuffix(".__main__"))
    return found


def test_every_cli_is_checked():
    assert cli_modules() == set(CLIS)


@pytest.mark.parametrize("module", sorted(CLIS))
def test_a_cli_without_its_extra_says_so_in_one_line(module, tmp_path):
    argv, install, missing, extra = CLIS[module]
    code = RUNNER.format(blocked=blocked(install), module=module, argv=argv)
    result = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=checkout_env(),
    )
    assert result.returncode == 2, result.stderr
    assert result.stderr == (
        f"python -m {module}: error: {missing} is not installed; "
        f"install it with: pip install 'ssnp-doors[{extra}]'\n"
    )


@pytest.mark.parametrize(
    "command", [["doors.urdf", "--print-params"], ["planning.rollout", "--seed", "3"]]
)
def test_a_closed_stdout_ends_a_cli_quietly(tmp_path, command):
    reader_gone = subprocess.Popen(
        [sys.executable, "-m", *command],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=tmp_path,
        env=checkout_env(),
    )
    reader_gone.stdout.close()  # before the CLI writes: `| head` that has read enough
    stderr = reader_gone.stderr.read().decode()
    reader_gone.stderr.close()
    assert (reader_gone.wait(), stderr) == (CLOSED_STDOUT, "")


# The pieces, in this process ----------------------------------------------------------------
def test_fail_prints_one_line_and_exits_2(capsys):
    with pytest.raises(SystemExit) as exit_info:
        fail("python -m tool", "first line\n  second line")
    assert exit_info.value.code == 2
    assert capsys.readouterr().err == "python -m tool: error: first line second line\n"


@pytest.mark.parametrize("text", ["0", "3", "123456789012345678901234567890"])
def test_a_seed_is_any_non_negative_integer(text):
    assert random_seed(text) == int(text)


@pytest.mark.parametrize(
    ("text", "message"),
    [("-1", "must be a non-negative integer, got -1"), ("x", "invalid int value: 'x'")],
)
def test_a_bad_seed_is_refused(text, message):
    with pytest.raises(argparse.ArgumentTypeError, match=re.escape(message)):
        random_seed(text)


def missing(name):
    return ModuleNotFoundError(f"No module named {name!r}", name=name)


def test_a_library_import_without_the_extra_raises_missing_extra():
    with pytest.raises(MissingExtra) as caught, needs_extra("doors.some_cli", "data"):
        raise missing("zarr.codecs")
    assert (caught.value.module, caught.value.extra) == ("zarr", "data")
    assert caught.value.__cause__ is None and caught.value.__suppress_context__


def test_a_missing_extra_from_require_keeps_its_extra():
    with pytest.raises(MissingExtra) as caught, needs_extra("doors.some_cli", "data"):
        require("no_such_module_19", "physics")
    assert caught.value.extra == "physics"


@pytest.mark.parametrize(
    ("error", "extra"),
    [
        (missing("doors.no_such_module"), "data"),  # one of ours: a bug, not an extra
        (missing("learning"), "data"),
        (ImportError("cannot import name 'x' from 'zarr'"), "data"),  # installed, but broken
        (missing("zarr"), None),  # a CLI of the core install names no extra
    ],
)
def test_other_import_errors_pass_unchanged(error, extra):
    with pytest.raises(ImportError) as caught, needs_extra("doors.some_cli", extra):
        raise error
    assert caught.value is error


@pytest.fixture()
def as_script(monkeypatch):
    """Pretend ``python -m doors.some_cli`` is running."""
    script = ModuleType("__main__")
    script.__spec__ = ModuleSpec("doors.some_cli", None)
    monkeypatch.setitem(sys.modules, "__main__", script)


def test_a_script_without_its_extra_prints_one_line(as_script, capsys):
    with pytest.raises(SystemExit) as exit_info, needs_extra("__main__", "data"):
        raise missing("zarr")
    assert exit_info.value.code == 2
    assert capsys.readouterr().err == (
        "python -m doors.some_cli: error: zarr is not installed; "
        "install it with: pip install 'ssnp-doors[data]'\n"
    )


def test_run_cli_exits_with_the_status_of_main_or_names_a_module_imported_on_first_use(
    as_script, capsys
):
    with pytest.raises(SystemExit) as exit_info:
        run_cli(lambda: 3, "learning")
    assert exit_info.value.code == 3

    def main():
        import no_such_module_19  # noqa: F401

    with pytest.raises(SystemExit) as exit_info:
        run_cli(main, "learning")
    assert exit_info.value.code == 2
    assert capsys.readouterr().err == (
        "python -m doors.some_cli: error: no_such_module_19 is not installed; "
        "install it with: pip install 'ssnp-doors[learning]'\n"
    )


class _WorkFailed(RuntimeError):
    exit_status = 1


def test_reports_errors_gives_one_line_and_the_errors_exit_status(capsys):
    @reports_errors("python -m tool", ValueError, _WorkFailed)
    def main(argv, error=None):
        if error is not None:
            raise error
        return 0

    assert main([]) == 0
    assert main([], error=ValueError("bad\nstore")) == 2
    assert capsys.readouterr().err == "python -m tool: error: bad store\n"
    assert main([], error=_WorkFailed("run 3 failed")) == 1
    assert capsys.readouterr().err == "python -m tool: error: run 3 failed\n"
    with pytest.raises(KeyError):  # an error it was not told about is a bug: it goes up
        main([], error=KeyError("x"))
