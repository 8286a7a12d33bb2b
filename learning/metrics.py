"""The numbers every evaluation reports: regret, RMSE and 95 % confidence half-widths.

Pure numpy, one home for each formula: :mod:`learning.evaluate` scores runs with them, the report
bands its curves with :func:`ci95`, and the adaptive deployment (:mod:`learning.adapt`) scores
executed actions with :func:`regret_against`.
"""

from __future__ import annotations

import numpy as np

from learning.errors import EvaluationError

CI_Z = 1.96
"""Normal quantile of a two-sided 95 % confidence interval."""


def regret_against(optimum: np.ndarray, reward: np.ndarray) -> np.ndarray:
    """``(r* - r) / r*`` elementwise, 0 where the optimum ``r*`` is not positive (every choice
    is then optimal); negative where ``r`` beats ``r*``."""
    return np.where(optimum > 0, (optimum - reward) / np.where(optimum > 0, optimum, 1.0), 0.0)


def regret(
    predicted: np.ndarray, rewards: np.ndarray, reference: np.ndarray | None = None
) -> np.ndarray:
    """Per-door regret of choosing the candidate of highest predicted reward, shape (N,).

    ``predicted`` and ``rewards`` are (N, C) [m]; ``reference`` (N,) [m] is the reward to compare
    against (default: the best candidate's, ``rewards.max(axis=1)``). Ties in ``predicted`` score
    the mean reward of the tied candidates; doors with ``reference <= 0`` score 0.
    """
    predicted = np.asarray(predicted, dtype=np.float64)
    rewards = np.asarray(rewards, dtype=np.float64)
    if predicted.shape != rewards.shape or predicted.ndim != 2:
        raise EvaluationError(
            f"predicted {predicted.shape} and rewards {rewards.shape} must be equal (N, C) shapes"
        )
    if not np.all(np.isfinite(predicted)):
        raise EvaluationError("the model predicted NaN or infinite rewards")
    tied = predicted == predicted.max(axis=1, keepdims=True)
    chosen = (rewards * tied).sum(axis=1) / tied.sum(axis=1)
    ref = rewards.max(axis=1) if reference is None else np.asarray(reference, dtype=np.float64)
    return regret_against(ref, chosen)


def rmse(predicted: np.ndarray, truth: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Per-door root mean squared error over the entries where ``mask`` is true, shape (N,) [m].

    All three arrays are (N, Q); every door needs at least one masked-in entry.
    """
    mask = np.asarray(mask, dtype=bool)
    counts = mask.sum(axis=1)
    if np.any(counts == 0):
        raise EvaluationError("a door has no held-out actions to compute the RMSE on")
    sq = np.where(mask, (np.asarray(predicted, np.float64) - np.asarray(truth, np.float64)) ** 2, 0)
    return np.sqrt(sq.sum(axis=1) / counts)


def ci95(values: np.ndarray, axis: int = 0) -> np.ndarray:
    """95 % confidence half-width of the mean, ``1.96 * std(ddof=1) / sqrt(n)``, along ``axis``.

    With fewer than two values the half-width is 0 (no spread can be estimated).
    """
    values = np.asarray(values, dtype=np.float64)
    n = values.shape[axis]
    if n < 2:
        return np.zeros_like(values.mean(axis=axis))
    return CI_Z * values.std(axis=axis, ddof=1) / np.sqrt(n)
