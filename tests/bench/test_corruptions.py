"""bench.corruptions: each corruption does what its name says, more at each severity."""

from __future__ import annotations

import numpy as np
import pytest

from bench.corruptions import CORRUPTIONS, SEVERITIES, corrupt


@pytest.fixture(scope="module")
def views() -> np.ndarray:
    """Two doors' three 64 px views of ramps and a checker of 4 px cells (edges for the blur)."""
    rows, columns = np.meshgrid(np.arange(64), np.arange(64), indexing="ij")
    checker = 80 * (((rows // 4) + (columns // 4)) % 2)
    base = np.stack([rows * 2 + checker, columns * 2, 128 + 60 * np.sin(rows / 3.0)], -1)
    views = np.stack([np.roll(base, k, axis=1) for k in range(6)]).reshape(2, 3, 64, 64, 3)
    return np.clip(views, 0, 255).astype(np.uint8)


@pytest.mark.parametrize("name", CORRUPTIONS)
def test_each_corruption_keeps_the_shape_and_grows_with_severity(views, name):
    distances = []
    for severity in SEVERITIES:
        out = corrupt(views, name, severity)
        assert out.shape == views.shape and out.dtype == np.uint8
        np.testing.assert_array_equal(corrupt(views, name, severity), out)  # repeatable
        distances.append(np.abs(out.astype(float) - views).mean())
    assert 0 < distances[0] < distances[1] < distances[2], distances


def test_the_corruptions_change_what_they_name(views):
    pixels = views.astype(float)
    noisy = corrupt(views, "gaussian_noise", 2).astype(float) - pixels
    assert abs(noisy.std() - 0.18 * 255) < 0.15 * 0.18 * 255  # less where it clips
    blurred = corrupt(views, "gaussian_blur", 3).astype(float)
    assert np.abs(np.diff(blurred, axis=-2)).mean() < np.abs(np.diff(pixels, axis=-2)).mean()
    assert abs(blurred.mean() - pixels.mean()) < 2
    assert corrupt(views, "brightness", 2).astype(float).mean() > pixels.mean() + 30
    flat = corrupt(views, "contrast", 3).astype(float)
    assert flat.std(axis=(-3, -2, -1)).max() < 0.1 * pixels.std(axis=(-3, -2, -1)).min()
    np.testing.assert_allclose(flat.mean(axis=(-3, -2, -1)), pixels.mean(axis=(-3, -2, -1)), atol=1)


def test_unknown_names_and_severities_are_errors(views):
    with pytest.raises(ValueError, match="unknown corruption 'fog'"):
        corrupt(views, "fog", 1)
    with pytest.raises(ValueError, match="severity must be one of"):
        corrupt(views, "jpeg", 4)
