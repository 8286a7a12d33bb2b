"""The numbers every evaluation reports: regret, RMSE and 95 % confidence half-widths.

Pure numpy, one home for each formula: :mod:`learning.evaluate` scores runs with them, the report
bands its curves with :func:`ci95`, and the adaptive deployment (:mod:`learning.adapt`) scores
executed actions with :func:`regret_against`, summarises each strategy with
:func:`summarise_episodes` and breaks its successes down by door with :func:`breakdown`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from learning.errors import EvaluationError
from planning.regret import regret_against  # noqa: F401  (its home is planning; read here too)

CI_Z = 1.96
"""Normal quantile of a two-sided 95 % confidence interval."""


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


def summarise_episodes(episodes: Any, cap: int) -> dict[str, Any]:
    """Per-step means with 95 % half-widths over doors, and the interactions' quartiles, of
    one strategy's episodes (``learning.adapt.Episodes``: ``regret`` and ``rewards`` (N, steps),
    ``interactions`` and ``solved`` (N,)), over the doors that did not fail (``failed``)."""
    failed = getattr(episodes, "failed", None)
    keep = slice(None) if failed is None else ~np.asarray(failed, dtype=bool)
    regret, rewards = episodes.regret[keep], episodes.rewards[keep]
    best = np.minimum.accumulate(regret, axis=1)
    cumulative = np.cumsum(rewards, axis=1)
    q25, median, q75 = np.percentile(episodes.interactions[keep], [25, 50, 75])
    out: dict[str, Any] = {"step": list(range(1, regret.shape[1] + 1))}
    for name, values in (
        ("regret", regret),
        ("best_regret", best),
        ("cumulative_reward", cumulative),
    ):
        out[name] = values.mean(axis=0).tolist()
        out[f"{name}_ci"] = np.atleast_1d(ci95(values, axis=0)).tolist()
    out.update(
        interactions_median=float(median),
        interactions_q25=float(q25),
        interactions_q75=float(q75),
        solved_fraction=float(episodes.solved[keep].mean()),
        cap=cap,
    )
    return out


def breakdown(result: dict[str, Any]) -> dict[str, Any] | None:
    """Solved share per strategy by handle-offset quintile and by hinge side, and the doors no
    strategy solved (with every column of the door table), from an ``adapt.json`` dictionary
    (None without ``doors``). A door whose engine run failed under a strategy (its ``failed``)
    counts in none of that strategy's shares, and is not listed as unsolved."""
    table = result.get("doors")
    if not table:
        return None
    offsets = np.asarray(table["handle_offset"])
    edges = np.quantile(offsets, [0.2, 0.4, 0.6, 0.8])
    quintile = np.searchsorted(edges, offsets, side="right")
    bounds = np.concatenate([[offsets.min()], edges, [offsets.max()]])
    sides = np.asarray(table["hinge_side"])
    strategies = result["strategies"]
    solved = {name: np.asarray(s["solved"]) for name, s in strategies.items()}
    counts = {name: np.asarray(s["interactions"]) for name, s in strategies.items()}
    ran = {name: np.ones(len(offsets), dtype=bool) for name in strategies}
    for name, s in strategies.items():
        ran[name][s.get("failed", [])] = False
    never = ~np.any(list(solved.values()), axis=0) & np.all(list(ran.values()), axis=0)

    def over(
        name: str, x: np.ndarray, mask: np.ndarray, reduce: Callable[[np.ndarray], Any] = np.mean
    ) -> float:
        """``reduce`` of the doors in ``mask`` that ran under ``name`` (NaN for none)."""
        mask = mask & ran[name]
        return float(reduce(x[mask])) if mask.any() else float("nan")

    return {
        "quintile_bounds": bounds.tolist(),
        "by_quintile": {
            name: [over(name, x, quintile == q) for q in range(5)] for name, x in solved.items()
        },
        "median_by_quintile": {
            name: [over(name, x, quintile == q, np.median) for q in range(5)]
            for name, x in counts.items()
        },
        "by_side": {
            name: {side: over(name, x, sides == side) for side in ("left", "right")}
            for name, x in solved.items()
        },
        "unsolved": [
            {"door": int(i)} | {name: column[i] for name, column in table.items()}
            for i in np.flatnonzero(never)
        ],
    }
