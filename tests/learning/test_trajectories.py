"""Every registered model's first losses and the geometry front-end's first epochs, pinned: a
silent change in training fails here.

Each model trains 3 epochs (batch 2, one thread) on the session's rendered store, the ``-geo``
models on its 64 px store with the session's front-end (tests/learning/trajectories.py); every
epoch's values must match ``trajectories.json`` to a relative ``RTOL``, which must lie between
what moves them on another machine and what a real change of training moves them by, as
``trajectory_tolerance.json`` measured (docs/conventions.md, "Pinned trajectories"). The pinned
values also record the stores' image digests: another renderer output changes what training
sees, and the test says so rather than reporting a changed loss.

To re-pin after an intended change: ``python -m tests.learning.trajectories pin``; to measure the
tolerance again: ``python -m tests.learning.trajectories tolerance``.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from trajectories import (
    FRONTEND,
    PINNED,
    TOLERANCE,
    frontend_losses,
    images_digest,
    model_losses,
    models,
    reads_frontend,
)

RTOL = {FRONTEND: 2e-5}
"""Each trajectory's relative tolerance, :data:`DEFAULT_RTOL` but where named: the front-end's
convolutions move by 7e-6 on another machine's kernels (``trajectory_tolerance.json``)."""
DEFAULT_RTOL = 1e-5
UNDETECTED = {(FRONTEND, "visibility_weight 1 %"), (FRONTEND, "min_lr_fraction 1 %")}
"""The measured changes a trajectory's tolerance lets through: a 1 % change of the front-end's
visibility weight (0.1 x a cross-entropy of about 0.6, beside an L1 of about 24 px) or of the
learning rate its cosine ends at moves its 7 values by 9e-6 and 1.2e-5 over 5 short epochs, as
little as another machine's kernels move them (7e-6); a 0.1 % change of its learning rate
(5e-5) and another seed (0.1) it catches."""


def rtol(name: str) -> float:
    return RTOL.get(name, DEFAULT_RTOL)


STALE = "the fixture store's images changed (renderer or generator): the losses below would not "
STALE += "be comparable; re-pin if that was intended"


def close(values: list[float], expected: list[float], tolerance: float) -> bool:
    """Relative to the value, or to 1e-3 for a value near zero."""
    scale = np.maximum(np.abs(expected), 1e-3)
    return len(values) == len(expected) and bool(
        np.all(np.abs(np.array(values) - expected) <= tolerance * scale)
    )


@pytest.mark.parametrize("model", models())
def test_first_losses_are_the_pinned_ones(model, rendered_store, rendered_store_64, request):
    pinned = json.loads(PINNED.read_text())
    if reads_frontend(model):
        assert images_digest(rendered_store_64) == pinned["images_sha256_64"], STALE
        _, frontend = request.getfixturevalue("trained_frontend")
        losses = model_losses(rendered_store_64, model, frontend)
    else:
        assert images_digest(rendered_store) == pinned["images_sha256"], STALE
        losses = model_losses(rendered_store, model)
    assert close(losses, pinned["losses"][model], rtol(model)), (losses, pinned["losses"][model])


def test_the_front_ends_first_epochs_are_the_pinned_ones(trained_frontend, rendered_store_64):
    pinned = json.loads(PINNED.read_text())
    assert images_digest(rendered_store_64) == pinned["images_sha256_64"], STALE
    values = frontend_losses(trained_frontend[1])
    expected = pinned["losses"][FRONTEND]
    assert close(values, expected, rtol(FRONTEND)), (values, expected)


def test_every_model_is_pinned_and_its_tolerance_measured():
    names = {FRONTEND, *models()}
    measured = json.loads(TOLERANCE.read_text())
    assert set(json.loads(PINNED.read_text())["losses"]) == names
    assert set(measured["benign"]) == names == set(measured["meaningful"])


def test_each_tolerance_lies_between_what_moves_its_trajectory():
    """Above its move on another machine's kernels and threads, below each real change's move
    (those the change reaches; :data:`UNDETECTED` named)."""
    measured = json.loads(TOLERANCE.read_text())
    for name, benign in measured["benign"].items():
        assert benign < rtol(name), name
    missed = {
        (name, change)
        for name, moves in measured["meaningful"].items()
        for change, move in moves.items()
        if 0 < move <= rtol(name)
    }
    assert missed == UNDETECTED
