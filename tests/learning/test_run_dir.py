"""learning.training.run_dir: a run directory's files, and what a resume keeps of them."""

from __future__ import annotations

import json

import pytest

from learning.errors import ConfigError, RunDirError
from learning.training.run_dir import (
    append_metrics,
    refuse_changes,
    refuse_existing,
    start_run_dir,
    truncate_metrics,
    up_to,
)


def test_a_fresh_run_directory_holds_its_config_and_no_metrics(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "last.pt").write_text("stale")
    start_run_dir(out, ("config.json", "metrics.jsonl", "last.pt"), {"lr": 0.1})
    assert json.loads((out / "config.json").read_text()) == {"lr": 0.1}
    assert (out / "metrics.jsonl").read_text() == ""
    assert not (out / "last.pt").exists()


def test_an_existing_run_needs_resume_or_overwrite(tmp_path):
    (tmp_path / "config.json").write_text("{}")
    files = ("config.json", "last.pt")
    with pytest.raises(RunDirError, match=r"already holds a run \(config.json\); pass --resume"):
        refuse_existing(tmp_path, files, "a run", resume=False, overwrite=False)
    assert refuse_existing(tmp_path, files, "a run", resume=True, overwrite=False) == [
        "config.json"
    ]
    assert refuse_existing(tmp_path / "new", files, "a run", False, False) == []
    with pytest.raises(ConfigError, match="exclude each other"):
        refuse_existing(tmp_path, files, "a run", resume=True, overwrite=True)


def test_a_resume_names_every_field_it_may_not_change(tmp_path):
    refuse_changes(tmp_path, [])
    with pytest.raises(ConfigError, match="with a different lr, seed$"):
        refuse_changes(tmp_path, iter(["lr", "seed"]))


def test_a_resume_keeps_the_metrics_lines_its_rule_accepts(tmp_path):
    path = tmp_path / "metrics.jsonl"
    for epoch in (1, 2, 3):
        append_metrics(path, {"epoch": epoch, "loss": 1.0 / epoch})
    path.write_text(path.read_text() + "\n")  # a blank line, as an editor may leave
    truncate_metrics(path, up_to(2))
    assert [json.loads(line)["epoch"] for line in path.read_text().splitlines()] == [1, 2]
    truncate_metrics(path, lambda record: record["loss"] < 1)
    assert [json.loads(line)["epoch"] for line in path.read_text().splitlines()] == [2]
    truncate_metrics(tmp_path / "none.jsonl", up_to(5))  # a run killed before its first line
    assert (tmp_path / "none.jsonl").read_text() == ""
