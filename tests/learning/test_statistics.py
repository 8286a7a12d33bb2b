"""learning.report.statistics: t intervals of paired differences and the three verdicts."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from learning.report.statistics import FAILS, HOLDS, below, combine, interval, t975, within


@pytest.mark.parametrize("dof", [1, 2, 4, 9, 30])
def test_t_quantiles_are_students(dof):
    assert t975(dof) == pytest.approx(stats.t.ppf(0.975, dof), abs=5e-4)
    assert t975(1000) == pytest.approx(stats.norm.ppf(0.975), abs=5e-4)


def test_interval_is_scipys_t_interval():
    d = np.array([0.1, -0.05, 0.3, 0.2])
    low, high = stats.t.interval(0.95, len(d) - 1, loc=d.mean(), scale=stats.sem(d))
    iv = interval(d, "seeds")
    assert iv.n == 4
    assert (iv.low, iv.high) == (pytest.approx(low, abs=1e-3), pytest.approx(high, abs=1e-3))
    assert "over 4 seeds" in str(iv)


def test_verdicts_hold_fail_or_stay_unresolved():
    assert below(interval([-0.3, -0.2, -0.25], "seeds")) == HOLDS
    assert below(interval([0.3, 0.2, 0.25], "seeds")) == FAILS
    assert below(interval([-0.3, 0.2, -0.05], "seeds")) == "not resolved with 3 seeds"
    assert below(interval([-0.3], "seeds")) == "not resolved with 1 seed"  # no spread: unbounded
    assert within(interval([0.001, -0.002, 0.0], "seeds"), 0.01) == HOLDS
    assert within(interval([0.5, 0.6, 0.55], "seeds"), 0.01) == FAILS
    three, doors = interval([-0.3, 0.2, -0.05], "seeds"), interval(np.linspace(-1, 1, 200), "doors")
    sure = interval([-0.3, -0.2, -0.25], "seeds")
    assert combine([(HOLDS, sure), (below(three), three), (below(doors), doors)]) == (
        "not resolved with 3 seeds"
    )
    assert combine([(HOLDS, sure), (FAILS, sure), (below(three), three)]) == FAILS
    assert combine([(HOLDS, sure), (HOLDS, sure)]) == HOLDS and combine([]) == "not measured"
