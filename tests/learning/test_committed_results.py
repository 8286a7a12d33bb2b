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
from learning.registry import adapting_models, grid_models, info
from learning.report import load_results, write_report
from learning.report.adapt import load_adapt_section
from learning.training.budget import door_splits, resolved

RESULTS = Path(__file__).resolve().parents[2] / "docs" / "results"
RUNS = RESULTS / "runs"


def committed_runs() -> list[Path]:
    runs = sorted(path.parent for path in RUNS.glob("*/config.json"))
    assert runs, f"no committed runs under {RUNS}"
    return runs


def test_the_grid_ran_at_the_defaults_on_the_default_store():
    grid = json.loads((RUNS / "grid.json").read_text())
    assert grid["data"] == TrainConfig().data  # as given, relative: no machine's path
    assert grid["train_options"] == {model: {} for model in grid_models()}  # no overrides


@pytest.mark.parametrize("run", committed_runs(), ids=lambda p: p.name)
def test_each_committed_run_config_is_the_default_but_for_the_grids_fields(run):
    saved = TrainConfig.from_dict(json.loads((run / "config.json").read_text()))
    summary = json.loads((run / "summary.json").read_text())
    spec = ex.RunSpec(saved.model, saved.labeled, saved.seed, saved.images_per_door)
    assert spec.name == run.name
    grid = {name: getattr(saved, name) for name in ex.GRID_FIELDS}
    requested = dataclasses.replace(TrainConfig(), **grid)
    n_doors = summary["n_train_doors"] + summary["n_val_doors"]
    expected = resolved(requested, door_splits(requested, n_doors), n_doors)
    assert saved == expected
    assert summary["epochs"] == saved.epochs + (
        saved.finetune_epochs if info(saved.model).pretrains else 0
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
        grid_models(),
        ex.DEFAULT_FRACTIONS,
        ex.DEFAULT_SEEDS,
        ex.DEFAULT_IMAGES_PER_DOOR,
        max(ex.DEFAULT_IMAGES_PER_DOOR),
        ex.DEFAULT_SEEDS[:1],
    )
    assert names == {spec.name for spec in planned}
    adapted = {path.parent.name for path in (RESULTS / "adapt").glob("*/adapt.json")}
    assert adapted == {
        f"{model}_k0.1_s0_m10" for model in adapting_models() if model in grid_models()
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


# The numbers README.md and docs/results.md quote from the record, rendered from its files: a
# quote that drifts from summary.json (a rerun, a hand edit) fails here.
FRACTIONS = (0.1, 0.25, 0.5)


def record() -> dict:
    return json.loads((RESULTS / "summary.json").read_text())


def curve(summary: dict, model: str, labeled: float, metric: str = "regret") -> dict:
    (found,) = [
        c
        for c in summary["curves"]
        if (c["model"], c["labeled"], c["metric"]) == (model, labeled, metric)
        and c["images_per_door"] == summary["main_images_per_door"]
    ]
    return found


def train_time(summary: dict, model: str, labeled: float) -> dict:
    (found,) = [t for t in summary["train_time"] if (t["model"], t["labeled"]) == (model, labeled)]
    return found


def deployed(summary: dict, model: str, strategy: str = "ucb") -> dict:
    (found,) = [a for a in summary["adapt"] if a["model"] == model]
    return found["strategies"][strategy]


def per_fraction(summary: dict, model: str, x: int = 0) -> str:
    """``0.323 / 0.308 / 0.274``: the model's mean regret at x over the three fractions."""
    return " / ".join(f"{curve(summary, model, k)['mean'][x]:.3f}" for k in FRACTIONS)


def seconds(summary: dict, model: str) -> str:
    return " / ".join(f"{train_time(summary, model, k)['train_seconds']:.0f}" for k in FRACTIONS)


def percent(fraction: float) -> str:
    return f"{100 * fraction:.1f}".removesuffix(".0") + " %"


def readme_quotes(s: dict) -> list[str]:
    ssnp, np_ = (deployed(s, m) for m in ("ssnp", "np"))
    random = deployed(s, "ssnp", "random")
    x10 = (curve(s, m, 0.1)["mean"][10] for m in ("ssnp", "np"))
    return [
        f"({per_fraction(s, 'ssnp')} at 10 / 25 / 50 % labeled against {per_fraction(s, 'np')};"
        f" a random candidate scores {s['random_regret']:.3f})",
        f"NS's ({per_fraction(s, 'ns')})",
        "(x = 10: {:.3f} against {:.3f} at 10 %)".format(*x10),
        f"one SSNP run trains {seconds(s, 'ssnp')} s against the NS's {seconds(s, 'ns')} s",
        f"median {ssnp['interactions_median']:g} (the NP {np_['interactions_median']:g}, random"
        f" search {random['interactions_median']:g} with {percent(random['solved_fraction'])}"
        " solved)",
    ]


def table_row(s: dict, model: str, labeled: float) -> str:
    """The row of docs/results.md's table of the reproduction for ``model`` at ``labeled``."""
    regret, rmse = curve(s, model, labeled), curve(s, model, labeled, "rmse")
    cells = [
        model,
        percent(labeled),
        str(regret["n_seeds"]),
        *(f"{regret['mean'][x]:.3f}" for x in (0, 1, 2, 4, 10)),
        f"{regret['ci'][0]:.3f}",
        f"{rmse['mean'][0]:.4f}",
        f"{rmse['mean'][10]:.4f}",
        f"{train_time(s, model, labeled)['train_seconds']:.0f}",
    ]
    return "| " + " | ".join(cells) + " |"


def results_quotes(s: dict) -> list[str]:
    rows = [table_row(s, model, k) for k in FRACTIONS for model in grid_models()]
    return rows + [claim["measured"] for claim in s["claims"]]


def prose(name: str) -> str:
    """The document with its line breaks as spaces (a quote may wrap)."""
    return " ".join((RESULTS.parents[1] / name).read_text().split())


@pytest.mark.parametrize(
    ("document", "quotes"), [("README.md", readme_quotes), ("docs/results.md", results_quotes)]
)
def test_the_docs_quote_the_records_numbers(document, quotes):
    text = prose(document)
    missing = [quote for quote in quotes(record()) if " ".join(quote.split()) not in text]
    assert not missing, f"{document} does not quote, as the record gives them: {missing}"
