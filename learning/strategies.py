"""The deployment's names that its report shares: the strategies, the default one, and the
figures of Moses et al. (2020) that its tables quote. Pure data: :mod:`learning.adapt` chooses
by them and :mod:`learning.report` labels its tables with them, so that the report reads
``adapt.json`` without importing the deployment."""

from __future__ import annotations

STRATEGIES = ("greedy", "ucb", "thompson", "random")
DEFAULT_STRATEGY = "ucb"
"""The strategy a robot should use (:func:`learning.adapt.next_action`); the comparison that
chose it, and its files, are in docs/learning.md."""
MOSES_REFERENCE = (
    ("GP-UCB without a learned prior", "≈ 67"),
    ("random search", "100 (the cap)"),
    ("learned prior, 10 labeled mechanisms", "≈ 8"),
    ("learned prior, 40–50 labeled mechanisms", "≈ 2–3"),
)
"""Median interactions to regret < 0.05 on doors reported by Moses et al. (ICRA 2020)."""
