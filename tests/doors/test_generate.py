"""The generator: schema, labels that agree with the simulator, determinism, safe resumption.

``rendered_store`` (conftest.py) is the store of ``rendered_config`` made once, with one worker;
the other stores made here are compared with it."""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import zarr

import doors.data.generation as gen
import planning
from doors import DoorParams, __version__
from doors.data.generation import generate, generate_block
from doors.data.keypoints import KEYPOINTS
from doors.data.store import (
    DOORS_ONLY_VERSION,
    PARAM_FIELDS,
    GenerateConfig,
    array_specs,
    read_config,
)
from doors.errors import GenerateError, InvalidConfig
from doors.generate import main


def arrays_of(path: Path) -> dict[str, np.ndarray]:
    root = zarr.open_group(str(path), mode="r")
    config = read_config(root)
    return {
        f"{split}/{name}": np.asarray(root[f"{split}/{name}"][:])
        for split in ("train", "test")
        for name in [*array_specs(config, split), "block_complete"]
    }


def assert_same_store(a: Path, b: Path) -> None:
    left, right = arrays_of(a), arrays_of(b)
    assert left.keys() == right.keys()
    for name in left:
        np.testing.assert_array_equal(left[name], right[name], err_msg=name)


def test_schema_and_attributes(rendered_config, rendered_store):
    root = zarr.open_group(str(rendered_store), mode="r")
    assert root.attrs["schema_version"] == DOORS_ONLY_VERSION == 3  # doors alone: as before sliders
    assert root.attrs["config"] == rendered_config.to_dict()
    assert GenerateConfig.from_dict(root.attrs["config"]) == rendered_config
    assert root.attrs["seed"] == 7 and root.attrs["block_size"] == 2
    assert root.attrs["package_version"] == __version__
    for split, n in (("train", 5), ("test", 2)):
        expected = {
            "images": ((n, 2, 32, 32, 3), np.uint8),
            "image_angles": ((n, 2), np.float32),
            "actions": ((n, 3, 3), np.float32),
            "rewards": ((n, 3), np.float32),
            "outcomes": ((n, 3), np.int8),
            "optimal_action": ((n, 3), np.float32),
            "optimal_reward": ((n,), np.float32),
            "params/hinge_side": ((n,), np.float64),
            "params/width": ((n,), np.float64),
            "params/door_color": ((n, 3), np.float64),
        }
        if split == "test":
            expected["candidates"] = ((n, 4, 3), np.float32)
            expected["candidate_rewards"] = ((n, 4), np.float32)
            expected["candidate_outcomes"] = ((n, 4), np.int8)
        for name, (shape, dtype) in expected.items():
            array = root[f"{split}/{name}"]
            assert array.shape == shape and array.dtype == dtype, name
            assert array.chunks[0] == 2, name
            assert array.compressors, f"{name} is not compressed"
        assert root[f"{split}/params/json"].shape == (n,)
        assert np.asarray(root[f"{split}/block_complete"][:]).tolist() == [True] * (-(-n // 2))
    assert "candidates" not in root["train"]


def test_labels_are_the_simulators(rendered_store):
    root = zarr.open_group(str(rendered_store), mode="r")
    for split in ("train", "test"):
        texts = root[f"{split}/params/json"][:]
        for i, text in enumerate(texts):
            params = DoorParams.from_dict(json.loads(str(text)))
            for field in PARAM_FIELDS:
                stored = root[f"{split}/params/{field}"][i]
                value = getattr(params, field)
                if field == "hinge_side":
                    assert stored == (value == "right")
                else:
                    np.testing.assert_array_equal(stored, value)
            actions = root[f"{split}/actions"][i].astype(np.float64)
            rewards, outcomes = planning.rewards(params, actions, outcomes=True)
            np.testing.assert_allclose(root[f"{split}/rewards"][i], rewards, atol=1e-6)
            np.testing.assert_array_equal(root[f"{split}/outcomes"][i], outcomes)
            # Each stored outcome is the one the simulator's rollout of that action ends in.
            for action, code in zip(actions, outcomes, strict=True):
                assert planning.rollout(params, action).outcome == planning.OUTCOMES[code]
            optimal = planning.optimal_action(params)
            np.testing.assert_allclose(root[f"{split}/optimal_action"][i], optimal, rtol=1e-6)
            np.testing.assert_allclose(
                root[f"{split}/optimal_reward"][i],
                planning.rewards(params, optimal[None].astype(np.float32).astype(float))[0],
                atol=1e-6,
            )
            angles = root[f"{split}/image_angles"][i]
            assert ((angles >= 0) & (angles <= params.opening_limit)).all()
            if split == "test":
                candidates = root["test/candidates"][i].astype(np.float64)
                np.testing.assert_allclose(
                    root["test/candidate_rewards"][i],
                    planning.rewards(params, candidates),
                    atol=1e-6,
                )
    images = np.asarray(root["train/images"][:])
    assert images.std() > 10  # doors, not empty frames
    assert not (images[:, 0] == images[:, 1]).all()


def test_a_door_depends_only_on_seed_split_and_index(rendered_config):
    whole = generate_block(rendered_config, "train", 0, 4)
    part = generate_block(rendered_config, "train", 1, 3)
    for name, value in part.items():
        np.testing.assert_array_equal(value, whole[name][1:3], err_msg=name)
    test_split = generate_block(rendered_config, "test", 0, 2)
    assert (test_split["params/json"] != whole["params/json"][:2]).all()
    reseeded = generate_block(
        GenerateConfig(**{**rendered_config.to_dict(), "seed": 8}), "train", 0, 1
    )
    assert reseeded["params/json"][0] != whole["params/json"][0]


def test_randomised_appearance_changes_the_images_only(rendered_config):
    randomised = GenerateConfig(**{**rendered_config.to_dict(), "appearance": "randomised"})
    fixed, a = (
        generate_block(rendered_config, "train", 0, 3),
        generate_block(randomised, "train", 0, 3),
    )
    for name in ("params/json", "actions", "rewards", "keypoints", "image_angles"):
        np.testing.assert_array_equal(a[name], fixed[name], err_msg=name)
    # each door its own look: the background (the top-left corner) differs from door to door
    corners = {tuple(door[0, 0, 0]) for door in a["images"]}
    assert len(corners) == 3 and tuple(fixed["images"][0, 0, 0, 0]) not in corners
    # and a pure function of the door, as everything else
    np.testing.assert_array_equal(
        generate_block(randomised, "train", 1, 2)["images"], a["images"][1:2]
    )


def test_varied_appearance_changes_the_images_and_moves_the_keypoints_with_the_camera(
    rendered_config,
):
    from doors.data.keypoints import view_keypoints

    varied = GenerateConfig(**{**rendered_config.to_dict(), "appearance": "varied"})
    fixed, a = generate_block(rendered_config, "train", 0, 3), generate_block(varied, "train", 0, 3)
    for name in ("params/json", "actions", "rewards", "image_angles"):
        np.testing.assert_array_equal(a[name], fixed[name], err_msg=name)
    # each image its own look: the background differs from image to image, not only per door
    corners = {tuple(image[0, 0]) for door in a["images"] for image in door}
    assert len(corners) == a["images"].shape[0] * a["images"].shape[1]
    # the labels are the jittered camera's: off the fixed ones by at most the jitter's few pixels
    shift = np.abs(a["keypoints"] - fixed["keypoints"])
    assert 0.0 < np.median(shift) < 0.15 * rendered_config.resolution
    params, angles, cameras = gen.door_views(varied, "train", 1)
    keypoints, _ = view_keypoints(params, angles, cameras, rendered_config.resolution)
    np.testing.assert_allclose(a["keypoints"][1], keypoints, atol=1e-4)
    np.testing.assert_array_equal(generate_block(varied, "train", 1, 2)["images"], a["images"][1:2])


def test_depth_and_segmentation_on_request_leave_everything_else_unchanged(
    rendered_config, rendered_store
):
    from doors.data.channels import SEGMENTATION_CLASSES

    both = GenerateConfig(
        **{**rendered_config.to_dict(), "channels": ("segmentation", "rgb", "depth")}
    )
    assert both.channels == ("rgb", "depth", "segmentation")  # one spelling
    assert "channels" not in rendered_config.to_dict()  # an images-only store records none
    assert GenerateConfig.from_dict(both.to_dict()) == both and rendered_config.same_doors(both)
    rgb, more = generate_block(rendered_config, "train", 0, 3), generate_block(both, "train", 0, 3)
    assert set(more) == set(rgb) | {"depth", "segmentation"}
    for name, value in rgb.items():
        np.testing.assert_array_equal(more[name], value, err_msg=name)
    m, res = rendered_config.images, rendered_config.resolution
    assert more["depth"].shape == (3, m, res, res) and more["depth"].dtype == np.float32
    assert more["segmentation"].shape == (3, m, res, res) and more["segmentation"].dtype == np.uint8
    # where the labels see the handle, the segmentation mostly says handle, at a plausible depth
    handle, column = SEGMENTATION_CLASSES.index("handle"), KEYPOINTS.index("handle")
    seen = more["keypoint_visible"][..., column]
    pixels = np.clip(np.floor(more["keypoints"][..., column, :]).astype(int), 0, res - 1)
    doors, views = np.nonzero(seen)
    labels = more["segmentation"][doors, views, pixels[seen][:, 1], pixels[seen][:, 0]]
    assert (labels == handle).mean() > 0.7
    assert more["depth"][more["depth"] > 0].min() > 0.05 and more["depth"].max() < 2.0
    with pytest.raises(InvalidConfig, match="channels"):
        GenerateConfig(channels=("depth",))


def test_more_images_leave_the_doors_and_actions_unchanged(rendered_config):
    more = GenerateConfig(**{**rendered_config.to_dict(), "images": 3})
    a, b = generate_block(rendered_config, "train", 0, 2), generate_block(more, "train", 0, 2)
    for name in ("params/json", "actions", "rewards", "optimal_reward"):
        np.testing.assert_array_equal(a[name], b[name])


def test_same_arrays_with_one_and_two_workers(rendered_config, rendered_store, tmp_path):
    summary = generate(tmp_path / "doors", rendered_config, workers=2, progress=False)
    assert summary.doors == 7
    assert_same_store(rendered_store, tmp_path / "doors")


def test_resume_completes_an_interrupted_run_without_redoing_blocks(
    rendered_config, rendered_store, tmp_path, monkeypatch
):
    path = tmp_path / "doors"
    first = generate(path, rendered_config, workers=1, max_blocks=2, progress=False)
    assert first.blocks == 2 and first.remaining_blocks == 2
    flags = zarr.open_group(str(path), mode="r")["train/block_complete"][:]
    assert flags.tolist() == [True, True, False]

    computed = []
    run_block = gen.run_block
    monkeypatch.setattr(
        gen, "run_block", lambda c, s, b: computed.append((s, b)) or run_block(c, s, b)
    )
    second = generate(path, rendered_config, workers=1, resume=True, progress=False)
    assert computed == [("train", 2), ("test", 0)]
    assert second.remaining_blocks == 0
    assert_same_store(rendered_store, path)


def test_resume_redoes_a_block_written_but_not_marked(rendered_config, rendered_store, tmp_path):
    """A kill between a block's data and its flag: the block is redone whole."""
    path = tmp_path / "doors"
    generate(path, rendered_config, workers=1, progress=False)
    root = zarr.open_group(str(path), mode="r+")
    root["train/images"][2:4] = 0  # half-written data ...
    root["train/block_complete"][1] = False  # ... of a block not yet marked
    (path / "train" / "images" / "c" / "x.partial").write_bytes(b"torn")
    summary = generate(path, rendered_config, workers=1, resume=True, progress=False)
    assert summary.blocks == 1
    assert not list(path.rglob("*.partial"))
    assert_same_store(rendered_store, path)


@pytest.mark.slow  # a subprocess that imports the whole stack: ~5 s
def test_resume_of_a_killed_process(tmp_path):
    """SIGKILL the CLI as soon as its first block is marked; --resume gives the same store as
    an uninterrupted run."""
    config = GenerateConfig(
        n=12, n_test=1, images=2, actions=2, candidates=2, resolution=16, block_size=1
    )
    args = [
        "--n",
        "12",
        "--n-test",
        "1",
        "--images",
        "2",
        "--actions",
        "2",
        "--candidates",
        "2",
        "--resolution",
        "16",
        "--block-size",
        "1",
        "--workers",
        "1",
        "--no-progress",
    ]
    path = tmp_path / "killed"
    process = subprocess.Popen(
        [sys.executable, "-m", "doors.generate", *args, "--out", str(path)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    flag = path / "train" / "block_complete" / "c" / "0"
    deadline = time.monotonic() + 60
    while not flag.exists() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)
    process.send_signal(signal.SIGKILL)
    process.wait()
    flags = zarr.open_group(str(path), mode="r")["train/block_complete"][:]
    assert flags[0] and not flags.all(), "the kill came too late to test anything"
    assert main([*args, "--out", str(path), "--resume"]) == 0
    generate(tmp_path / "whole", config, workers=1, progress=False)
    root_a = zarr.open_group(str(path), mode="r")
    root_b = zarr.open_group(str(tmp_path / "whole"), mode="r")
    for split in ("train", "test"):
        for name in [*array_specs(config, split), "block_complete"]:
            np.testing.assert_array_equal(
                root_a[f"{split}/{name}"][:], root_b[f"{split}/{name}"][:], err_msg=name
            )


def test_existing_output_is_refused_and_kept(rendered_config, rendered_store, tmp_path, capsys):
    before = sorted(p.relative_to(rendered_store) for p in rendered_store.rglob("*"))
    with pytest.raises(GenerateError, match="--resume"):
        generate(rendered_store, rendered_config, workers=1, progress=False)
    with pytest.raises(SystemExit) as exit_info:
        main(["--n", "5", "--out", str(rendered_store), "--no-progress"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "exists" in err
    assert sorted(p.relative_to(rendered_store) for p in rendered_store.rglob("*")) == before

    other = tmp_path / "notes"
    other.mkdir()
    (other / "keep.txt").write_text("mine")
    with pytest.raises(GenerateError, match="not a door store"):
        generate(other, rendered_config, workers=1, overwrite=True, progress=False)
    assert (other / "keep.txt").read_text() == "mine"


def test_overwrite_replaces_and_resume_checks_the_config(rendered_config, rendered_store, tmp_path):
    path = tmp_path / "doors"
    generate(path, rendered_config, workers=1, progress=False)
    reseeded = GenerateConfig(**{**rendered_config.to_dict(), "seed": 8})
    with pytest.raises(GenerateError, match="seed: stored 7, asked 8"):
        generate(path, reseeded, workers=1, resume=True, progress=False)
    generate(path, reseeded, workers=1, overwrite=True, progress=False)
    root = zarr.open_group(str(path), mode="r")
    assert root.attrs["seed"] == 8
    assert (
        root["train/params/json"][0] != zarr.open_group(str(rendered_store))["train/params/json"][0]
    )
    assert not [p for p in path.parent.iterdir() if p.name.startswith(".")]  # no staging left


@pytest.mark.parametrize(
    ("args", "flag"),
    [
        (["--n", "0"], "--n"),
        (["--n-test", "-1"], "--n-test"),
        (["--resolution", "4"], "--resolution"),
        (["--preset", "castle"], "--preset"),
        (["--workers", "0"], "--workers"),
        (["--workers", "many"], "--workers"),
        (["--block-size", "0"], "--block-size"),
        (["--resume", "--overwrite"], "--overwrite"),
        (["--mechanisms", "lever"], "--mechanisms"),
        (["--mechanisms", "slider", "slider"], "--mechanisms"),
    ],
)
def test_bad_arguments_are_one_line_errors(args, flag, tmp_path, capsys):
    out = tmp_path / "doors"
    with pytest.raises(SystemExit) as exit_info:
        main([*args, "--out", str(out)])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and flag in err and "Traceback" not in err
    assert not out.exists()


def test_cli_prints_a_one_line_summary(tmp_path, capsys):
    out = tmp_path / "doors"
    code = main(
        [
            "--n",
            "2",
            "--n-test",
            "1",
            "--images",
            "1",
            "--actions",
            "2",
            "--candidates",
            "2",
            "--resolution",
            "16",
            "--out",
            str(out),
            "--workers",
            "1",
        ]
    )
    assert code == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1 and "3 doors" in lines[0] and "doors/s" in lines[0]
    assert "complete" in lines[0]


def test_every_generate_config_field_but_the_views_is_a_flag_that_sets_it(tmp_path, monkeypatch):
    seen = {}

    class Summary:
        def line(self, path):
            return f"wrote {path}"

    def fake_generate(path, config, **options):
        seen["config"] = config
        return Summary()

    monkeypatch.setattr("doors.generate.generate", fake_generate)
    argv = [
        "--n",
        "3",
        "--n-test",
        "2",
        "--images",
        "4",
        "--actions",
        "5",
        "--candidates",
        "6",
        "--resolution",
        "16",
        "--preset",
        "cabinet",
        "--seed",
        "7",
        "--block-size",
        "2",
        "--shading",
        "lit",
        "--out",
        str(tmp_path / "s"),
        "--no-progress",
    ]
    assert main(argv) == 0
    expected = GenerateConfig(
        n=3,
        n_test=2,
        images=4,
        actions=5,
        candidates=6,
        resolution=16,
        preset="cabinet",
        seed=7,
        block_size=2,
        shading="lit",
    )
    assert seen["config"] == expected


# Sliders ---------------------------------------------------------------------------------------
MIXED = {"n": 6, "n_test": 4, "images": 2, "actions": 4, "candidates": 5, "resolution": 24}


def mixed_config(**changes) -> GenerateConfig:
    return GenerateConfig(**{**MIXED, "block_size": 2, "mechanisms": ("door", "slider"), **changes})


@pytest.fixture(scope="module")
def mixed_store(tmp_path_factory):
    path = tmp_path_factory.mktemp("mixed") / "store"
    generate(path, mixed_config(), workers=1, progress=False)
    return path


def test_a_mixed_store_alternates_the_kinds_and_holds_each_ones_parameters(mixed_store):
    from doors import MECHANISMS, SliderParams
    from doors.data.keypoints import SLIDER_KEYPOINTS, slider_points
    from doors.data.store import SCHEMA_VERSION, param_fields

    root = zarr.open_group(str(mixed_store), mode="r")
    assert root.attrs["schema_version"] == SCHEMA_VERSION == 4
    assert root.attrs["config"]["mechanisms"] == ["door", "slider"]
    config = read_config(root)
    for split in ("train", "test"):
        kinds = root[f"{split}/kind"][:]
        expected = [MECHANISMS.index(config.kind(i)) for i in range(config.n_doors(split))]
        assert kinds.tolist() == expected == [0, 1] * (len(kinds) // 2)
        actions = root[f"{split}/actions"][:]
        assert actions.shape[-1] == 4 and set(np.unique(actions[..., 3])) == {0.0, 1.0}
        texts = root[f"{split}/params/json"][:]
        for index, text in enumerate(texts):
            data = json.loads(str(text))
            kind = config.kind(index)
            assert ("travel" in data) == (kind == "slider")
            for name in param_fields(config.mechanisms):
                value = np.asarray(root[f"{split}/params/{name}"][index])
                assert np.all(np.isnan(value)) == (name not in data), (kind, name)
    # a slider's labels: its rewards, optimum and keypoints are the simulator's
    slider = SliderParams.from_dict(json.loads(str(root["test/params/json"][1])))
    optimal = root["test/optimal_action"][1]
    np.testing.assert_allclose(optimal, planning.optimal_action(slider), rtol=1e-6, atol=1e-7)
    assert root["test/optimal_reward"][1] == pytest.approx(slider.reach, rel=1e-5)
    candidates = root["test/candidates"][1].astype(np.float64)
    np.testing.assert_allclose(
        root["test/candidate_rewards"][1], planning.rewards(slider, candidates), rtol=1e-5,
        atol=1e-7,
    )  # fmt: skip
    params, angles, cameras = gen.door_views(config, "test", 1)
    assert params == slider and np.all((slider.lower <= angles) & (angles <= slider.upper))
    world = slider_points(slider, float(angles[0]))
    np.testing.assert_allclose(
        root["test/keypoints"][1, 0], cameras[0].project(world, 24, 24), atol=1e-3
    )
    assert SLIDER_KEYPOINTS[-1] == KEYPOINTS[-1] == "handle"


def test_a_mixed_store_is_the_same_with_two_workers_and_after_a_resume(mixed_store, tmp_path):
    generate(tmp_path / "two", mixed_config(), workers=2, progress=False)
    assert_same_store(mixed_store, tmp_path / "two")
    partial = generate(
        tmp_path / "resumed", mixed_config(), workers=1, max_blocks=2, progress=False
    )
    assert partial.remaining_blocks > 0
    generate(tmp_path / "resumed", mixed_config(), workers=1, resume=True, progress=False)
    assert_same_store(mixed_store, tmp_path / "resumed")
    with pytest.raises(GenerateError, match="mechanisms"):
        generate(tmp_path / "resumed", mixed_config(mechanisms=("door",)), resume=True)


def test_a_mixed_stores_doors_are_the_door_stores_and_a_slider_store_holds_lines(mixed_store):
    doors_only = GenerateConfig(**MIXED, block_size=2)
    for index in (0, 2):
        mixed_door, door = (
            gen.door_views(mixed_config(), "train", index),
            gen.door_views(doors_only, "train", index),
        )
        assert mixed_door[0] == door[0]
        np.testing.assert_array_equal(mixed_door[1], door[1])
    sliders = generate_block(mixed_config(mechanisms=("slider",)), "train", 0, 2)
    assert sliders["actions"].shape == (2, 4, 4) and np.all(sliders["actions"][..., 3] == 1)
    assert "kind" in sliders and np.all(sliders["kind"] == 1)


def test_the_mechanisms_need_a_slider_preset_and_name_each_kind_once():
    from doors.errors import UnknownMechanism

    with pytest.raises(UnknownMechanism, match="lever"):
        mixed_config(mechanisms=("door", "lever"))
    with pytest.raises(InvalidConfig, match="each kind once"):
        mixed_config(mechanisms=())
    assert mixed_config(mechanisms=("slider", "door")).mechanisms == ("door", "slider")
    assert "mechanisms" not in GenerateConfig().to_dict()  # a door store's config is unchanged


def test_inspect_reports_each_kind_and_show_draws_sliders(mixed_store, tmp_path):
    from doors.data.inspection import format_report, inspect_store
    from doors.data.sheet import contact_sheet

    report = inspect_store(mixed_store, verify=True)
    assert report["whole"]
    kinds = report["splits"]["train"]["kinds"]
    assert {kind: part["items"] for kind, part in kinds.items()} == {"door": 3, "slider": 3}
    assert "travel" in kinds["slider"]["params"] and "travel" not in kinds["door"]["params"]
    assert kinds["slider"]["optimal_action"]["radius"]["max"] == 0.0
    text = format_report(report)
    assert "[slider] 3 items" in text and "[door] 3 items" in text
    out = contact_sheet(mixed_store, "train", 2, tmp_path / "sheet.png")
    assert out.stat().st_size > 1000
