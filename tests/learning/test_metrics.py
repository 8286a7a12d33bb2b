"""learning.metrics: regret, RMSE and confidence half-widths on hand-made cases."""

from __future__ import annotations

import numpy as np
import pytest

from learning.errors import EvaluationError
from learning.metrics import ci95, regret, regret_against, rmse


def test_regret_of_a_perfect_choice_is_zero_and_of_the_worst_is_known():
    rewards = np.array([[0.1, 0.4, 0.2], [0.3, 0.0, 0.6]])
    assert np.allclose(regret(rewards, rewards), 0.0)
    worst = -rewards
    assert np.allclose(regret(worst, rewards), [(0.4 - 0.1) / 0.4, (0.6 - 0.0) / 0.6])


def test_ties_score_the_mean_of_the_tied_candidates():
    rewards = np.array([[0.1, 0.4, 0.2, 0.3]])
    constant = np.zeros_like(rewards)
    # Uniform choice among all four: mean reward 0.25, regret (0.4 - 0.25) / 0.4.
    assert regret(constant, rewards)[0] == pytest.approx(0.375)
    partly_tied = np.array([[1.0, 0.0, 1.0, 0.5]])  # ties between rewards 0.1 and 0.2
    assert regret(partly_tied, rewards)[0] == pytest.approx((0.4 - 0.15) / 0.4)


def test_regret_against_a_reference_and_doors_without_reward():
    rewards = np.array([[0.1, 0.4], [0.0, 0.0]])
    pred = np.array([[0.0, 1.0], [1.0, 0.0]])
    out = regret(pred, rewards, reference=np.array([0.5, 0.2]))
    assert out == pytest.approx([0.2, 1.0])
    # Best-candidate reference: the second door has r* = 0, every choice is optimal.
    assert regret(pred, rewards) == pytest.approx([0.0, 0.0])
    # A candidate that beats the nominal optimum gives negative regret (not clipped).
    assert regret(pred, rewards, reference=np.array([0.2, 0.1]))[0] == pytest.approx(-1.0)


def test_regret_rejects_bad_predictions():
    with pytest.raises(EvaluationError, match="NaN"):
        regret(np.array([[np.nan, 1.0]]), np.array([[0.1, 0.2]]))
    with pytest.raises(EvaluationError, match="shapes"):
        regret(np.zeros((2, 3)), np.zeros((2, 4)))


def test_rmse_uses_only_the_masked_entries():
    pred = np.array([[1.0, 2.0, 3.0], [0.0, 0.0, 0.0]])
    truth = np.array([[1.0, 0.0, 0.0], [3.0, 4.0, 0.0]])
    mask = np.array([[False, True, True], [True, True, False]])
    assert rmse(pred, truth, mask) == pytest.approx([np.sqrt(6.5), np.sqrt(12.5)])
    with pytest.raises(EvaluationError, match="held-out"):
        rmse(pred, truth, np.zeros_like(mask))


def test_ci95_is_1_96_sample_std_over_sqrt_n():
    assert ci95(np.array([1.0, 2.0, 3.0])) == pytest.approx(1.96 / np.sqrt(3))
    assert ci95(np.array([5.0])) == 0.0
    table = np.array([[0.0, 1.0], [2.0, 1.0]])
    assert ci95(table, axis=0) == pytest.approx([1.96 * np.sqrt(2) / np.sqrt(2), 0.0])


def test_regret_against_an_optimum_elementwise():
    optimum = np.array([0.5, 0.2, 0.0, -0.1])
    reward = np.array([0.25, 0.3, 0.1, 0.0])
    # Half of the optimum missed; a reward beyond it is negative regret; no optimum: 0.
    assert regret_against(optimum, reward).tolist() == [0.5, pytest.approx(-0.5), 0.0, 0.0]
    # The candidate regret is the regret of the chosen candidate's reward.
    rewards = np.array([[0.1, 0.4, 0.2], [0.3, 0.0, 0.6]])
    predicted = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    best, chosen = np.array([0.4, 0.6]), np.array([0.2, 0.3])
    assert regret(predicted, rewards).tolist() == regret_against(best, chosen).tolist()
