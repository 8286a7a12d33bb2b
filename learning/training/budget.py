"""The step-budget arithmetic: from a configuration as requested to the one a run trains at.

Pure functions of the configuration and the run's door splits. A joint model (the SSNP) trains
for a number of optimiser steps (its step budget), turned into epochs over the run's epoch
doors; a model's phase on the labeled doors is capped in steps (``labeled_steps``). What a run
records in ``config.json`` is :func:`resolved`: every default written in.
"""

from __future__ import annotations

import dataclasses
import math

from doors.data.dataset import labeled_mask
from learning.config import TrainConfig
from learning.data import DoorSplits, epoch_doors, split_doors
from learning.registry import info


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
    fraction and the seed alone (what learning.training.plan.prepare gets from the store's
    labeled mask)."""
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
    labeled_steps = math.ceil(n_labeled / cfg.batch_size)
    if info(cfg.model).pretrains:
        return dataclasses.replace(
            cfg, finetune_epochs=min(cfg.finetune_epochs, max(1, cap // labeled_steps))
        )
    return dataclasses.replace(cfg, epochs=min(cfg.run_epochs, max(1, cap // labeled_steps)))
