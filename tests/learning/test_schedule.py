"""learning.training.schedule: the cosine learning rate, KL annealing and each epoch's stream."""

from __future__ import annotations

import pytest
import torch

from learning.config import TrainConfig
from learning.training.schedule import cosine, epoch_generator, kl_weight, learning_rate


def test_the_cosine_runs_from_high_to_low_and_stays():
    assert cosine(0, 10, 2.0, 0.5) == 2.0
    assert cosine(5, 10, 2.0, 0.5) == pytest.approx(1.25)
    assert cosine(10, 10, 2.0, 0.5) == pytest.approx(0.5)
    assert cosine(15, 10, 2.0, 0.5) == pytest.approx(0.5)
    assert cosine(0, 0, 2.0, 0.5) == 2.0  # a stage of no steps starts at its top
    values = [cosine(step, 20, 1.0, 0.1) for step in range(21)]
    assert all(a > b for a, b in zip(values, values[1:], strict=False))


def test_the_learning_rate_is_the_cosine_of_the_configuration():
    cfg = TrainConfig(lr=3e-3, min_lr_fraction=0.1)
    for step in (0, 7, 30):
        assert learning_rate(step, 30, cfg) == cosine(step, 30, 3e-3, 3e-3 * 0.1)
    assert learning_rate(30, 30, cfg) == pytest.approx(3e-4)


def test_the_kl_weight_rises_over_its_fraction_then_stays():
    assert kl_weight(0, 100, 0.2) == 0.0
    assert kl_weight(10, 100, 0.2) == pytest.approx(0.5)
    assert kl_weight(20, 100, 0.2) == kl_weight(90, 100, 0.2) == 1.0
    assert kl_weight(0, 100, 0.0) == 1.0


def test_an_epochs_stream_depends_on_the_seed_and_the_epoch_alone():
    cpu = torch.device("cpu")
    draw = lambda seed, epoch: torch.rand(4, generator=epoch_generator(seed, epoch, cpu))  # noqa: E731
    assert torch.equal(draw(0, 3), draw(0, 3))
    assert not torch.equal(draw(0, 3), draw(0, 4))
    assert not torch.equal(draw(0, 3), draw(1, 3))
