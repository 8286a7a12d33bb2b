"""The epoch loop: a prepared run (learning.training.plan) trained phase by phase, each epoch's
optimiser steps, its validation, its metrics line and its checkpoints (:func:`execute`).

A run directory holds ``config.json``, ``metrics.jsonl`` (one line per epoch), ``last.pt`` and
``best.pt`` (checkpoint dicts: model, optimizer, epoch, phase, config, data, and the training
state) and, written last, ``summary.json``.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch
from tqdm import tqdm

from doors.atomic import save_torch, write_json
from doors.data.dataset import BlockShuffleSampler
from doors.environment import environment
from learning.data import (
    Batch,
    Featurizer,
    door_loader,
    epoch_doors,
    load_doors,
    to_batch,
    with_context,
)
from learning.errors import TrainingError
from learning.frontend import GEOMETRY, load_frontend
from learning.interface import DoorModel
from learning.models import build_model
from learning.phase_cache import held_phase
from learning.registry import info
from learning.training.optim import optimiser_step, set_learning_rate
from learning.training.plan import Plan
from learning.training.run_dir import (
    RUN_FILES,
    append_metrics,
    start_run_dir,
    truncate_metrics,
    up_to,
)
from learning.training.schedule import Phase, epoch_generator, kl_weight, learning_rate, phases
from learning.training.validation import contexts, validate


@dataclass
class Run:
    """A run being trained: what all its phases share."""

    plan: Plan
    model: DoorModel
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
    run = start_run(plan, featurize)
    first = 0
    for phase in phases(run.model, cfg):
        last = first + phase.epochs
        if run.state["epoch"] < last:
            resumed = ckpt is not None and ckpt["phase"] == phase.name
            optimizer_state = ckpt["optimizer"] if ckpt is not None and resumed else None
            if phase.part is not None and cfg.phase_cache is not None:
                _cached_phase(run, phase, first, optimizer_state, progress)
            else:
                _run_phase(run, phase, first, optimizer_state, progress)
        first = last
    write_json(plan.out / "summary.json", _summary(run))
    return plan.out


def start_run(plan: Plan, featurize: Featurizer) -> Run:
    """The model, fresh (its scales fitted, the run directory started) or from the checkpoint
    being resumed, with the validation doors and the training state."""
    cfg, out, device, dataset, ckpt = plan.cfg, plan.out, plan.device, plan.dataset, plan.checkpoint
    param_names = dataset.param_names if dataset.with_params else ()
    # what the model reads of a door besides its images: its parameters or the front-end's geometry
    width = len(param_names) if plan.readings is None else plan.readings.shape[1]
    model = build_model(cfg.model, cfg.model_config, featurize.dim, width).to(device)
    if ckpt is None:
        start_run_dir(out, RUN_FILES, cfg.to_dict())
        if plan.readings is not None:  # the trained front-end, frozen inside the model
            model.frontend = load_frontend(cfg.run_frontend).to(device)
        model.reward_scale.fit(torch.from_numpy(dataset.rewards(plan.splits.labeled)).to(device))
        if param_names:  # the reference models: the training doors' parameter spread
            # every training door's: the spread does not depend on the labeled fraction
            model.param_scale.fit(torch.from_numpy(dataset.params(plan.splits.every)).to(device))
        state: dict[str, Any] = {
            "epoch": 0,
            "best_val_rmse": None,
            "best_epoch": None,
            "seconds": {},
            "reused_phases": [],
        }
    else:
        model.load_state_dict(ckpt["model"])
        write_json(out / "config.json", cfg.to_dict())
        truncate_metrics(out / "metrics.jsonl", up_to(ckpt["epoch"]))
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
            truncate_metrics(metrics, up_to(first))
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
            self.val = with_context(self.val, contexts(run.model, self.val))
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

            sampler = loader.sampler
            assert isinstance(sampler, BlockShuffleSampler)

            def streamed(epoch: int, generator: torch.Generator) -> Iterable[Batch]:
                sampler.set_epoch(epoch)
                return (
                    to_batch(item, run.featurize, plan.device, plan.readings) for item in loader
                )

            return streamed, len(loader)
        # A frozen statistician's view of each door is computed once, as it is loaded.
        frozen = phase.frozen is not None
        encode = (lambda part: contexts(run.model, part)) if frozen else None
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
            context_batches(model, self.action_doors, cfg.batch_size, generator)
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
            set_learning_rate(self.optimizer, lr)
            loss, terms = phase.loss(batch, beta, generator)
            if not torch.isfinite(loss):
                raise TrainingError(f"loss is {loss.item()} at epoch {epoch + 1}, step {i}")
            optimiser_step(loss, self.optimizer, phase.parameters, cfg.grad_clip)
            for _ in range(phase.action_steps):
                assert action_batches is not None  # a phase with action steps holds its doors
                action_loss, _ = model.action_loss(next(action_batches), beta, generator)
                optimiser_step(action_loss, self.optimizer, phase.parameters, cfg.grad_clip)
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
        append_metrics(out / "metrics.jsonl", record)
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


def context_batches(
    model: DoorModel, doors: Batch, batch_size: int, generator: torch.Generator
) -> Iterator[Batch]:
    """Endless minibatches of ``doors`` with their contexts encoded now (no gradient): what
    the action model trains on between the SSNP's steps in this epoch."""
    pool = with_context(doors, contexts(model, doors))
    while True:
        yield from pool.shuffled(batch_size, generator)
