"""The rendered stores and the front-end the test session makes once (tests/conftest.py), as
functions, so that a script can make the same ones (tests/learning/trajectories.py re-pins on
them). The doors modules are imported when a function runs: a session that needs no store does
not pay for them."""

from __future__ import annotations

from pathlib import Path
from typing import Any


def rendered_config() -> Any:
    """5 training doors in blocks of 2 (the last one short), 2 test doors, 2 images of 32 x 32
    pixels, 3 actions and 4 candidates per door."""
    from doors.data.store import GenerateConfig

    return GenerateConfig(
        n=5, n_test=2, images=2, actions=3, candidates=4, resolution=32, block_size=2, seed=7
    )


def rendered_config_64() -> Any:
    """At the geometry front-end's 64 px: 12 training doors in blocks of 4, 3 test doors, 3
    images, 4 actions and 5 candidates per door."""
    from doors.data.store import GenerateConfig

    return GenerateConfig(
        n=12, n_test=3, images=3, actions=4, candidates=5, resolution=64, block_size=4, seed=11
    )


def frontend_config(store_64: Path, out: Path) -> Any:
    """A geometry front-end 8 channels wide, trained briefly (2 keypoint epochs, 3 head epochs)
    on ``store_64``, on one thread set by the run itself: a test that trains it again gets the
    same arithmetic whatever thread count the tests before it left behind."""
    from learning.frontend.config import FrontEndConfig

    return FrontEndConfig(
        data=str(store_64),
        out=str(out),
        channels=8,  # narrower than the default: the models read the width off the weights
        keypoint_epochs=2,
        head_epochs=3,
        batch_views=8,
        threads=1,
    )
