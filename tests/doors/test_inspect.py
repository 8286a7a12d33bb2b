"""doors.inspect and doors.data.inspection: the numbers it reports are the store's, and it names
what is incomplete.

The store is conftest.py's rendered one (5 training doors in 3 blocks, 2 test doors)."""

import json
import shutil

import numpy as np
import pytest
import zarr

from doors.data.inspection import inspect_store
from doors.inspect import main
from planning import OUTCOMES


def test_report_of_a_complete_store(rendered_store, rendered_config):
    report = inspect_store(rendered_store)
    assert report["complete"] and report["problems"] == []
    assert report["config"] == rendered_config.to_dict()
    root = zarr.open_group(str(rendered_store), mode="r")
    train = report["splits"]["train"]
    assert train["doors"] == 5 and train["complete_doors"] == 5
    assert train["shapes"]["images"] == [5, 2, 32, 32, 3]
    assert report["splits"]["test"]["shapes"]["candidates"] == [2, 4, 3]
    rewards = root["train/rewards"][:]
    assert train["rewards"]["mean"] == pytest.approx(rewards.mean())
    assert train["rewards"]["zero_fraction"] == pytest.approx((rewards <= 1e-6).mean())
    optimal = root["train/optimal_reward"][:]
    assert train["optimal_reward"]["max"] == pytest.approx(optimal.max())
    assert train["optimal_reward"]["quantiles"]["0.5"] == pytest.approx(np.median(optimal))
    widths = root["train/params/width"][:]
    assert train["params"]["width"] == [widths.min(), widths.max()]
    sides = root["train/params/hinge_side"][:]
    assert train["params"]["hinge_side"]["right_fraction"] == pytest.approx(sides.mean())
    codes = np.asarray(root["test/candidate_outcomes"][:])
    shares = report["splits"]["test"]["candidate_outcomes"]
    assert list(shares) == list(OUTCOMES) and sum(shares.values()) == pytest.approx(1.0)
    assert shares["completed"] == pytest.approx((codes == 0).mean())
    assert set(train["outcomes"]) == set(OUTCOMES)


def test_cli_text_and_json(rendered_store, capsys):
    assert main([str(rendered_store)]) == 0
    text = capsys.readouterr().out
    assert "[train] 5 doors" in text and "integrity: complete" in text and "zero:" in text
    assert "outcomes of the candidates: completed" in text
    assert main([str(rendered_store), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["complete"] is True and report["splits"]["test"]["doors"] == 2


def test_incomplete_blocks_are_named_and_left_out_of_the_statistics(rendered_copy, capsys):
    root = zarr.open_group(str(rendered_copy), mode="r+")
    root["train/block_complete"][1] = False
    report = inspect_store(rendered_copy)
    assert not report["complete"]
    assert report["problems"] == ["train: 1 of 3 blocks incomplete: [1]"]
    train = report["splits"]["train"]
    assert train["complete_doors"] == 3
    kept = np.asarray(root["train/rewards"][:])[[0, 1, 4]]
    assert train["rewards"]["mean"] == pytest.approx(kept.mean())
    assert main([str(rendered_copy)]) == 1
    out = capsys.readouterr().out
    assert "INCOMPLETE" in out and "blocks incomplete: [1]" in out


def test_missing_arrays_are_named(rendered_copy):
    shutil.rmtree(rendered_copy / "test" / "candidate_rewards")
    report = inspect_store(rendered_copy)
    assert "test/candidate_rewards is missing" in report["problems"]
    assert main([str(rendered_copy)]) == 1


def test_not_a_store_is_a_one_line_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main([str(tmp_path)])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not a door store" in err
