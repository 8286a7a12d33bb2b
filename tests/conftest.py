"""Fixtures shared by the test files of several packages (tests/doors, tests/planning,
tests/learning, tests/bench).

One door store rendered by the real generator (``doors.data.generation``: URDF, kinematics,
pyrender, the simulator's labels) serves every test that only reads such a store: rendering is
the slowest part of making one, so the session makes it once. A test that changes a store works
on ``rendered_copy``. ``cli_error`` checks that a command line refuses its arguments the
project's way (one line, exit status 2).
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path

import _rendered
import pytest


@pytest.fixture(scope="session")
def rendered_config():
    """The configuration of :func:`rendered_store` (``tests/_rendered.py``)."""
    return _rendered.rendered_config()


@pytest.fixture(scope="session")
def rendered_store(rendered_config, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A whole store of ``rendered_config`` (one worker); tests only read it."""
    from doors.data.generation import generate

    path = tmp_path_factory.mktemp("rendered") / "doors"
    summary = generate(path, rendered_config, workers=1, progress=False)
    assert summary.doors == 7 and summary.remaining_blocks == 0
    return path


@pytest.fixture(scope="session")
def rendered_store_64(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A whole rendered store at the geometry front-end's 64 px (``tests/_rendered.py``'s
    ``rendered_config_64``); tests only read it."""
    from doors.data.generation import generate

    path = tmp_path_factory.mktemp("rendered64") / "doors"
    generate(path, _rendered.rendered_config_64(), workers=1, progress=False)
    return path


@pytest.fixture(scope="session")
def trained_frontend(rendered_store_64, tmp_path_factory: pytest.TempPathFactory):
    """``(config, directory)`` of the front-end of ``tests/_rendered.py``'s
    ``frontend_config`` on ``rendered_store_64``; tests only read it."""
    from learning.frontend.train import train_frontend

    cfg = _rendered.frontend_config(rendered_store_64, tmp_path_factory.mktemp("frontend") / "fe")
    train_frontend(cfg, progress=False)
    return cfg, Path(cfg.out)


@pytest.fixture
def rendered_copy(rendered_store: Path, tmp_path: Path) -> Path:
    """A copy of ``rendered_store`` of this test's own, to change."""
    path = tmp_path / "doors"
    shutil.copytree(rendered_store, path)
    return path


@pytest.fixture
def cli_error(capsys: pytest.CaptureFixture[str]) -> Callable[..., str]:
    """``cli_error(main, argv)``: run a command line's ``main`` that must refuse ``argv``;
    checks that it exits with status 2 and one line on stderr, and returns that line."""

    def run(main: Callable[[list[str]], int], argv: list[str]) -> str:
        with pytest.raises(SystemExit) as exit_info:
            main(argv)
        assert exit_info.value.code == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1, err
        return err

    return run
