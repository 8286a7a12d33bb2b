"""Train one model: ``python -m learning.train [--model NAME] [--labeled 0.1] ...``, NAME any
model of learning.registry (``python -m learning.train --help`` lists them).

Run bare, it trains the SSNP at 10 % labeled on ``data/doors`` into ``runs/ssnp_k0.1_s0``.
A run directory holds ``config.json``, ``metrics.jsonl`` (one line per epoch), ``last.pt`` and
``best.pt`` (checkpoint dicts: model, optimizer, epoch, config, ...) and, written last,
``summary.json``. ``--resume`` continues from ``last.pt`` (and starts afresh if there is none);
an existing run without ``--resume`` or ``--overwrite`` is an error.

Every random choice of epoch e derives from (seed, e): the door order, the reparameterisation
noise and the context subsets. So a run is reproducible, and a resumed run reaches the same
state as one that was never interrupted.

Models train in phases (see :func:`phases`), as their registry entry says: a ``joint`` model
(the SSNP) in one over every training door; one that ``pretrains`` (the NS, the probe) in two,
a label-free part on every door, then, with it frozen, its reward part on the labeled doors;
any other (the NP, the oracle) in one over the labeled doors.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from collections.abc import Callable, Collection, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from doors.atomic import save_torch, write_json, write_text
from doors.cli import ArgumentParser, needs_extra, reports_errors, run_cli
from doors.config_flags import add_flags, given_values
from doors.environment import environment
from learning.errors import ConfigError, LearningError, RunDirError, TrainingError
from learning.registry import info

with needs_extra(__name__, "learning"):  # without it, python -m learning.train says so
    import torch
    from torch import Tensor, nn
    from tqdm import tqdm

    from doors.data.dataset import DoorDataset, labeled_mask
    from doors.data.store import open_store, read_config
    from doors.errors import DatasetError
    from learning.config import ModelConfig, TrainConfig, choices, override, special_defaults
    from learning.data import (
        Batch,
        DoorSplits,
        Featurizer,
        door_loader,
        epoch_doors,
        load_doors,
        split_doors,
        to_batch,
        with_context,
    )
    from learning.frontend import GEOMETRY, geometry_names, load_frontend
    from learning.models import build_model, model_class
    from learning.phase_cache import held_phase
    from learning.predictor import predictive_moments

RUN_FILES = ("config.json", "metrics.jsonl", "last.pt", "best.pt", "summary.json")
# Fields that may change when a run is resumed; any other difference is a ConfigError.
RESUMABLE = ("out", "epochs", "finetune_epochs", "device", "workers", "threads", "phase_cache")
_CONTEXT_CHUNK = 256  # doors per forward pass when encoding many doors without gradients


LossFn = Callable[[Batch, float, torch.Generator], tuple[Tensor, dict[str, Tensor]]]


@dataclass(frozen=True)
class Phase:
    """One stage of training: which doors, which loss, which parameters move."""

    name: str
    epochs: int
    doors: str
    """'all': every training door but the validation doors, streamed from the store; 'every':
    all of them, the validation doors too (a phase that reads no labels); 'labeled': the
    labeled doors, held in memory."""
    loss: LossFn
    parameters: list[nn.Parameter]
    predicts: bool
    """Whether the model predicts rewards after this phase's epochs (validation, best.pt)."""
    frozen: nn.Module | None = None
    labeled_repeat: int = 1
    """For 'all': times each labeled door is visited per epoch."""
    action_steps: int = 0
    """For 'all': steps of the action model alone (``model.action_loss``) after each step,
    on the labeled doors with their contexts encoded at the start of the epoch."""
    part: nn.Module | None = None
    """A phase that reads no labels: the part of the model it trains, which
    ``TrainConfig.phase_cache`` keeps and reuses across labeled fractions (learning.phase_cache)."""


