"""bench.probe_encoders: the quick reader of door parameters learns what the images show."""

from __future__ import annotations

import numpy as np
import pytest

from bench.probe_encoders import train_probe
from learning.config import ModelConfig


def test_the_reader_learns_a_parameter_the_images_show_and_not_one_they_hide():
    rng = np.random.default_rng(0)
    n = 256
    shown, hidden = rng.uniform(0, 1, n), rng.uniform(0, 1, n)
    # Each door's images are uniformly bright in proportion to `shown`.
    images = np.broadcast_to(
        (40 + 180 * shown).astype(np.uint8)[:, None, None, None, None], (n, 2, 16, 16, 3)
    ).copy()
    params = np.stack([shown, hidden], 1)
    cfg = ModelConfig(image_size=16, channels=(8, 16), hidden=32)
    train, test = (images[:192], params[:192]), (images[192:], params[192:])
    history = list(train_probe(cfg, train, test, ["shown", "hidden"], epochs=20))
    last = history[-1][3]
    assert [h[0] for h in history] == list(range(1, 21))
    assert last["shown"] < 0.35 < 0.8 < last["hidden"]


def test_the_opening_limit_bound_is_the_closed_form_posterior_means_error():
    from bench.probe_encoders import opening_limit_bound

    low, high, views = 2.2, 2.5, 10
    rng = np.random.default_rng(5)
    limit = rng.uniform(low, high, 100_000)
    widest = np.maximum(low, (rng.uniform(0, 1, (100_000, views)) * limit[:, None]).max(1))
    n = views  # E[L | M] for a posterior proportional to L^-n on [M, high], in closed form
    mean = (n - 1) / (n - 2) * (widest ** (2 - n) - high ** (2 - n))
    mean /= widest ** (1 - n) - high ** (1 - n)
    expected = np.sqrt(np.mean((mean - limit) ** 2)) / limit.std()
    assert opening_limit_bound((low, high), views) == pytest.approx(expected, abs=0.01)
    bounds = [opening_limit_bound((low, high), v, trials=20_000) for v in (1, 5, 20)]
    assert bounds[0] > 0.95 and bounds[0] > bounds[1] > bounds[2]
