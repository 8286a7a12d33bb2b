"""doors.data.integrity: per-block digests, inspect --verify, generate --resume --repair, and
readers that name the damaged block instead of dying in a codec.

The store is conftest.py's rendered one: 5 training doors in 3 blocks, 2 test doors in 1."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import zarr

from doors import inspect as inspect_cli
from doors.data.dataset import DoorDataset
from doors.data.generation import generate_block
from doors.data.integrity import block_digest, read_split
from doors.data.store import DIGEST_ARRAY, array_specs, read_config
from doors.errors import DamagedStore
from doors.generate import main as generate_main
from doors.show import main as show_main


def status(main, argv) -> int:
    """The exit status of a CLI ``main``, whether it returns it or exits with it."""
    try:
        return main(argv)
    except SystemExit as exit_info:
        return exit_info.code


def all_arrays(path: Path) -> dict[str, np.ndarray]:
    root = zarr.open_group(str(path), mode="r")
    config = read_config(root)
    names = {
        split: [*array_specs(config, split), "block_complete", DIGEST_ARRAY]
        for split in ("train", "test")
    }
    return {
        f"{split}/{name}": np.asarray(root[f"{split}/{name}"][:])
        for split, split_names in names.items()
        for name in split_names
    }


def chunk(path: Path, split: str, name: str, block: int) -> Path:
    """The file of the chunk holding ``block`` of an array (the first chunk of other axes)."""
    array = zarr.open_group(str(path), mode="r")[f"{split}/{name}"]
    key = array.metadata.encode_chunk_key((block,) + (0,) * (array.ndim - 1))
    return path / split / name / key


def damage(path: Path) -> set[tuple[str, int]]:
    """Truncate an image chunk, delete a rewards chunk (zarr then reads zeros, silently) and
    overwrite a parameter chunk with garbage; returns the damaged (split, block)s."""
    images = chunk(path, "train", "images", 1)
    images.write_bytes(images.read_bytes()[:40])
    chunk(path, "train", "rewards", 2).unlink()
    chunk(path, "test", "params/handle_offset", 0).write_bytes(b"\x00" * 16)
    return {("train", 1), ("train", 2), ("test", 0)}


def test_each_block_stores_the_digest_of_its_arrays(rendered_store, rendered_config):
    root = zarr.open_group(str(rendered_store), mode="r")
    start, stop = rendered_config.block_range("test", 0)
    expected = block_digest(generate_block(rendered_config, "test", start, stop))
    assert str(root[f"test/{DIGEST_ARRAY}"][0]) == expected
    assert expected.startswith("sha256:") and len(expected) == len("sha256:") + 64


def test_the_digest_depends_on_every_value_and_not_on_the_container():
    arrays = {"a": np.arange(6, dtype=np.float32).reshape(2, 3), "s": np.array(["x", "yz"], object)}
    same = {"s": np.array(["x", "yz"]), "a": arrays["a"].copy()}
    assert block_digest(arrays) == block_digest(same)
    changed = dict(arrays, a=arrays["a"] + np.float32(1e-6))
    assert block_digest(changed) != block_digest(arrays)
    assert block_digest(dict(arrays, s=np.array(["xy", "z"], object))) != block_digest(arrays)


def test_verify_of_a_whole_store_exits_0(rendered_store, capsys):
    assert inspect_cli.main([str(rendered_store), "--verify"]) == 0
    out = capsys.readouterr().out
    assert "integrity: complete (4 blocks decoded, 4 digests recomputed)" in out


def test_without_verify_inspect_says_it_read_only_the_flags(rendered_copy, capsys):
    damage(rendered_copy)
    inspect_cli.main([str(rendered_copy)])
    assert "completion flags only" in capsys.readouterr().out


def test_verify_names_every_damaged_block_and_exits_1(rendered_copy, capsys):
    damaged = damage(rendered_copy)
    assert inspect_cli.main([str(rendered_copy), "--verify", "--json", "--workers", "2"]) == 1
    report = json.loads(capsys.readouterr().out)
    found = {(d["split"], d["block"]) for d in report["verify"]["damaged"]}
    assert found == damaged and not report["whole"]
    assert inspect_cli.main([str(rendered_copy), "--verify"]) == 1
    assert "--resume --repair" in capsys.readouterr().out


def test_repair_makes_the_store_bit_identical_to_a_clean_one(rendered_store, rendered_copy, capsys):
    damage(rendered_copy)
    argv = ["--out", str(rendered_copy), "--resume", "--repair", "--no-progress"]
    assert generate_main(argv) == 0
    assert "3 damaged blocks found and regenerated" in capsys.readouterr().out
    left, right = all_arrays(rendered_store), all_arrays(rendered_copy)
    for name in left:
        np.testing.assert_array_equal(left[name], right[name], err_msg=name)
    assert inspect_cli.main([str(rendered_copy), "--verify"]) == 0


def test_repair_needs_resume(rendered_copy, capsys):
    assert status(generate_main, ["--out", str(rendered_copy), "--repair"]) == 2
    assert "--repair needs --resume" in capsys.readouterr().err


def test_a_store_that_lost_its_digests_is_damaged_not_decoded_only(rendered_copy, capsys):
    """Every store of the schema has digests: one without them was damaged, not written so."""
    for split in ("train", "test"):
        shutil.rmtree(rendered_copy / split / DIGEST_ARRAY)
    assert inspect_cli.main([str(rendered_copy), "--verify", "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["verify"]["digests_checked"] == 0
    assert len(report["verify"]["damaged"]) == report["verify"]["blocks_checked"] == 4


def test_readers_name_the_store_split_and_block(rendered_copy, capsys):
    damage(rendered_copy)
    dataset = DoorDataset(rendered_copy, "train", 1.0, 0)
    assert len(dataset[0]["images"]) == 2  # block 0 is whole
    with pytest.raises(DamagedStore) as info:
        dataset[2]  # block 1: the truncated image chunk
    assert (info.value.split, info.value.block) == ("train", 1)
    assert "--resume --repair" in str(info.value)
    with pytest.raises(DamagedStore, match="test block 0"):
        read_split(zarr.open_group(str(rendered_copy), mode="r")["test"], "params/handle_offset")
    sheet = rendered_copy / "s.png"
    argv = [str(rendered_copy), "--start", "2", "--doors", "1", "--out", str(sheet)]
    assert status(show_main, argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "train block 1 is damaged" in err[0]
    assert not sheet.exists()


def test_training_on_a_damaged_store_is_a_one_line_error(rendered_copy, tmp_path, capsys):
    from learning.train import main as train_main

    damage(rendered_copy)
    run = tmp_path / "run"
    argv = ["--data", str(rendered_copy), "--out", str(run), "--epochs", "1", "--quiet"]
    assert train_main([*argv, "--labeled", "1.0", "--threads", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is damaged" in err[0] and "--resume --repair" in err[0]
