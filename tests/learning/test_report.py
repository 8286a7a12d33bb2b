"""The report of a grid (``learning.report``): its figures, claims, tables, summary and CLI, and
the adaptive deployment's section (``learning.report.adapt``), from fake runs."""

from __future__ import annotations

import json

import numpy as np
import pytest
from learning_fakes import fake_metrics, fake_summary

from doors.atomic import write_json
from learning import experiments as ex
from learning import report
from learning.report.__main__ import main as report_main
from learning.report.adapt import adapt_table, load_adapt_section, plot_strategies


def fake_grid(models=("ssnp", "np", "ns"), fractions=(0.1, 0.25), seeds=(0, 1), images=(1, 10)):
    results = []
    for spec in ex.plan_grid(models, fractions, seeds, images, max(images)):
        metrics = fake_metrics(spec.model, spec.labeled, spec.seed, spec.images_per_door)
        results.append(
            report.RunResult(spec.name, metrics, fake_summary(spec.model, spec.labeled, spec.seed))
        )
    return results


def fake_adapt(out):
    strategy = {
        "step": [1, 2],
        "regret": [0.5, 0.2],
        "regret_ci": [0.1, 0.1],
        "best_regret": [0.5, 0.2],
        "best_regret_ci": [0.1, 0.1],
        "cumulative_reward": [0.1, 0.3],
        "cumulative_reward_ci": [0.0, 0.0],
        "interactions_median": 3.0,
        "interactions_q25": 2.0,
        "interactions_q75": 7.0,
        "solved_fraction": 0.75,
        "cap": 100,
        "interactions": [2, 3, 7, 100],
    }
    result = {
        "run": "r",
        "model": "ssnp",
        "labeled": 0.1,
        "seed": 0,
        "n_doors": 4,
        "cap": 100,
        "threshold": 0.05,
        "n_candidates": 100,
        "strategies": {"greedy": strategy, "ucb": strategy},
    }
    write_json(out / "adapt" / "ssnp_k0.1_s0_m10" / "adapt.json", result)
    plot_strategies(result, out / "adapt" / "ssnp_k0.1_s0_m10" / "adapt.png")


def test_report_writes_every_figure_and_the_claims(tmp_path):
    fake_adapt(tmp_path)
    section, numbers = load_adapt_section(tmp_path / "adapt", tmp_path)
    summary = report.write_report(
        fake_grid(), tmp_path, adapt_section=section, adapt_summary=numbers, command="make test"
    )
    for name in report.FIGURES:
        assert (tmp_path / name).stat().st_size > 5000, name
    verdicts = {c["number"]: c["verdict"] for c in summary["claims"]}
    assert verdicts == {i: "holds" for i in range(1, 7)}
    text = (tmp_path / "report.md").read_text()
    for name in report.FIGURES:
        assert f"({name})" in text
    assert "(adapt/ssnp_k0.1_s0_m10/adapt.png)" in text and "Moses et al. 2020" in text
    assert "3 [2, 7]" in text and "`make test`" in text
    assert json.loads((tmp_path / "summary.json").read_text())["main_images_per_door"] == 10
    assert len(summary["runs"]) == 3 * 2 * 2 + 2 * 2
    ns = next(r for r in summary["train_time"] if r["model"] == "ns")
    assert ns["total_seconds"] == 14.0 and ns["pretrain_seconds"] == 6.0
    # 4 SSNP runs x 10 s + 4 NP x 3 s + 4 NS x (6 + 8) s + 4 ablation SSNP x 10 s = 148 s
    assert "All 16 runs together: 0.04 h of training." in text
    assert "regret of a uniformly random candidate 0.710." in text
    assert summary["random_regret"] == 0.71


def test_report_of_runs_evaluated_before_the_random_reference(tmp_path):
    results = fake_grid()
    for r in results:
        del r.metrics["random_regret"]
    summary = report.write_report(results, tmp_path)
    assert summary["random_regret"] is None
    assert "random candidate" not in (tmp_path / "report.md").read_text()


def test_claims_fail_and_go_unmeasured_on_other_numbers():
    results = fake_grid()
    for r in results:
        if r.metrics["model"] == "np":  # an NP that beats the SSNP from images alone
            r.metrics["regret"] = [v - 0.3 for v in r.metrics["regret"]]
    verdicts = {c.number: c.verdict for c in report.claims(report.Grid(results))}
    assert verdicts[1] == "fails" and verdicts[3] == "holds"
    only_ssnp = report.Grid(fake_grid(models=("ssnp",), images=(10,)))
    verdicts = {c.number: c.verdict for c in report.claims(only_ssnp)}
    assert set(verdicts.values()) == {"not measured"}


def test_curves_band_over_seeds_or_over_doors():
    grid = report.Grid(fake_grid(seeds=(0, 1, 2)))
    curve = grid.curve("ssnp", 0.1, "regret")
    assert curve.n_seeds == 3
    # seeds shift the curve by 0.01 each: mean over seeds is the seed-1 curve
    assert curve.mean[0] == pytest.approx(0.30 + 0.10 + 0.01 - 0.005)
    assert curve.ci[0] == pytest.approx(1.96 * 0.01 / 3**0.5)
    single = report.Grid(fake_grid(seeds=(0,))).curve("ssnp", 0.1, "regret")
    assert single.ci[0] == pytest.approx(0.02)  # the run's own band over test doors


def test_report_cli_regenerates_from_a_runs_dir(tmp_path, capsys):
    for r in fake_grid(models=("ssnp",), fractions=(0.5,), seeds=(0,), images=(10,)):
        write_json(tmp_path / "runs" / r.name / "metrics.json", r.metrics)
        write_json(tmp_path / "runs" / r.name / "summary.json", r.summary)
    assert report_main(["--runs-dir", str(tmp_path / "runs"), "--out", str(tmp_path / "rep")]) == 0
    assert (tmp_path / "rep" / "fig4_regret.png").exists()
    assert report_main(["--runs-dir", str(tmp_path / "none"), "--out", str(tmp_path)]) == 2
    assert "no evaluated runs" in capsys.readouterr().err


