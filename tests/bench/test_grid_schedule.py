"""bench.grid_schedule: the schedule replay and the grid's order."""

from __future__ import annotations

import json

import pytest

from bench.grid_schedule import grid_order, main, makespan
from learning.experiments import plan_grid


def test_makespan_starts_each_run_on_the_first_core_to_free_up():
    assert makespan([4, 1, 1, 1, 1], 2) == 4  # the short runs all go to the other core
    assert makespan([1, 1, 1, 1, 4], 2) == 6  # the long run last waits for nobody but ends late
    assert makespan([3, 3, 3], 1) == 9
    assert makespan([3, 3, 3], 8) == 3


def test_grid_order_is_plan_grids():
    specs = plan_grid(["ssnp", "np", "oracle"], [0.1, 0.5], [0, 1], [1, 5, 10], 10, [0])
    names = [spec.name for spec in specs]
    assert grid_order(sorted(names)) == names


def test_main_prints_the_estimate_from_the_runs_files(tmp_path, capsys):
    summaries = {
        "ssnp_k0.1_s0_m10": {"train_seconds": 100.0},
        "np_k0.1_s0_m10": {"train_seconds": 20.0},
        # its pretraining's 200 s were another run's (learning.phase_cache): 50 s its own
        "ns_k0.1_s0_m10": {
            "train_seconds": 250.0,
            "pretrain_seconds": 200.0,
            "reused_phases": ["pretrain"],
        },
    }
    for name, summary in summaries.items():
        run = tmp_path / "runs" / name
        run.mkdir(parents=True)
        (run / "summary.json").write_text(json.dumps(summary))
        (run / "metrics.json").write_text(json.dumps({"eval_seconds": 5.0}))
    adapt = tmp_path / "adapt" / "np_k0.1_s0_m10"
    adapt.mkdir(parents=True)
    (adapt / "adapt.json").write_text(json.dumps({"seconds": 60.0}))
    assert main(["--runs-dir", str(tmp_path / "runs"), "--cores", "1", "2"]) == 0
    out = capsys.readouterr().out
    assert "| 1 | 4 min |" in out  # 105 + (25 + 60) + 55 s
    # the deployment in its run's task, beside the SSNP: max(105, 85 + 55) s
    assert "| 2 | 2 min |" in out


def test_an_empty_runs_dir_is_a_one_line_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--runs-dir", str(tmp_path)])
    assert exit_info.value.code == 2
    assert "no evaluated runs" in capsys.readouterr().err
