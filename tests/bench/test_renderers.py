"""bench.renderers: the contact sheet and the front-end's errors on both renderers' images."""

from __future__ import annotations

import json

from bench.renderers import main


def test_the_sheet_and_the_front_ends_errors_on_both_renderers(
    rendered_store_64, trained_frontend, tmp_path
):
    _, frontend = trained_frontend
    argv = ["--data", str(rendered_store_64), "--frontend", str(frontend), "--doors", "3"]
    assert main([*argv, "--sheet", "2", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "contact_sheet.png").stat().st_size > 5000
    report = json.loads((tmp_path / "renderers.json").read_text())
    assert report["doors"] == 3 and report["views_per_door"] == 3
    for name in ("pyrender", "mujoco"):
        assert set(report[name]["geometry_error_spread"]) == {"handle_offset", "width"}
        assert len(report[name]["keypoint_median_px"]) == 5


def test_a_bad_count_is_a_one_line_error(cli_error):
    assert "--sheet must be at least 1" in cli_error(main, ["--sheet", "0"])
