"""The evaluated runs of a grid, grouped, and their numbers: curves with bands, training times.

A run counts when it holds ``summary.json`` (from training) and ``metrics.json`` (from
``learning.evaluate``). Runs are grouped by model, labeled fraction and images per door; a
group's curve is the mean over its seeds, and its band is the 95 % confidence half-width over
seeds (``1.96 * std / sqrt(n_seeds)``), or over test doors where a group has a single seed.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from learning.errors import ReportError
from learning.metrics import ci95
from learning.registry import info, main_model, models

RUN_FILES = ("metrics.json", "summary.json")
"""What makes a run count: its evaluation's metrics and its training's summary."""


@dataclass(frozen=True)
class RunResult:
    """One evaluated run: its directory name, ``metrics.json`` and ``summary.json``."""

    name: str
    metrics: dict[str, Any]
    summary: dict[str, Any]

    @classmethod
    def load(cls, run_dir: Path) -> RunResult:
        """The evaluated run in ``run_dir``, from its ``metrics.json`` and ``summary.json``."""
        metrics, summary = (json.loads((run_dir / n).read_text()) for n in RUN_FILES)
        return cls(run_dir.name, metrics, summary)

    def kinds(self) -> list[str]:
        """The mechanism kinds of its test items (a store with sliders), else none."""
        return list(dict.fromkeys(self.metrics.get("kinds", [])))

    def for_kind(self, kind: str) -> RunResult:
        """The same run judged on its test items of ``kind`` alone: regret and RMSE (their
        means, bands and per-door lists) from the per-door lists of those items, the regret
        against the optimum from ``metrics.json``'s ``by_kind``."""
        rows = np.array([k == kind for k in self.metrics["kinds"]])
        metrics = {k: v for k, v in self.metrics.items() if k not in ("kinds", "by_kind")}
        for name in ("regret", "rmse"):
            values = np.asarray(self.metrics[f"{name}_doors"])[rows]
            metrics[name] = values.mean(axis=0).tolist()
            metrics[f"{name}_ci"] = np.atleast_1d(ci95(values, axis=0)).tolist()
            metrics[f"{name}_doors"] = values.tolist()
        part = self.metrics["by_kind"][kind]
        metrics["regret_optimum"] = part["regret_optimum"]
        metrics["regret_optimum_ci"] = part["regret_optimum_ci"]
        metrics["n_test_doors"] = int(rows.sum())
        return RunResult(self.name, metrics, self.summary)

    @property
    def key(self) -> tuple[str, float, int]:
        """(model, labeled fraction, images per door): the group the run belongs to."""
        m = self.metrics
        return m["model"], float(m["labeled"]), int(m["images_per_door"])

    @property
    def train_seconds(self) -> float:
        """Total training wall time [s]; for NS its pretraining plus finetuning."""
        s = self.summary
        if "pretrain_seconds" in s and "finetune_seconds" in s:
            return float(s["pretrain_seconds"]) + float(s["finetune_seconds"])
        return float(s["train_seconds"])

    @property
    def spent_seconds(self) -> float:
        """The training time this run itself spent [s]: :attr:`train_seconds` without the
        phases it reused from another run of its seed (``reused_phases``, learning.phase_cache)."""
        s = self.summary
        reused = sum(float(s.get(f"{phase}_seconds", 0.0)) for phase in s.get("reused_phases", []))
        return self.train_seconds - reused


def load_results(runs_dir: str | Path) -> list[RunResult]:
    """Every complete, evaluated run directly under ``runs_dir``, sorted by name."""
    runs = sorted(path.parent for path in Path(runs_dir).glob("*/metrics.json"))
    return [RunResult.load(run) for run in runs if (run / "summary.json").exists()]


@dataclass(frozen=True)
class Curve:
    """A metric against ``x`` for one group of runs: mean over seeds and 95 % half-width."""

    x: np.ndarray
    mean: np.ndarray
    ci: np.ndarray
    n_seeds: int


class Grid:
    """The evaluated runs of one grid, grouped by (model, fraction, images per door)."""

    def __init__(self, results: Sequence[RunResult]):
        if not results:
            raise ReportError("no evaluated runs (metrics.json with summary.json) were found")
        self.results = list(results)
        self.groups: dict[tuple[str, float, int], list[RunResult]] = {}
        for r in self.results:
            self.groups.setdefault(r.key, []).append(r)
        self.main_images = max(k[2] for k in self.groups)
        self.fractions = sorted({k[1] for k in self.groups})
        self.models = [m for m in models() if any(k[0] == m for k in self.groups)]
        self.ablation_images = sorted({k[2] for k in self.groups if k[0] == main_model()})
        self.reward_std = float(self.results[0].metrics["reward_std"])
        # Regret of a uniformly random candidate; runs evaluated before it was recorded lack it.
        self.random_regret: float | None = self.results[0].metrics.get("random_regret")

    def runs(self, model: str, fraction: float, images: int | None = None) -> list[RunResult]:
        """The runs of a group, sorted by seed (``images`` defaults to the main value)."""
        key = (model, fraction, self.main_images if images is None else images)
        return sorted(self.groups.get(key, []), key=lambda r: r.metrics["seed"])

    def curve(
        self, model: str, fraction: float, metric: str, images: int | None = None
    ) -> Curve | None:
        """The group's curve of ``metric`` (regret, regret_optimum or rmse), None if absent."""
        runs = self.runs(model, fraction, images)
        if not runs:
            return None
        length = min(len(r.metrics[metric]) for r in runs)
        values = np.array([r.metrics[metric][:length] for r in runs])
        if len(runs) >= 2:
            ci = ci95(values, axis=0)
        else:
            ci = np.asarray(runs[0].metrics[f"{metric}_ci"][:length])
        return Curve(np.arange(length), values.mean(axis=0), ci, len(runs))


def percent(fraction: float) -> str:
    return f"{100 * fraction:g} %"


def seconds(value: float) -> str:
    """A wall time [s] with three significant digits (whole seconds from 100 s)."""
    return f"{value:.0f}" if value >= 100 else f"{value:.3g}"


def fmt(curve: Curve, i: int) -> str:
    """``mean ± half-width`` of a curve at index ``i``."""
    return f"{curve.mean[i]:.3f} ± {curve.ci[i]:.3f}"


def train_time_rows(g: Grid) -> list[dict[str, Any]]:
    """Mean and spread of training wall time per model and fraction (main runs)."""
    rows = []
    for f in g.fractions:
        for model in g.models:
            runs = g.runs(model, f)
            if not runs:
                continue
            row = {"model": model, "labeled": f, "n_seeds": len(runs)}
            fields = ["train_seconds"]
            if info(model).pretrains:
                fields += ["pretrain_seconds", "finetune_seconds"]
            for field in fields:
                values = [float(r.summary[field]) for r in runs if field in r.summary]
                if values:
                    row[field] = float(np.mean(values))
                    row[f"{field}_std"] = float(np.std(values))
            row["total_seconds"] = float(np.mean([r.train_seconds for r in runs]))
            rows.append(row)
    return rows
