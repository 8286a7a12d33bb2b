"""The learning tests' own fixtures: a rendered store at the geometry front-end's 64 px and a
front-end trained on it briefly (tests/conftest.py has the fixtures every package shares).
The helpers of this folder (``learning_fakes``, ``toy_model``) import as top-level modules:
pytest puts the folder on ``sys.path``."""

from __future__ import annotations

from pathlib import Path

import pytest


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
    """``(config, directory)`` of a geometry front-end trained briefly on
    ``rendered_store_64`` (2 keypoint epochs, 3 head epochs); tests only read it."""
    from learning.frontend.train import FrontEndConfig, train_frontend

    out = tmp_path_factory.mktemp("frontend") / "fe"
    cfg = FrontEndConfig(
        data=str(rendered_store_64), out=str(out), keypoint_epochs=2, head_epochs=3, batch_views=8
    )
    train_frontend(cfg, progress=False)
    return cfg, out