def test_the_adapt_section_names_each_run_and_its_figure_and_keeps_the_numbers(tmp_path):
    fake_adapt(tmp_path)
    section, numbers = load_adapt_section(tmp_path / "adapt", tmp_path / "report")
    assert "### ssnp at 10 % labeled, seed 0" in section
    assert "(../adapt/ssnp_k0.1_s0_m10/adapt.png)" in section  # relative to the report
    assert [n["run"] for n in numbers] == ["r"]
    assert "interactions" not in numbers[0]["strategies"]["ucb"]  # per-door lists stay out
    assert load_adapt_section(tmp_path / "nothing", tmp_path) == ("", [])


def test_the_adapt_table_marks_the_default_strategy_beside_the_reference():
    result = json.loads(
        json.dumps(
            {
                "threshold": 0.05,
                "cap": 100,
                "strategies": {
                    name: {
                        "step": [1, 2],
                        "regret": [0.5, 0.2],
                        "best_regret": [0.5, 0.2],
                        "cumulative_reward": [0.1, 0.3],
                        "interactions_median": 3.0,
                        "interactions_q25": 2.0,
                        "interactions_q75": 7.0,
                        "solved_fraction": 0.75,
                    }
                    for name in ("greedy", "ucb")
                },
            }
        )
    )
    lines = adapt_table(result).splitlines()
    assert lines[2].startswith("| greedy | 3 [2, 7] | 75 %") and "(default)" not in lines[2]
    assert lines[3].startswith("| ucb (default) |")
    assert lines[-1].startswith("| Moses et al. 2020:")


def test_a_pretraining_shared_by_runs_is_counted_once_in_the_grids_total(tmp_path):
    results = fake_grid(models=("ns",), fractions=(0.1, 0.25), seeds=(0,), images=(10,))
    results[1].summary["reused_phases"] = ["pretrain"]  # the 25 % run reused the 10 % one's
    assert results[1].train_seconds == 14.0 and results[1].spent_seconds == 8.0
    report.write_report(results, tmp_path)
    text = (tmp_path / "report.md").read_text()
    hours = (14.0 + 8.0) / 3600
    assert f"All 2 runs together: {hours:.2f} h of training (a pretraining shared" in text


def test_claims_need_their_intervals_to_clear_the_bound():
    results = fake_grid(seeds=(0, 1, 2))
    for r in results:  # NP's x = 0 regret scattered around the SSNP's over the seeds
        if r.metrics["model"] == "np":
            shift = {0: -0.3, 1: 0.0, 2: 0.25}[r.metrics["seed"]] - 0.15
            r.metrics["regret"] = [0.40 - 0.05 * r.metrics["labeled"] + shift] * 11
    claim = report.claims(report.Grid(results))[0]
    assert claim.verdict == "not resolved with 3 seeds"
    assert "over 3 seeds" in claim.measured


def test_a_single_seed_is_judged_over_its_test_doors():
    results = fake_grid(seeds=(0,))
    rng = np.random.default_rng(0)
    for r in results:  # per-door regrets whose means are the curves
        offsets = rng.normal(0.0, 0.01, (20, 1))
        curve = np.array(r.metrics["regret"])
        r.metrics["regret_doors"] = (curve + offsets - offsets.mean()).tolist()
    claim = report.claims(report.Grid(results))[0]
    assert claim.verdict == "holds" and "over 20 doors" in claim.measured
    del results[0].metrics["regret_doors"]  # one run without them: over the one seed
    assert report.claims(report.Grid(results))[0].verdict.startswith("not resolved with 1 seed")


def with_kinds(result: report.RunResult, n_doors: int = 20) -> report.RunResult:
    """The run as if judged on a store of doors and sliders: per-door lists whose door items
    score 0.1 lower than its sliders, and ``kinds`` and ``by_kind``."""
    m = dict(result.metrics)
    kinds = ["door", "slider"] * (n_doors // 2)
    shift = np.array([-0.05 if k == "door" else 0.05 for k in kinds])[:, None]
    for name in ("regret", "rmse"):
        m[f"{name}_doors"] = (np.asarray(m[name])[None, :] + shift).tolist()
    m["kinds"] = kinds
    m["by_kind"] = {
        k: {"regret_optimum": m["regret_optimum"], "regret_optimum_ci": m["regret_optimum_ci"]}
        for k in ("door", "slider")
    }
    return report.RunResult(result.name, m, result.summary)


def test_a_grid_on_a_store_with_sliders_also_reports_each_kind_alone(tmp_path):
    results = [with_kinds(r) for r in fake_grid()]
    report.write_report(results, tmp_path)
    text = (tmp_path / "report.md").read_text()
    assert "[door](door/report.md)" in text and "[slider](slider/report.md)" in text
    for kind, shift in (("door", -0.05), ("slider", 0.05)):
        part = json.loads((tmp_path / kind / "summary.json").read_text())
        assert (tmp_path / kind / "fig4_regret.png").is_file() and part["claims"]
        run = results[0]
        mine = run.for_kind(kind)
        np.testing.assert_allclose(
            mine.metrics["regret"], np.asarray(run.metrics["regret"]) + shift
        )
        assert mine.metrics["n_test_doors"] == 10 and "kinds" not in mine.metrics
    # a store of doors alone: no per-kind reports
    report.write_report(fake_grid(), tmp_path / "doors")
    assert not (tmp_path / "doors" / "door").exists()
