"""The grid's training time projected from measured step times, before anyone waits for it.

    python -m bench.grid_projection --data data/doors              # the paper's grid, 2 cores
    python -m bench.grid_projection --data data/doors --epochs ssnp=8 --out projection.json
    python -m bench.grid_projection --data data/doors --step-budget 2704

Each phase of each model (and the SSNP at each ablation image count) is timed on ``--data``:
``--steps`` optimiser steps of the phase as ``learning.train`` takes them (the loader's batches,
the loss, backward, clipping, Adam and, for the SSNP, its action-model steps), one torch
thread, after two warm-up steps; and its validation, once. Each run of the grid
(``learning.experiments.plan_grid`` at the defaults) then costs its phases' steps, counted with
``learning.train``'s own rules for a store of ``--doors`` training doors (the labeled subset,
the validation split, the labeled repeats, the step caps), times those step times, plus one
validation per epoch scaled to its validation doors. A label-free phase (the NS's pretraining,
the probe's reader) is paid once per seed, as ``learning.phase_cache`` makes it. The runs are
replayed in the grid's order on ``--cores`` one-thread workers (``bench.grid_schedule``).

A projection, not a measurement: it leaves out evaluation (about 10 s a run, the committed
``metrics.json``'s ``eval_seconds``), the deployments, and what two runs at once cost each other
(``bench.bench_training --jobs``).
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import tempfile
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from doors.atomic import write_json
from doors.cli import needs_extra, options_parser, run_cli
from doors.config_flags import check_positive, from_flags

with needs_extra(__name__, "learning"):
    import torch

    from bench.grid_schedule import makespan
    from doors.data.store import array_shape, open_test_split
    from learning.config import TrainConfig
    from learning.data import Featurizer, epoch_doors
    from learning.experiments import (
        DEFAULT_FRACTIONS,
        DEFAULT_IMAGES_PER_DOOR,
        DEFAULT_SEEDS,
        RunSpec,
        plan_grid,
    )
    from learning.models import build_model
    from learning.registry import grid_models
    from learning.training.budget import door_splits, resolved
    from learning.training.loop import PhaseTraining, context_batches, start_run
    from learning.training.optim import optimiser_step
    from learning.training.plan import prepare
    from learning.training.schedule import epoch_generator, phases


@dataclass(frozen=True)
class PhaseCost:
    """What one phase of a model costs on the machine: seconds per optimiser step (its action
    steps included) and per validated door."""

    step_seconds: float
    validate_seconds_per_door: float
    doors_per_step: int
    images_per_step: int


def time_phases(
    model: str, data: str, images_per_door: int, steps: int, epochs: int | None = None
) -> dict[str, PhaseCost]:
    """Each phase of ``model``'s run at 10 % labeled, seed 0, on ``data``, timed (one thread)."""
    torch.set_num_threads(1)
    with tempfile.TemporaryDirectory(prefix="projection-") as out:
        cfg = TrainConfig(model=model, data=data, out=out, device="cpu", threads=1,
                          images_per_door=images_per_door, epochs=epochs)  # fmt: skip
        plan = prepare(cfg, overwrite=True)
        torch.manual_seed(0)
        run = start_run(plan, Featurizer(plan.dataset.preset, plan.dataset.primitives))
        costs, first = {}, 0
        for phase in phases(run.model, plan.cfg):
            training = PhaseTraining(run, phase, first, None)
            costs[phase.name] = _time_phase(run, phase, training, steps)
            first += phase.epochs
    return costs


