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


@pytest.fixture(scope="session")
def rendered_store_64(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A whole rendered store at the geometry front-end's 64 px: 12 training doors in blocks
    of 4, 3 test doors, 3 images, 4 actions and 5 candidates per door; tests only read it."""
    from doors.data.generation import generate
    from doors.data.store import GenerateConfig

    config = GenerateConfig(
        n=12, n_test=3, images=3, actions=4, candidates=5, resolution=64, block_size=4, seed=11
    )
    path = tmp_path_factory.mktemp("rendered64") / "doors"
    generate(path, config, workers=1, progress=False)
    return path


@pytest.fixture(scope="session")
def trained_frontend(rendered_store_64, tmp_path_factory: pytest.TempPathFactory):
    """``(config, directory)`` of a geometry front-end, 8 channels wide, trained briefly on
    ``rendered_store_64`` (2 keypoint epochs, 3 head epochs); tests only read it."""
    from learning.frontend.train import FrontEndConfig, train_frontend

    out = tmp_path_factory.mktemp("frontend") / "fe"
    # One thread, set by the run itself: a test that trains it again (the resume test) gets the
    # same arithmetic whatever thread count the tests before it left behind.
    cfg = FrontEndConfig(
        data=str(rendered_store_64),
        out=str(out),
        channels=8,  # narrower than the default: the models read the width off the weights
        keypoint_epochs=2,
        head_epochs=3,
        batch_views=8,
        threads=1,
    )
    train_frontend(cfg, progress=False)
    return cfg, out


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
