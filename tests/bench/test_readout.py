"""bench.readout: the linear read-out recovers what a context holds linearly, and nothing from a
context that holds nothing."""

from __future__ import annotations

import numpy as np

from bench.readout import linear_readout


def test_a_linear_context_is_read_exactly_and_noise_not_at_all():
    rng = np.random.default_rng(0)
    context = rng.normal(size=(2000, 6))
    mixing = rng.normal(size=(6, 2))
    params = np.concatenate([context @ mixing, rng.normal(size=(2000, 1))], 1) * [1, 5, 3] + 7
    train, test = (context[:1500], params[:1500]), (context[1500:], params[1500:])
    errors = linear_readout(train, test, ["a", "b", "unrelated"], ridge=1e-6)
    assert errors["a"] < 0.01 and errors["b"] < 0.01
    assert 0.9 < errors["unrelated"] < 1.1
