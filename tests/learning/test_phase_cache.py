"""learning.phase_cache: a label-free phase (the NS's pretraining, the probe's reader) trained
once per seed and reused at every labeled fraction, bit-identical to training it in place."""

from __future__ import annotations

import dataclasses
import json

import pytest
import torch
from _tiny_store import write_store
from learning_fakes import tiny_config

from learning.phase_cache import phase_key
from learning.train import train


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return write_store(tmp_path_factory.mktemp("store") / "doors", n_train=24, block_size=8)


def weights(run, name="best.pt") -> dict:
    return torch.load(run / name, weights_only=False)["model"]


def metrics_lines(run) -> list[dict]:
    """metrics.jsonl without the timings (the only thing a reused phase may change)."""
    lines = [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]
    timing = ("seconds", "images_per_second", "doors_per_second")
    return [{k: v for k, v in line.items() if k not in timing} for line in lines]


@pytest.mark.parametrize("model", ["ns", "probe"])
def test_a_reused_phase_trains_the_run_bit_identically_to_training_it_in_place(
    model, store, tmp_path
):
    cache = tmp_path / "phases"
    first = train(
        tiny_config(store, tmp_path / "a", model=model, labeled=0.5, phase_cache=str(cache)),
        progress=False,
    )
    [entry] = [p for p in cache.iterdir() if p.is_dir()]
    assert entry.name.startswith(f"{model}_pretrain_s0_") and (entry / "phase.json").is_file()
    reused = train(
        tiny_config(store, tmp_path / "b", model=model, labeled=0.25, phase_cache=str(cache)),
        progress=False,
    )
    in_place = train(tiny_config(store, tmp_path / "c", model=model, labeled=0.25), progress=False)
    assert [p for p in cache.iterdir() if p.is_dir()] == [entry]  # nothing trained again
    a, b = weights(reused), weights(in_place)
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
    assert metrics_lines(reused) == metrics_lines(in_place)
    summary = json.loads((reused / "summary.json").read_text())
    assert summary["reused_phases"] == ["pretrain"]
    assert "reused_phases" not in json.loads((first / "summary.json").read_text())
    # The phase itself is the same at every fraction: the run that filled the cache has it too.
    pretrained = {
        k: v for k, v in weights(first).items() if k.split(".")[0] in ("statistician", "reader")
    }
    assert all(torch.equal(v, a[k]) for k, v in pretrained.items())


def test_a_changed_field_the_phase_reads_retrains_it_and_the_others_do_not(store, tmp_path):
    cache = tmp_path / "phases"
    cfg = tiny_config(store, tmp_path / "a", model="ns", phase_cache=str(cache))
    key, inputs = phase_key(cfg, "pretrain")
    assert inputs["config"]["epochs"] == 2 and "labeled" not in inputs["config"]
    unread = {"labeled": 0.1, "finetune_epochs": 9, "val_fraction": 0.3, "threads": 1, "out": "x"}
    for name, value in unread.items():
        assert phase_key(dataclasses.replace(cfg, **{name: value}), "pretrain")[0] == key, name
    for name, value in (("lr", 1e-2), ("epochs", 3), ("seed", 1), ("batch_size", 4)):
        assert phase_key(dataclasses.replace(cfg, **{name: value}), "pretrain")[0] != key, name
    other_store = write_store(tmp_path / "other", n_train=24, block_size=8, seed=5)
    other = dataclasses.replace(cfg, data=str(other_store))
    assert phase_key(other, "pretrain")[0] != key  # other doors: another store digest
    train(cfg, progress=False)
    train(dataclasses.replace(cfg, out=str(tmp_path / "b"), lr=1e-2), progress=False)
    assert len([p for p in cache.iterdir() if p.is_dir()]) == 2  # the changed lr retrained