def _time_phase(run: Any, phase: Any, training: Any, steps: int) -> PhaseCost:
    cfg, model = run.plan.cfg, run.model
    generator = epoch_generator(cfg.seed, 0, run.plan.device)
    action_batches = (
        context_batches(model, training.action_doors, cfg.batch_size, generator)
        if training.action_doors is not None
        else iter(())
    )
    model.train()
    times = []
    batches = iter(training._batches(0, generator))
    for i in range(steps + 2):
        start = time.perf_counter()
        try:
            batch = next(batches)
        except StopIteration:  # a short phase: start its batches again
            batches = iter(training._batches(i, generator))
            batch = next(batches)
        loss, _ = phase.loss(batch, 1.0, generator)
        optimiser_step(loss, training.optimizer, phase.parameters, cfg.grad_clip)
        for _ in range(phase.action_steps):
            action_loss, _ = model.action_loss(next(action_batches), 1.0, generator)
            optimiser_step(action_loss, training.optimizer, phase.parameters, cfg.grad_clip)
        if i >= 2:
            times.append(time.perf_counter() - start)
    validate = 0.0
    if phase.predicts and training.val is not None:
        start = time.perf_counter()
        training.validate()
        validate = (time.perf_counter() - start) / len(training.val)
    return PhaseCost(statistics.median(times), validate, len(batch), batch.n_images)


@dataclass(frozen=True)
class PhaseSteps:
    """One phase of one planned run: its optimiser steps and validated doors in all, and
    whether the phase cache shares it across fractions (then the key it shares under)."""

    phase: str
    steps: int
    validated_doors: int
    shared_as: tuple[str, int] | None


def run_steps(
    spec: RunSpec, n_doors: int, epochs: dict[str, int], base: TrainConfig | None = None
) -> list[PhaseSteps]:
    """The phases of the grid's run ``spec`` on a store of ``n_doors`` training doors, counted
    as learning.train counts them (``epochs``: model -> epochs overriding the default; ``base``:
    the other fields, the defaults if None)."""
    base = base or TrainConfig()
    requested = replace(base, model=spec.model, labeled=spec.labeled, seed=spec.seed,
                        epochs=epochs.get(spec.model, base.epochs))  # fmt: skip
    splits = door_splits(requested, n_doors)
    cfg = resolved(requested, splits, n_doors)
    model = build_model(spec.model, cfg.model_config, feature_dim=4, param_dim=6)
    doors = {
        "all": len(epoch_doors(splits, cfg.run_labeled_repeat)),
        "every": len(splits.every),
        "labeled": len(splits.labeled),
    }
    return [
        PhaseSteps(
            phase.name,
            phase.epochs * math.ceil(doors[phase.doors] / cfg.batch_size),
            phase.epochs * len(splits.val) if phase.predicts else 0,
            (f"{spec.model}/{phase.name}", spec.seed) if phase.part is not None else None,
        )
        for phase in phases(model, cfg)
    ]


def projected_runs(
    specs: list[RunSpec],
    costs: dict[tuple[str, int], dict[str, PhaseCost]],
    n_doors: int,
    epochs: dict[str, int],
    shared: bool = True,
    base: TrainConfig | None = None,
) -> list[float]:
    """Each run's projected training seconds, in the grid's order; a shared phase is paid by
    the first run that needs it (``shared``, as ``learning.phase_cache`` does) or by every run
    (not ``shared``, as the grid did before it). ``base``: as for :func:`run_steps`."""
    paid: set[tuple[str, int]] = set()
    seconds = []
    for spec in specs:
        total = 0.0
        for part in run_steps(spec, n_doors, epochs, base):
            if shared and part.shared_as is not None:
                if part.shared_as in paid:
                    continue
                paid.add(part.shared_as)
            cost = costs[(spec.model, spec.images_per_door)][part.phase]
            total += part.steps * cost.step_seconds
            total += part.validated_doors * cost.validate_seconds_per_door
        seconds.append(total)
    return seconds


