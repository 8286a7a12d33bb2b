"""bench.probe_encoders: the quick reader of door parameters learns what the images show."""

from __future__ import annotations

import numpy as np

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