def phases(model: nn.Module, cfg: TrainConfig) -> list[Phase]:
    """The training phases of ``model`` under ``cfg``."""
    epochs = cfg.run_epochs
    if info(model.name).joint:
        return [
            Phase(
                "train",
                epochs,
                "all",
                model.loss,
                list(model.parameters()),
                True,
                labeled_repeat=cfg.run_labeled_repeat,
                action_steps=cfg.action_steps,
            )
        ]
    if not info(model.name).pretrains:
        return [Phase("train", epochs, "labeled", model.loss, list(model.parameters()), True)]
    # An image part trained on every door, then a reward part on the labeled doors with the
    # image part frozen.
    image_part, reward_part = model.phase_parts
    return [
        Phase(
            "pretrain",
            epochs,
            "every",
            model.pretrain_loss,
            list(image_part.parameters()),
            False,
            part=image_part,
        ),
        Phase(
            "finetune",
            cfg.finetune_epochs,
            "labeled",
            model.finetune_loss,
            list(reward_part.parameters()),
            True,
            frozen=image_part,
        ),
    ]


def learning_rate(step: int, total: int, cfg: TrainConfig) -> float:
    """Cosine decay from ``cfg.lr`` to ``cfg.lr * cfg.min_lr_fraction`` over ``total`` steps."""
    progress = min(1.0, step / max(1, total))
    low = cfg.lr * cfg.min_lr_fraction
    return low + 0.5 * (cfg.lr - low) * (1.0 + math.cos(math.pi * progress))


def kl_weight(step: int, total: int, anneal_fraction: float) -> float:
    """KL annealing: the weight of every KL term rises linearly from 0 to 1, then stays."""
    if anneal_fraction == 0:
        return 1.0
    return min(1.0, step / (anneal_fraction * total))


def epoch_generator(seed: int, epoch: int, device: torch.device) -> torch.Generator:
    """The random stream of one epoch, a function of (seed, epoch) only."""
    state = int(np.random.SeedSequence([seed, epoch]).generate_state(1, np.uint64)[0] >> 1)
    return torch.Generator(device).manual_seed(state)


def resolve_device(name: str) -> torch.device:
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise ConfigError("device cuda requested but torch sees no CUDA device")
    return torch.device(name)


@dataclass
class Plan:
    """Everything checked before training starts (see :func:`prepare`)."""

    cfg: TrainConfig
    out: Path
    device: torch.device
    dataset: DoorDataset
    splits: DoorSplits
    checkpoint: dict[str, Any] | None
    readings: Tensor | None = None
    """The geometry front-end's reading of every training door (the models built on it)."""


def prepare(cfg: TrainConfig, resume: bool = False, overwrite: bool = False) -> Plan:
    """Check the configuration, the data and the run directory; change nothing on disk.

    Raises ConfigError, DatasetError or RunDirError.
    """
    if resume and overwrite:
        raise ConfigError("--resume and --overwrite exclude each other")
    requested, cfg = cfg, filled_in(cfg)
    out = Path(cfg.run_dir)
    device = resolve_device(cfg.device)
    checkpoint = None
    existing = [name for name in RUN_FILES if (out / name).exists()]
    if existing and not (resume or overwrite):
        raise RunDirError(
            f"{out} already holds a run ({', '.join(existing)}); "
            "pass --resume or --overwrite, or choose another --out"
        )
    if resume and (out / "last.pt").is_file():
        checkpoint = torch.load(out / "last.pt", map_location="cpu", weights_only=False)
        saved = TrainConfig.from_dict(checkpoint["config"])
        changed = [
            f.name
            for f in dataclasses.fields(TrainConfig)
            if f.name not in RESUMABLE and getattr(saved, f.name) != getattr(cfg, f.name)
        ]
        if changed:
            raise ConfigError(f"cannot resume {out} with a different {', '.join(changed)}")
    dataset = DoorDataset(
        cfg.data,
        "train",
        cfg.labeled,
        cfg.seed,
        images_per_door=cfg.images_per_door if model_class(cfg.model).uses_images else 0,
        with_params=info(cfg.model).params,
    )
    splits = split_doors(dataset.labeled, cfg.val_fraction, cfg.seed, cfg.max_doors)
    if len(splits.labeled) == 0:
        raise ConfigError(
            f"no labeled training doors at --labeled {cfg.labeled} among "
            f"{len(splits.all) + len(splits.val)} doors; label more doors"
        )
    cfg = resolved(requested, splits, len(dataset))
    readings = frontend_readings(cfg, len(dataset)) if info(cfg.model).frontend else None
    return Plan(cfg, out, device, dataset, splits, checkpoint, readings)


def same_doors(store: str | Path, other: str | Path) -> bool:
    """Whether two stores hold the same doors, views, actions and rewards, in any look
    (``GenerateConfig.same_doors``)."""
    return read_config(open_store(store)).same_doors(read_config(open_store(other)))


