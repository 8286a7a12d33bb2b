"""Paired differences with their 95 % t intervals, and the three verdicts a claim can get.

A claim compares two things measured on the same units (the same seeds, or the same test doors
of one seed): each unit gives one difference, and the claim is judged on the t interval of the
mean difference. Where the interval lies entirely on the claimed side of the bound the claim
holds, entirely on the other side it fails, and otherwise it is not resolved with that many
units: more seeds (or doors) are needed, not a verdict.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

# Two-sided 95 % quantiles of Student's t for 1 .. 30 degrees of freedom; beyond, the normal's.
_T975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
         2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
         2.060, 2.056, 2.052, 2.048, 2.045, 2.042)  # fmt: skip
_Z975 = 1.960

HOLDS, FAILS, NOT_MEASURED = "holds", "fails", "not measured"


def t975(dof: int) -> float:
    """The two-sided 95 % quantile of Student's t with ``dof`` >= 1 degrees of freedom."""
    if dof < 1:
        raise ValueError(f"a t interval needs at least one degree of freedom, got {dof}")
    return _T975[dof - 1] if dof <= len(_T975) else _Z975


@dataclass(frozen=True)
class Interval:
    """The mean of ``n`` paired differences (over ``units``: 'seeds' or 'doors') and its 95 %
    t interval [low, high]; with one difference the interval is unbounded."""

    mean: float
    low: float
    high: float
    n: int
    units: str

    def __str__(self) -> str:
        return f"{self.mean:+.3f} [{self.low:+.3f}, {self.high:+.3f}] over {self.n} {self.unit}"

    @property
    def unit(self) -> str:
        """``units`` in the singular for one."""
        return self.units[:-1] if self.n == 1 and self.units.endswith("s") else self.units


def interval(differences: Sequence[float] | np.ndarray, units: str) -> Interval:
    """The t interval of the mean of ``differences`` (one per seed or per door)."""
    d = np.asarray(differences, dtype=np.float64).ravel()
    if d.size == 0:
        raise ValueError("no differences")
    mean = float(d.mean())
    if d.size == 1:
        return Interval(mean, -np.inf, np.inf, 1, units)
    half = t975(d.size - 1) * float(d.std(ddof=1)) / np.sqrt(d.size)
    return Interval(mean, mean - half, mean + half, int(d.size), units)


def below(iv: Interval, bound: float = 0.0) -> str:
    """The verdict on 'the mean difference is below ``bound``'."""
    if iv.high < bound:
        return HOLDS
    if iv.low > bound:
        return FAILS
    return unresolved(iv)


def within(iv: Interval, tolerance: float) -> str:
    """The verdict on 'the mean difference lies within ±``tolerance``'."""
    if -tolerance <= iv.low and iv.high <= tolerance:
        return HOLDS
    if iv.high < -tolerance or iv.low > tolerance:
        return FAILS
    return unresolved(iv)


def unresolved(iv: Interval) -> str:
    return f"not resolved with {iv.n} {iv.unit}"


def combine(judged: Sequence[tuple[str, Interval]]) -> str:
    """A claim made at several fractions, each part's verdict with its interval: it fails if
    it fails at one, holds if it holds at all, and is otherwise not resolved (with the fewest
    units any unresolved part had)."""
    if not judged:
        return NOT_MEASURED
    verdicts = [verdict for verdict, _ in judged]
    if FAILS in verdicts:
        return FAILS
    if all(v == HOLDS for v in verdicts):
        return HOLDS
    return unresolved(min((iv for v, iv in judged if v != HOLDS), key=lambda iv: iv.n))
