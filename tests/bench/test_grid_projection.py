"""bench.grid_projection: the grid's steps counted as learning.train takes them, shared phases
paid once."""

from __future__ import annotations

import json
import math

import pytest

from bench.grid_projection import PhaseCost, projected_runs, run_steps
from learning.config import TrainConfig
from learning.experiments import RunSpec
from learning.train import train


@pytest.mark.parametrize("model", ["ssnp", "ns"])
def test_run_steps_are_the_steps_learning_train_takes(model, rendered_store, tmp_path):
    cfg = TrainConfig(model=model, data=str(rendered_store), labeled=0.5, out=str(tmp_path),
                      epochs=2, finetune_epochs=3, batch_size=2, threads=1)  # fmt: skip
    run = train(cfg, progress=False)
    lines = [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]
    taken: dict[str, int] = {}
    for line in lines:
        doors = round(line["doors_per_second"] * line["seconds"])
        taken[line["phase"]] = taken.get(line["phase"], 0) + math.ceil(doors / cfg.batch_size)
    counted = run_steps(RunSpec(model, 0.5, 0, 2), 5, {}, base=cfg)
    assert {part.phase: part.steps for part in counted} == taken
    assert [part.shared_as is not None for part in counted] == [model == "ns", False][: len(taken)]


def test_a_shared_phase_is_paid_by_the_first_run_of_its_seed():
    cost = PhaseCost(step_seconds=1.0, validate_seconds_per_door=0.0, doors_per_step=32,
                     images_per_step=320)  # fmt: skip
    costs = {("ns", 10): {"pretrain": cost, "finetune": cost}}
    specs = [RunSpec("ns", f, seed, 10) for f in (0.1, 0.5) for seed in (0, 1)]
    shared = projected_runs(specs, costs, 8000, {})
    unshared = projected_runs(specs, costs, 8000, {}, shared=False)
    pretrain = next(p.steps for p in run_steps(specs[0], 8000, {}) if p.phase == "pretrain")
    assert shared[:2] == unshared[:2]  # each seed's first run trains it
    assert [u - s for u, s in zip(unshared[2:], shared[2:], strict=True)] == [pretrain] * 2


def test_bad_input_is_one_line_and_status_2(rendered_store, tmp_path, cli_error):
    from bench.grid_projection import main
    from bench.profile_training import main as profile_main

    assert "is not a door store" in cli_error(main, ["--data", str(tmp_path)])
    assert "--cores must be a positive integer, got 0" in cli_error(
        main, ["--data", str(rendered_store), "--cores", "0"]
    )
    assert "--step-budget must be a positive integer, got 0" in cli_error(
        main, ["--data", str(rendered_store), "--step-budget", "0"]
    )
    assert "expected MODEL=N" in cli_error(main, ["--epochs", "ssnp=0"])
    assert "is not a door store" in cli_error(profile_main, ["--data", str(tmp_path)])


def test_the_ssnps_default_step_budget_sets_its_epochs_per_fraction():
    # On the default store: 338, 300 and 238 SSNP steps an epoch at 10, 25 and 50 % labeled,
    # so the steps of its budget, 8 epochs at 10 % (2704), are 8, 10 and 12 epochs.
    budget = TrainConfig(step_budget=2704)
    epochs = {}
    for fraction in (0.1, 0.25, 0.5):
        spec = RunSpec("ssnp", fraction, 0, 10)
        per_epoch = run_steps(spec, 8000, {"ssnp": 1})[0].steps  # explicit epochs: no budget
        default = run_steps(spec, 8000, {})[0].steps
        assert default == run_steps(spec, 8000, {}, base=budget)[0].steps
        epochs[fraction] = default / per_epoch
    assert epochs == {0.1: 8, 0.25: 10, 0.5: 12}
    ns = run_steps(RunSpec("ns", 0.1, 0, 10), 8000, {}, base=budget)  # not a joint model
    assert ns == run_steps(RunSpec("ns", 0.1, 0, 10), 8000, {})