def frontend_readings(cfg: TrainConfig, n_doors: int) -> Tensor:
    """The standardised geometry (n_doors, G) that the front-end of ``cfg`` read off every
    training door of the store, checked to be of this store; raises ConfigError."""
    directory = Path(cfg.run_frontend)
    if not ((directory / "frontend.pt").is_file() and (directory / "train_geometry.npy").is_file()):
        raise ConfigError(
            f"{cfg.model} reads the geometry front-end, but {directory} holds no trained one; "
            f"train it: python -m learning.frontend --data {cfg.data} --seed {cfg.seed} "
            f"--out {directory}"
        )
    readings = np.load(directory / "train_geometry.npy")
    doors_only = read_config(open_store(cfg.data)).doors_only
    expected = len(geometry_names(doors_only))
    if readings.shape[1] != expected:
        kinds = "doors alone" if doors_only else "doors and sliders"
        raise ConfigError(
            f"the front-end in {directory} reads {readings.shape[1]} geometry entries, a front-end "
            f"of a store of {kinds} reads {expected}: train a front-end on this store"
        )
    if readings.shape[0] != n_doors:
        raise ConfigError(
            f"the front-end in {directory} read {readings.shape[0]} training doors, the store "
            f"{cfg.data} has {n_doors}: train a front-end on this store"
        )
    # Its readings are of its own store's images: of this store's doors in another look (the
    # varied one, by default), or of other doors altogether.
    trained_on = json.loads((directory / "config.json").read_text())["data"]
    if Path(trained_on).exists() and not same_doors(trained_on, cfg.data):
        raise ConfigError(
            f"the front-end in {directory} was trained on {trained_on}, whose doors are not those "
            f"of {cfg.data}: train it on this store or on its varied look"
        )
    return torch.from_numpy(readings)


def filled_in(cfg: TrainConfig) -> TrainConfig:
    """``cfg`` with the defaults that depend on the model or the fraction written in (what
    ``config.json`` records, so a run never depends on a default that may change)."""
    return dataclasses.replace(
        cfg,
        epochs=cfg.run_epochs,
        labeled_repeat=cfg.run_labeled_repeat,
        labeled_steps=cfg.run_labeled_steps,
    )


def resolved(requested: TrainConfig, splits: DoorSplits, n_doors: int) -> TrainConfig:
    """The configuration as requested with every default written in, those that depend on the
    run's doors too (its step budget, its step cap; ``splits`` of a store of ``n_doors``
    training doors): what the run trains at and ``config.json`` records."""
    cfg = filled_in(requested)
    budget = run_step_budget(requested, n_doors)
    return cap_labeled_epochs(budget_epochs(cfg, splits, budget), len(splits.labeled))


def door_splits(cfg: TrainConfig, n_doors: int) -> DoorSplits:
    """The training-door splits of ``cfg`` on a store of ``n_doors`` training doors, from the
    fraction and the seed alone (what :func:`prepare` gets from the store's labeled mask)."""
    labeled = labeled_mask(n_doors, cfg.labeled, cfg.seed)
    return split_doors(labeled, cfg.val_fraction, cfg.seed, cfg.max_doors)


def run_step_budget(requested: TrainConfig, n_doors: int) -> int | None:
    """The optimiser steps a joint model's run trains for, from the configuration as requested
    (before :func:`filled_in`) on a store of ``n_doors`` training doors: its ``step_budget``,
    or, with neither it nor ``epochs`` set, the model's default budget (the steps of its default
    ``budget_epochs`` at ``ModelInfo.budget_fraction``); None: train for ``epochs``."""
    model = info(requested.model)
    if not model.joint:
        return None
    if requested.step_budget is not None or requested.epochs is not None:
        return requested.step_budget
    if model.budget_fraction is None or model.budget_epochs is None:
        return None
    reference = dataclasses.replace(requested, labeled=model.budget_fraction)
    return model.budget_epochs * steps_per_epoch(door_splits(reference, n_doors), reference)


def steps_per_epoch(splits: DoorSplits, cfg: TrainConfig) -> int:
    """Optimiser steps of one joint-model epoch: its doors (labeled repeats included) in
    batches."""
    return math.ceil(len(epoch_doors(splits, cfg.run_labeled_repeat)) / cfg.batch_size)


