"""Fixtures shared by the test files of every package (tests/doors, tests/planning,
tests/learning, tests/bench); a package's own fixtures are in its folder's conftest.py.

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

import pytest


@pytest.fixture(scope="session")
def rendered_config():
    """The configuration of :func:`rendered_store`: 5 training doors in blocks of 2 (the last
    one short), 2 test doors, 2 images of 32 x 32 pixels, 3 actions and 4 candidates per door.
    (The doors modules are imported here, not when this file is: a session that needs no
    store does not pay for them.)"""
    from doors.data.store import GenerateConfig

    return GenerateConfig(
        n=5, n_test=2, images=2, actions=3, candidates=4, resolution=32, block_size=2, seed=7
    )


@pytest.fixture(scope="session")
def rendered_store(rendered_config, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A whole store of ``rendered_config`` (one worker); tests only read it."""
    from doors.data.generation import generate

    path = tmp_path_factory.mktemp("rendered") / "doors"
    summary = generate(path, rendered_config, workers=1, progress=False)
    assert summary.doors == 7 and summary.remaining_blocks == 0
    return path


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