def projection(
    data: str,
    n_doors: int,
    cores: int,
    steps: int,
    epochs: dict[str, int],
    step_budget: int | None = None,
) -> dict[str, Any]:
    """The paper's grid (``learning.experiments``' defaults, the ablation's image counts up to
    those ``data`` stores) projected under ``epochs`` and ``step_budget`` (TrainConfig's):
    per-run seconds, one-thread hours and the makespan on ``cores``, and the makespan at the
    defaults from the same step times (the ratio that holds between calls)."""
    base = TrainConfig(step_budget=step_budget)
    stored = array_shape(open_test_split(Path(data)), "images")[1]
    images = sorted({m for m in DEFAULT_IMAGES_PER_DOOR if m < stored} | {stored})
    specs = plan_grid(grid_models(), DEFAULT_FRACTIONS, DEFAULT_SEEDS, images, stored,
                      DEFAULT_SEEDS[:1])  # fmt: skip
    costs = {
        key: time_phases(key[0], data, key[1], steps, epochs.get(key[0]))
        for key in sorted({(s.model, s.images_per_door) for s in specs})
    }
    seconds = projected_runs(specs, costs, n_doors, epochs, base=base)
    unshared = projected_runs(specs, costs, n_doors, epochs, shared=False, base=base)
    defaults = projected_runs(specs, costs, n_doors, {})
    by_model: dict[str, float] = {}
    for spec, s in zip(specs, seconds, strict=True):
        by_model[spec.model] = by_model.get(spec.model, 0.0) + s
    return {
        "runs": {spec.name: s for spec, s in zip(specs, seconds, strict=True)},
        "by_model_seconds": by_model,
        "one_thread_hours": sum(seconds) / 3600,
        "cores": cores,
        "makespan_minutes": makespan(seconds, cores) / 60,
        "makespan_minutes_unshared": makespan(unshared, cores) / 60,
        "makespan_minutes_defaults": makespan(defaults, cores) / 60,
        "phases": {
            f"{m}_m{images}": {p: asdict(c) for p, c in phase_costs.items()}
            for (m, images), phase_costs in costs.items()
        },
        "load_average": os.getloadavg()[0],
    }


def _epochs_flag(text: str) -> tuple[str, int]:
    model, _, value = text.partition("=")
    if model not in grid_models() or not value.isdigit() or int(value) < 1:
        raise argparse.ArgumentTypeError(
            f"expected MODEL=N, MODEL one of {', '.join(grid_models())} and N >= 1, got {text!r}"
        )
    return model, int(value)


@dataclass(frozen=True)
class Options:
    """The flags of ``python -m bench.grid_projection``."""

    data: str = "data/doors"
    """the store the steps are timed on"""
    doors: int = 8000
    """training doors of the grid"""
    cores: int = 2
    """one-thread workers"""
    steps: int = 10
    """timed steps per phase"""
    epochs: tuple[tuple[str, int], ...] = ()
    """a model's epochs instead of its default"""
    step_budget: int | None = None
    """the SSNP's TrainConfig.step_budget"""
    out: str | None = None
    """also write the projection here (JSON)"""

    def __post_init__(self) -> None:
        check_positive(self, "doors", "cores", "steps", "step_budget")


def main(argv: list[str] | None = None) -> int:
    parser = options_parser(
        Options(),
        prog="python -m bench.grid_projection",
        description=__doc__.splitlines()[0],
        types={"epochs": _epochs_flag},
        nargs={"epochs": "*"},
        metavars={"epochs": "MODEL=N"},
        described={"epochs": "[]", "step_budget": "None", "out": "None"},
    )
    args = from_flags(parser, parser.parse_args(argv), Options)
    if not Path(args.data, "zarr.json").is_file():
        parser.error(f"--data {args.data} is not a door store (python -m doors.generate)")
    result = projection(
        args.data, args.doors, args.cores, args.steps, dict(args.epochs), args.step_budget
    )
    if args.out:
        write_json(Path(args.out), result)
    for model, seconds in result["by_model_seconds"].items():
        print(f"{model:>8}: {seconds:7.0f} s of one-thread training")
    print(
        f"grid: {result['one_thread_hours']:.2f} h of one-thread training, "
        f"{result['makespan_minutes']:.0f} min on {args.cores} one-thread workers "
        f"({result['makespan_minutes_unshared']:.0f} min with every label-free phase repeated; "
        f"{result['makespan_minutes_defaults']:.0f} min at the defaults from the same steps)"
    )
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