def budget_epochs(cfg: TrainConfig, splits: DoorSplits, budget: int | None) -> TrainConfig:
    """``cfg`` with a joint model's ``epochs`` set by its step budget (:func:`run_step_budget`):
    the fewest epochs over the run's epoch doors whose steps reach it."""
    if budget is None:
        return cfg
    return dataclasses.replace(cfg, epochs=max(1, math.ceil(budget / steps_per_epoch(splits, cfg))))


def cap_labeled_epochs(cfg: TrainConfig, n_labeled: int) -> TrainConfig:
    """``cfg`` with the epochs of its phase on the labeled doors (``epochs`` for the NP and
    the oracle, ``finetune_epochs`` for the NS and the probe; the SSNP has none) cut so the
    phase takes at most ``cfg.run_labeled_steps`` optimiser steps over ``n_labeled`` doors."""
    cap = cfg.run_labeled_steps
    if cap is None or info(cfg.model).joint:
        return cfg
    field = "finetune_epochs" if info(cfg.model).pretrains else "epochs"
    steps_per_epoch = math.ceil(n_labeled / cfg.batch_size)
    epochs = min(getattr(cfg, field), max(1, cap // steps_per_epoch))
    return dataclasses.replace(cfg, **{field: epochs})


def train(
    cfg: TrainConfig, resume: bool = False, overwrite: bool = False, progress: bool = True
) -> Path:
    """Train as configured and return the run directory (see the module docstring)."""
    return execute(prepare(cfg, resume, overwrite), progress)


@dataclass
class Run:
    """A run being trained: what all its phases share."""

    plan: Plan
    model: nn.Module
    featurize: Featurizer
    val: Batch | None
    """The validation doors (None when none are held out)."""
    data_info: dict[str, Any]
    """What the checkpoints record about the data."""
    state: dict[str, Any]
    """``epoch`` (done so far), ``best_val_rmse``, ``best_epoch`` and ``seconds`` per phase."""


def execute(plan: Plan, progress: bool = True) -> Path:
    """Run a prepared plan: train phase by phase, checkpoint each epoch, write the summary."""
    cfg, ckpt = plan.cfg, plan.checkpoint
    featurize = Featurizer(plan.dataset.preset, plan.dataset.primitives)
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    torch.manual_seed(cfg.seed)  # the initial weights
    run = _start(plan, featurize)
    first = 0
    for phase in phases(run.model, cfg):
        last = first + phase.epochs
        if run.state["epoch"] < last:
            resume_optimizer = ckpt is not None and ckpt["phase"] == phase.name
            optimizer_state = ckpt["optimizer"] if resume_optimizer else None
            if phase.part is not None and cfg.phase_cache is not None:
                _cached_phase(run, phase, first, optimizer_state, progress)
            else:
                _run_phase(run, phase, first, optimizer_state, progress)
        first = last
    write_json(plan.out / "summary.json", _summary(run))
    return plan.out


def _start(plan: Plan, featurize: Featurizer) -> Run:
    """The model, fresh (its scales fitted, the run directory started) or from the checkpoint
    being resumed, with the validation doors and the training state."""
    cfg, out, device, dataset, ckpt = plan.cfg, plan.out, plan.device, plan.dataset, plan.checkpoint
    param_names = dataset.param_names if dataset.with_params else ()
    # what the model reads of a door besides its images: its parameters or the front-end's geometry
    width = len(param_names) if plan.readings is None else plan.readings.shape[1]
    model = build_model(cfg.model, cfg.model_config, featurize.dim, width).to(device)
    if ckpt is None:
        _start_run_dir(out, cfg)
        if plan.readings is not None:  # the trained front-end, frozen inside the model
            model.frontend = load_frontend(cfg.run_frontend).to(device)
        model.reward_scale.fit(torch.from_numpy(dataset.rewards(plan.splits.labeled)).to(device))
        if param_names:  # the reference models: the training doors' parameter spread
            # every training door's: the spread does not depend on the labeled fraction
            model.param_scale.fit(torch.from_numpy(dataset.params(plan.splits.every)).to(device))
        state = {
            "epoch": 0,
            "best_val_rmse": None,
            "best_epoch": None,
            "seconds": {},
            "reused_phases": [],
        }
    else:
        model.load_state_dict(ckpt["model"])
        write_json(out / "config.json", cfg.to_dict())
        _truncate_metrics(out / "metrics.jsonl", ckpt["epoch"])
        (out / "summary.json").unlink(missing_ok=True)
        state = {k: ckpt[k] for k in ("epoch", "best_val_rmse", "best_epoch", "seconds")}
        state["reused_phases"] = ckpt.get("reused_phases", [])
    geometry = model.frontend.geometry if plan.readings is not None else ()
    data_info = {
        "preset": dataset.preset,
        # a store of doors keeps the record of the runs before sliders: no primitives
        **({"primitives": list(dataset.primitives)} if dataset.primitives != ("arc",) else {}),
        "feature_dim": featurize.dim,
        "resolution": list(dataset.resolution),
        "images_per_door": dataset.images_per_door,
        "n_actions": dataset.n_actions,
        "n_train_doors": len(plan.splits.all),
        "n_labeled_doors": len(plan.splits.labeled),
        "n_val_doors": len(plan.splits.val),
        "param_names": list(param_names),
        **({"frontend": cfg.run_frontend} if plan.readings is not None else {}),
        # a -geo model of a store of doors keeps the record of the runs before sliders
        **({"geometry": list(geometry)} if geometry not in ((), GEOMETRY) else {}),
    }
    val = (
        load_doors(dataset, plan.splits.val, featurize, device, readings=plan.readings)
        if len(plan.splits.val)
        else None
    )
    return Run(plan, model, featurize, val, data_info, state)


def _summary(run: Run) -> dict[str, Any]:
    """``summary.json``: what was trained, for how long, its best validation epoch, and the
    threads and environment (doors.environment) it was trained with."""
    cfg, state, seconds = run.plan.cfg, run.state, run.state["seconds"]
    summary = {
        "model": cfg.model,
        "labeled": cfg.labeled,
        "seed": cfg.seed,
        "train_seconds": sum(seconds.values()),
        "epochs": state["epoch"],
        "best_epoch": state["best_epoch"],
        "best_val_rmse": state["best_val_rmse"],
        "device": str(run.plan.device),
        **{k: v for k, v in run.data_info.items() if k.startswith("n_")},
        # What the result may depend on beyond the configuration: the torch threads the run
        # used (config.json's threads 0 means torch's default) and the machine's arithmetic.
        "threads": torch.get_num_threads(),
        "environment": environment(),
    }
    if info(cfg.model).pretrains:  # an image phase and a reward phase
        summary["pretrain_seconds"] = seconds.get("pretrain", 0.0)
        summary["finetune_seconds"] = seconds.get("finetune", 0.0)
        if state["reused_phases"]:  # their seconds are those of the run that trained them
            summary["reused_phases"] = state["reused_phases"]
    return summary


def _cached_phase(
    run: Run, phase: Phase, first: int, optimizer_state: dict | None, progress: bool
) -> None:
    """A label-free phase from the cache (learning.phase_cache), or trained and then cached."""
    assert phase.part is not None
    metrics = run.plan.out / "metrics.jsonl"
    with held_phase(run.plan.cfg, phase.name) as entry:
        if entry.complete:
            lines, seconds = entry.restore(phase.part)
            _truncate_metrics(metrics, first)
            with open(metrics, "a") as f:
                f.write("".join(line + "\n" for line in lines))
            run.state["epoch"] = first + phase.epochs
            run.state["seconds"][phase.name] = seconds
            run.state["reused_phases"] = [*run.state["reused_phases"], phase.name]
            return
        _run_phase(run, phase, first, optimizer_state, progress)
        lines = [
            line
            for line in metrics.read_text().splitlines()
            if line.strip() and json.loads(line)["phase"] == phase.name
        ]
        entry.store(phase.part, lines, run.state["seconds"][phase.name])


def _run_phase(
    run: Run, phase: Phase, first: int, optimizer_state: dict | None, progress: bool
) -> None:
    """The epochs of ``phase`` not done yet (it spans epochs ``first ..``): each trains,
    validates, then records its metrics and checkpoints."""
    started = time.perf_counter()
    training = PhaseTraining(run, phase, first, optimizer_state)
    epochs = range(run.state["epoch"], first + phase.epochs)
    bar = tqdm(
        total=len(epochs) * training.steps_per_epoch,
        desc=f"{run.plan.cfg.model} {phase.name}",
        disable=not progress,
        dynamic_ncols=True,
    )
    setup_seconds = time.perf_counter() - started  # counted in the first epoch's time
    for epoch in epochs:
        epoch_started = time.perf_counter()
        metrics, counts = training.train_epoch(epoch, bar)
        metrics.update(training.validate())
        seconds = time.perf_counter() - epoch_started + setup_seconds
        setup_seconds = 0.0
        training.record(epoch, metrics, seconds, counts)
        if "val_rmse" in metrics:
            bar.set_postfix(
                epoch=epoch + 1,
                loss=f"{metrics['loss']:.4f}",
                val_rmse=f"{metrics['val_rmse']:.4f}",
            )
    bar.close()


class PhaseTraining:
    """One phase of a run: its optimiser, its batches, and the three steps of each epoch
    (:meth:`train_epoch`, :meth:`validate`, :meth:`record`)."""

    def __init__(self, run: Run, phase: Phase, first: int, optimizer_state: dict | None):
        self.run, self.phase, self.first = run, phase, first
        cfg, plan = run.plan.cfg, run.plan
        if phase.frozen is not None:
            phase.frozen.requires_grad_(False)
        self.optimizer = torch.optim.Adam(phase.parameters, lr=cfg.lr)
        if optimizer_state is not None:
            self.optimizer.load_state_dict(optimizer_state)
        self._batches, self.steps_per_epoch = self._phase_batches()
        self.val = run.val
        if self.val is not None and phase.frozen is not None:
            self.val = with_context(self.val, _contexts(run.model, self.val))
        # The labeled doors' images, held in memory for the action model's own steps.
        self.action_doors = (
            load_doors(
                plan.dataset,
                plan.splits.labeled,
                run.featurize,
                plan.device,
                readings=plan.readings,
            )
            if phase.action_steps
            else None
        )

    def _phase_batches(self) -> tuple[Callable[[int, torch.Generator], Iterable[Batch]], int]:
        """``(batches(epoch, generator), steps per epoch)`` of the phase's doors."""
        run, phase = self.run, self.phase
        plan, cfg = run.plan, run.plan.cfg
        if phase.doors in ("all", "every"):
            every = phase.doors == "every"
            loader = door_loader(
                plan.dataset,
                plan.splits.every if every else epoch_doors(plan.splits, phase.labeled_repeat),
                cfg.batch_size,
                shuffle=True,
                seed=cfg.seed,
                workers=cfg.workers,
            )

            def streamed(epoch: int, generator: torch.Generator) -> Iterable[Batch]:
                loader.sampler.set_epoch(epoch)
                return (
                    to_batch(item, run.featurize, plan.device, plan.readings) for item in loader
                )

            return streamed, len(loader)
        # A frozen statistician's view of each door is computed once, as it is loaded.
        frozen = phase.frozen is not None
        encode = (lambda part: _contexts(run.model, part)) if frozen else None
        doors = load_doors(
            plan.dataset, plan.splits.labeled, run.featurize, plan.device, encode, plan.readings
        )

        def in_memory(epoch: int, generator: torch.Generator) -> Iterable[Batch]:
            return doors.shuffled(cfg.batch_size, generator)

        return in_memory, math.ceil(len(doors) / cfg.batch_size)

    def train_epoch(self, epoch: int, bar: tqdm) -> tuple[dict[str, float], dict[str, int]]:
        """One epoch of optimiser steps: the mean of each loss term, the final learning rate
        and KL weight, and the images and doors seen."""
        cfg, model, phase = self.run.plan.cfg, self.run.model, self.phase
        generator = epoch_generator(cfg.seed, epoch, self.run.plan.device)
        step = (epoch - self.first) * self.steps_per_epoch
        total_steps = phase.epochs * self.steps_per_epoch
        action_batches = (
            _action_batches(model, self.action_doors, cfg.batch_size, generator)
            if self.action_doors is not None
            else None
        )
        model.train()
        sums: dict[str, float] = {}
        terms_seen: dict[str, int] = {}
        counts = {"images": 0, "doors": 0}
        for i, batch in enumerate(self._batches(epoch, generator)):
            lr = learning_rate(step + i, total_steps, cfg)
            beta = kl_weight(step + i, total_steps, cfg.kl_anneal_fraction)
            for group in self.optimizer.param_groups:
                group["lr"] = lr
            loss, terms = phase.loss(batch, beta, generator)
            if not torch.isfinite(loss):
                raise TrainingError(f"loss is {loss.item()} at epoch {epoch + 1}, step {i}")
            _step(loss, self.optimizer, phase.parameters, cfg.grad_clip)
            for _ in range(phase.action_steps):
                action_loss, _ = model.action_loss(next(action_batches), beta, generator)
                _step(action_loss, self.optimizer, phase.parameters, cfg.grad_clip)
            for name, value in {"loss": loss, **terms}.items():
                sums[name] = sums.get(name, 0.0) + float(value.detach())
                terms_seen[name] = terms_seen.get(name, 0) + 1
            counts["images"] += batch.n_images
            counts["doors"] += len(batch)
            bar.update()
            bar.set_postfix(epoch=epoch + 1, loss=f"{loss.item():.4f}")
        metrics = {k: total / terms_seen[k] for k, total in sums.items()}
        return {**metrics, "lr": lr, "beta": beta}, counts

    def validate(self) -> dict[str, float]:
        """The validation RMSE and NLL, after the phases whose model predicts rewards."""
        if not self.phase.predicts or self.val is None:
            return {}
        cfg = self.run.plan.cfg
        return validate(self.run.model, self.val, cfg.model_config.predict_samples, cfg.seed)

    def record(
        self, epoch: int, metrics: dict[str, float], seconds: float, counts: dict[str, int]
    ) -> None:
        """Update the state (epoch, time, best epoch), append the metrics line, then write
        ``best.pt`` (if the epoch is the best so far) and ``last.pt``."""
        state, phase, out = self.run.state, self.phase, self.run.plan.out
        state["epoch"] = epoch + 1
        state["seconds"][phase.name] = state["seconds"].get(phase.name, 0.0) + seconds
        improved = phase.predicts and (
            self.val is None
            or state["best_val_rmse"] is None
            or metrics["val_rmse"] < state["best_val_rmse"]
        )
        if improved:
            state["best_val_rmse"] = metrics.get("val_rmse")
            state["best_epoch"] = epoch + 1
        # Metrics first: a run killed before its checkpoint redoes the epoch, and resuming
        # drops metrics lines past the checkpoint.
        record = {
            "epoch": epoch + 1,
            "phase": phase.name,
            "seconds": seconds,
            "images_per_second": counts["images"] / seconds,
            "doors_per_second": counts["doors"] / seconds,
            **metrics,
        }
        with open(out / "metrics.jsonl", "a") as f:
            f.write(json.dumps(record) + "\n")
        checkpoint = {
            "model": self.run.model.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "epoch": epoch + 1,
            "phase": phase.name,
            "config": self.run.plan.cfg.to_dict(),
            "data": self.run.data_info,
            **{k: state[k] for k in ("best_val_rmse", "best_epoch", "seconds", "reused_phases")},
        }
        if improved:  # best before last: a resumed run redoes an epoch, never skips one
            save_torch(checkpoint, out / "best.pt")
        save_torch(checkpoint, out / "last.pt")


def _step(loss: Tensor, optimizer: torch.optim.Optimizer, parameters, grad_clip: float) -> None:
    """One optimiser step on ``loss``; parameters it does not reach keep their values (their
    gradients stay None, which Adam skips)."""
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    if grad_clip:
        nn.utils.clip_grad_norm_(parameters, grad_clip)
    optimizer.step()


def _action_batches(
    model: nn.Module, doors: Batch, batch_size: int, generator: torch.Generator
) -> Iterator[Batch]:
    """Endless minibatches of ``doors`` with their contexts encoded now (no gradient): what
    the action model trains on between the SSNP's steps in this epoch."""
    pool = with_context(doors, _contexts(model, doors))
    while True:
        yield from pool.shuffled(batch_size, generator)


@torch.no_grad()
def _contexts(model: nn.Module, doors: Batch) -> Tensor:
    """``model.batch_context`` of many doors, a chunk at a time, without gradients."""
    model.eval()
    chunks = [
        doors.select(
            torch.arange(i, min(i + _CONTEXT_CHUNK, len(doors)), device=doors.labeled.device)
        )
        for i in range(0, len(doors), _CONTEXT_CHUNK)
    ]
    return torch.cat([model.batch_context(chunk) for chunk in chunks])


@torch.no_grad()
def validate(model: nn.Module, val: Batch, n_samples: int, seed: int) -> dict[str, float]:
    """RMSE [m] of the predictive mean on held-out labeled doors.

    For every context size k = 0 .. n-1 the first k pairs of each door are the context and the
    other n - k its targets; ``val_rmse`` pools all (k, target) errors, ``val_rmse_k0`` is the
    images-only prediction (k = 0).
    """
    model.eval()
    if val.context is not None:
        context = val.context
    elif model.uses_images or model.uses_params:
        context = _contexts(model, val)
    else:
        context = None
    generator = torch.Generator(val.features.device).manual_seed(seed)
    n = val.features.shape[1]
    squared = count = 0.0
    rmse_k0 = float("nan")
    for k in range(n):
        mean, _ = predictive_moments(
            model,
            context,
            val.features[:, :k],
            val.rewards[:, :k],
            val.features[:, k:],
            n_samples,
            generator,
        )
        error = (mean - val.rewards[:, k:]).square()
        squared += float(error.sum())
        count += error.numel()
        if k == 0:
            rmse_k0 = float(error.mean().sqrt())
    return {"val_rmse": math.sqrt(squared / count), "val_rmse_k0": rmse_k0}


def _start_run_dir(out: Path, cfg: TrainConfig) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for name in RUN_FILES:
        (out / name).unlink(missing_ok=True)
    write_json(out / "config.json", cfg.to_dict())
    (out / "metrics.jsonl").touch()


def _truncate_metrics(path: Path, epoch: int) -> None:
    """Keep the metrics of the epochs up to ``epoch`` (a killed run may have written more)."""
    lines = path.read_text().splitlines() if path.exists() else []
    kept = [line for line in lines if line.strip() and json.loads(line)["epoch"] <= epoch]
    write_text(path, "".join(line + "\n" for line in kept))


PROG = "python -m learning.train"


def build_parser() -> ArgumentParser:
    """The CLI: one flag per field of TrainConfig and of its ModelConfig (:func:`config_flags`),
    then ``--resume``, ``--overwrite`` and ``--quiet``."""
    p = ArgumentParser(
        prog=PROG,
        formatter_class=argparse.HelpFormatter,  # the help strings name the configs' defaults
        description="Train the SSNP, a baseline (np, ns) or a reference (oracle, probe) on a "
        "door store; see docs/learning.md. Every option is a field of learning.config's "
        "TrainConfig or ModelConfig.",
    )
    config_flags(p.add_argument_group("training (TrainConfig)"), TrainConfig())
    config_flags(p.add_argument_group("model (ModelConfig)"), ModelConfig())
    group = p.add_mutually_exclusive_group()
    group.add_argument("--resume", action="store_true", help="continue from RUN/last.pt")
    group.add_argument("--overwrite", action="store_true", help="replace an existing run")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def config_flags(
    parser: argparse._ActionsContainer, defaults: Any, only: Collection[str] | None = None
) -> None:
    """``--field-name`` for every field of the config dataclass ``defaults`` (or the fields
    in ``only``), by :func:`doors.config_flags.add_flags`, with the fields' fixed choices
    and the defaults stated in words (learning.config's ``choices``, ``special_defaults``)."""
    add_flags(parser, defaults, only=only, choices=choices(), described=special_defaults())


def explicit_values(args: argparse.Namespace) -> dict[str, Any]:
    """The configuration fields set by flags (of TrainConfig and ModelConfig alike)."""
    return given_values(args, TrainConfig, ModelConfig)


def config_from_args(args: argparse.Namespace) -> TrainConfig:
    """The TrainConfig of parsed flags; with --resume, the saved run's config with the flags
    given explicitly applied on top."""
    values = explicit_values(args)
    cfg = override(TrainConfig(), values)
    saved_path = Path(cfg.run_dir) / "config.json"
    if args.resume and saved_path.is_file():
        cfg = override(TrainConfig.from_dict(json.loads(saved_path.read_text())), values)
    return cfg


# DatasetError: a damaged store (the run resumes from its last epoch once it is mended)
@reports_errors(PROG, LearningError, DatasetError)
def main(argv: list[str] | None = None) -> int:
    """The command line; returns the exit status (2: bad configuration or data, nothing more
    done; 1: training failed, ``TrainingError``)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    plan = prepare(config_from_args(args), resume=args.resume, overwrite=args.overwrite)
    out = execute(plan, progress=not args.quiet)
    print(f"trained {plan.cfg.model} into {out}")
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
