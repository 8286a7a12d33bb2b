"""doors.data.store, the store format's one home: opening, schema checks, renderer-free readers."""

from __future__ import annotations

import subprocess
import sys

import pytest
import zarr
from _tiny_store import write_splits, write_store

from doors.data.inspection import inspect_store
from doors.data.store import (
    DOORS_ONLY_VERSION,
    SCHEMA_VERSION,
    GenerateConfig,
    open_store,
    open_test_split,
    read_config,
)
from doors.errors import DatasetError


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return write_store(tmp_path_factory.mktemp("store") / "doors", n_train=10, n_test=4)


def test_a_fixture_store_is_a_whole_store_of_the_real_format(store):
    # The fixtures write through the generator's writer, digests included, so the readers'
    # strictest check passes on them and would fail if the fixtures drifted from the format.
    report = inspect_store(store, verify=True)
    assert report["whole"], report["problems"]
    assert report["verify"]["digests_checked"] == report["verify"]["blocks_checked"] > 0
    config = read_config(open_store(store))
    assert config.n == 10 and config.candidates == 8


def test_open_store_names_what_is_wrong(store, tmp_path):
    with pytest.raises(DatasetError, match="does not exist"):
        open_store(tmp_path / "missing")
    (tmp_path / "file").write_text("x")
    with pytest.raises(DatasetError, match="not a directory"):
        open_store(tmp_path / "file")
    (tmp_path / "empty").mkdir()
    with pytest.raises(DatasetError, match="not a door store"):
        open_store(tmp_path / "empty")
    zarr.open_group(str(store), mode="r+").attrs["schema_version"] = SCHEMA_VERSION + 1
    try:
        for reader in (open_store, open_test_split):
            with pytest.raises(DatasetError, match=f"schema_version {SCHEMA_VERSION + 1}"):
                reader(store)
    finally:
        zarr.open_group(str(store), mode="r+").attrs["schema_version"] = DOORS_ONLY_VERSION


def test_a_store_of_another_schema_version_says_what_to_do(store):
    root = zarr.open_group(str(store), mode="r+")
    try:
        root.attrs["schema_version"] = DOORS_ONLY_VERSION - 1
        with pytest.raises(DatasetError, match=r"older store format\); regenerate it"):
            open_store(store)
        root.attrs["schema_version"] = SCHEMA_VERSION + 1
        with pytest.raises(DatasetError, match="a newer store format"):
            open_store(store)
    finally:
        root.attrs["schema_version"] = DOORS_ONLY_VERSION


def test_the_writer_refuses_arrays_the_schema_does_not_have(tmp_path):
    config = GenerateConfig(n=2, n_test=2, images=1, actions=1, candidates=1, resolution=8)
    with pytest.raises(KeyError, match="not in the store's schema"):
        write_splits(tmp_path / "s", config, {"test": {"extra": [0, 0]}})


def test_open_test_split_checks_the_arrays_evaluation_reads(store, tmp_path):
    assert open_test_split(store)["candidates"].shape == (4, 8, 3)
    other = write_store(tmp_path / "partial", n_train=4, n_test=2)
    del zarr.open_group(str(other), mode="r+")["test/candidate_rewards"]
    with pytest.raises(DatasetError, match="lacks test arrays candidate_rewards"):
        open_test_split(other)


@pytest.mark.parametrize(
    "module",
    [
        "doors.inspect",
        "doors.show",
        "doors.data.inspection",
        "doors.data.sheet",
        "doors.data.dataset",
        "learning.evaluate",
    ],
)
def test_readers_load_no_renderer(module):
    code = (
        f"import sys, {module}; "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('pyrender', 'OpenGL') "
        "or m in ('doors.data.render', 'doors.data.generation')))"
    )
    loaded = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.strip()
    assert loaded == "[]"


def test_same_doors_ignores_the_look_and_nothing_else():
    from dataclasses import fields, replace

    from doors.data.store import LOOK_FIELDS, GenerateConfig

    base = GenerateConfig(n=10, n_test=2)
    for look in (replace(base, appearance="varied"), replace(base, shading="lit")):
        assert base.same_doors(look) and look.same_doors(base)
    changed = {"n": 11, "n_test": 3, "images": 3, "actions": 4, "candidates": 5, "seed": 1}
    changed |= {"resolution": 32, "preset": "cabinet", "block_size": 5}
    changed |= {"mechanisms": ("door", "slider")}
    for name, value in changed.items():
        assert not base.same_doors(replace(base, **{name: value})), name
    # every field is either a look field or one that decides the doors
    assert {f.name for f in fields(GenerateConfig)} == {*LOOK_FIELDS, *changed, "views"}
