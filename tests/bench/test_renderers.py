"""bench.renderers: the contact sheet and the front-end's errors on both renderers' images and
on corrupted ones."""

from __future__ import annotations

import json

from bench.renderers import main


def test_the_sheet_and_the_front_ends_errors_on_both_renderers_and_the_corruptions(
    rendered_store_64, trained_frontend, tmp_path
):
    _, frontend = trained_frontend
    argv = ["--data", str(rendered_store_64), "--frontend", str(frontend), "--doors", "3"]
    argv += ["--corruptions", "gaussian_noise", "contrast"]
    assert main([*argv, "--sheet", "2", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "contact_sheet.png").stat().st_size > 5000
    report = json.loads((tmp_path / "renderers.json").read_text())
    assert report["doors"] == 3 and report["views_per_door"] == 3
    assert report["command"].endswith("--corruptions gaussian_noise contrast")
    names = ["store", "mujoco"] + [
        f"{c} {s}" for c in ("gaussian_noise", "contrast") for s in (1, 2, 3)
    ]
    assert list(report["images"]) == names
    for errors in report["images"].values():
        assert set(errors["geometry_error_spread"]) == {"handle_offset", "width"}
        assert len(errors["keypoint_median_px"]) == 5
    store, worst = report["images"]["store"], report["images"]["contrast 3"]
    assert worst["geometry_error_spread"]["width"] != store["geometry_error_spread"]["width"]
    table = (tmp_path / "renderers.md").read_text()
    assert table.count("\n| ") == 1 + len(names)  # the header and a row per kind of images


def test_a_bad_count_is_a_one_line_error(cli_error):
    assert "--sheet must be a positive integer, got 0" in cli_error(main, ["--sheet", "0"])
