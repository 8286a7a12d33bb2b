"""doors.show and doors.data.sheet: a contact sheet of the doors of complete blocks, one row per
door.

The store is conftest.py's rendered one (5 training doors in blocks of 2, 2 test doors)."""

import matplotlib.image
import pytest
import zarr

from doors.data.sheet import contact_sheet, door_caption, select_doors
from doors.data.store import open_store, read_config
from doors.show import main


def test_sheet_has_one_row_per_door(rendered_store, tmp_path):
    heights = []
    for n in (1, 3):
        out = contact_sheet(rendered_store, "train", n, tmp_path / f"sheet{n}.png")
        image = matplotlib.image.imread(out)
        assert image.ndim == 3 and image.std() > 0.05  # drawn, not blank
        heights.append(image.shape[0])
    assert heights[1] > 2.5 * heights[0]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary left


def test_only_doors_of_complete_blocks_are_shown(rendered_copy):
    root = open_store(rendered_copy)
    config = read_config(root)
    assert select_doors(root, config, "train", 8) == [0, 1, 2, 3, 4]
    assert select_doors(root, config, "train", 2, start=3) == [3, 4]
    zarr.open_group(str(rendered_copy), mode="r+")["train/block_complete"][0] = False
    assert select_doors(root, config, "train", 2) == [2, 3]


def test_caption_names_the_kinematics_and_rewards():
    params = {
        "hinge_side": "left",
        "handle_offset": 0.081,
        "opening_limit": 2.0,
        "width": 0.12,
        "height": 0.1,
    }
    text = door_caption(params, [0.012, 0.0], 0.15, [0, 2])
    assert "left hinge" in text and "8.1 cm" in text and "115°" in text
    assert "rewards [cm]: 1.2c 0.0j" in text and "optimum 15.0" in text and "j jammed" in text


def test_cli(rendered_store, tmp_path, capsys):
    out = tmp_path / "test.png"
    assert main([str(rendered_store), "--split", "test", "--doors", "2", "--out", str(out)]) == 0
    assert out.exists() and str(out) in capsys.readouterr().out
    for args in (["--doors", "0"], ["--split", "valid"], ["--start", "9"]):
        with pytest.raises(SystemExit) as exit_info:
            main([str(rendered_store), *args, "--out", str(out)])
        assert exit_info.value.code == 2
        assert capsys.readouterr().err.count("\n") == 1
    with pytest.raises(SystemExit):
        main([str(tmp_path), "--out", str(out)])
