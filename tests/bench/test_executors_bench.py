"""bench.executors: the engines' agreement with the analytic model, as a table and JSON."""

from __future__ import annotations

import json

from bench.executors import compare, door_tries, main


def test_the_analytic_model_agrees_with_itself_and_the_table_is_written(tmp_path, capsys):
    tries = door_tries(2, 3, seed=1)
    assert [len(actions) for _, actions in tries] == [4, 4]  # 3 random and the optimal one
    same = compare("analytic", tries)
    assert same["spearman"] == 1.0 and same["same_best_share"] == 1.0
    assert same["max_abs_difference"] == 0.0 and same["tries"] == 8
    out = tmp_path / "agreement.json"
    assert main(["--doors", "2", "--actions", "2", "--engines", "mujoco", "--out", str(out)]) == 0
    record = json.loads(out.read_text())
    assert record["command"].startswith("python -m bench.executors --doors 2")
    assert [r["engine"] for r in record["results"]] == ["mujoco"]
    assert "| mujoco | 6 |" in capsys.readouterr().out


def test_a_bad_count_is_a_one_line_error(cli_error):
    assert "--doors must be a positive integer, got 0" in cli_error(main, ["--doors", "0"])
