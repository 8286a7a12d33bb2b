"""docs/results/ cannot drift from the code: the committed reproduction's runs were trained at
today's defaults (only the grid's own fields differ), and its report is what learning.report
redraws from them."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from learning import experiments as ex
from learning.config import TrainConfig
from learning.report import load_results, write_report
from learning.report.adapt import load_adapt_section
from learning.train import cap_labeled_epochs, filled_in

RESULTS = Path(__file__).resolve().parents[2] / "docs" / "results"
RUNS = RESULTS / "runs"


def committed_runs() -> list[Path]:
    runs = sorted(path.parent for path in RUNS.glob("*/config.json"))
    assert runs, f"no committed runs under {RUNS}"
    return runs


def test_the_grid_ran_at_the_defaults_on_the_default_store():
    grid = json.loads((RUNS / "grid.json").read_text())
    assert grid["data"] == TrainConfig().data  # as given, relative: no machine's path
    assert grid["train_options"] == {model: {} for model in ex.grid_models()}  # no overrides


@pytest.mark.parametrize("run", committed_runs(), ids=lambda p: p.name)
def test_each_committed_run_config_is_the_default_but_for_the_grids_fields(run):
    saved = TrainConfig.from_dict(json.loads((run / "config.json").read_text()))
    summary = json.loads((run / "summary.json").read_text())
    spec = ex.RunSpec(saved.model, saved.labeled, saved.seed, saved.images_per_door)
    assert spec.name == run.name
    grid = {name: getattr(saved, name) for name in ex.GRID_FIELDS}
    expected = cap_labeled_epochs(
        filled_in(dataclasses.replace(TrainConfig(), **grid)), summary["n_labeled_doors"]
    )
    assert saved == expected
    assert summary["epochs"] == saved.epochs + (
        saved.finetune_epochs if ex.info(saved.model).pretrains else 0
    )
    metrics = json.loads((run / "metrics.json").read_text())
    assert (metrics["model"], metrics["labeled"], metrics["seed"]) == (
        saved.model,
        saved.labeled,
        saved.seed,
    )
    assert ("param_error" in metrics) == (saved.model == "probe")


def test_the_committed_grid_is_the_whole_default_grid():
    names = {run.name for run in committed_runs()}
    planned = ex.plan_grid(
        ex.grid_models(),
        ex.DEFAULT_FRACTIONS,
        ex.DEFAULT_SEEDS,
        ex.DEFAULT_IMAGES_PER_DOOR,
        max(ex.DEFAULT_IMAGES_PER_DOOR),
        ex.DEFAULT_SEEDS[:1],
    )
    assert names == {spec.name for spec in planned}
    adapted = {path.parent.name for path in (RESULTS / "adapt").glob("*/adapt.json")}
    assert adapted == {
        f"{model}_k0.1_s0_m10" for model in ex.adapting_models() if model in ex.grid_models()
    }


def tables(markdown: str) -> list[str]:
    return [line for line in markdown.splitlines() if line.startswith("|")]


def test_the_committed_report_is_what_learning_report_redraws(tmp_path):
    section, numbers = load_adapt_section(RESULTS / "adapt", RESULTS)
    write_report(load_results(RUNS), tmp_path, adapt_section=section, adapt_summary=numbers)
    committed = (RESULTS / "report.md").read_text()
    redrawn = (tmp_path / "report.md").read_text()
    # The grid lists its runs in the order it planned them, a redraw in the order of their names.
    assert tables(redrawn) and sorted(tables(redrawn)) == sorted(tables(committed))
    paths = (tmp_path / "summary.json", RESULTS / "summary.json")
    redrawn_summary, committed_summary = (json.loads(path.read_text()) for path in paths)
    for summary in (redrawn_summary, committed_summary):
        summary["runs"].sort(key=lambda run: run["name"])
    assert redrawn_summary == committed_summary
