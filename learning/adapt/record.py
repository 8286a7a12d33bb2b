"""A deployment's record: every strategy run on the doors (:func:`adapt_run`) and summarised into
the ``adapt.json`` dictionary, per kind of mechanism on a store of several, with the doors'
parameters that tell which doors a strategy fails."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from doors import DoorParams, SliderParams, mechanism_kind
from doors.cli import needs_extra
from learning.adapt.config import DEFAULTS, AdaptConfig
from learning.adapt.loop import Doors, Episodes, Sampler, Simulator, deploy, run_episodes
from learning.metrics import summarise_episodes
from learning.strategies import MOSES_REFERENCE
from planning.actions import MECHANISM_PRIMITIVES, PRIMITIVES

with needs_extra(__name__, "learning"):  # torch: a library import names the extra
    from learning.evaluate import DEFAULT_BATCH_DOORS, RewardPredictor


def adapt_run(
    model: RewardPredictor,
    doors: Doors,
    strategies: Sequence[str],
    simulate: Simulator,
    sample_candidates: Sampler,
    config: AdaptConfig = DEFAULTS,
    *,
    batch_doors: int = DEFAULT_BATCH_DOORS,
    progress: bool = False,
) -> dict[str, Any]:
    """Run every strategy on the doors, deployed as ``config.residual`` says
    (:func:`deploy`); returns the ``adapt.json`` dictionary."""
    start = time.perf_counter()
    deployed = deploy(model, config.residual, config.kernel)
    strategies_out = {}
    kinds = door_kinds(doors.params)
    per_kind: dict[str, dict[str, Any]] = {kind: {} for kind in dict.fromkeys(kinds or ())}
    for strategy in strategies:
        episodes = run_episodes(
            deployed,
            doors,
            strategy,
            simulate,
            sample_candidates,
            config,
            batch_doors=batch_doors,
            progress=progress,
        )
        strategies_out[strategy] = summarise_episodes(episodes, config.cap) | {
            "interactions": episodes.interactions.tolist(),
            "solved": episodes.solved.tolist(),
            "failed": [] if episodes.failed is None else np.flatnonzero(episodes.failed).tolist(),
        }
        for kind in per_kind:
            per_kind[kind][strategy] = kind_summary(episodes, kinds or [], kind, config.cap)
    return {
        "model": model.model_name,
        "labeled": float(model.labeled),
        "seed": int(model.seed),
        "images_per_door": int(doors.images.shape[1]),
        "n_doors": len(doors.params),
        "steps": config.steps,
        "cap": config.cap,
        "threshold": config.threshold,
        "n_candidates": config.candidates,
        "beta": config.beta,
        "residual": config.residual,
        "executor": config.executor,
        "renderer": config.renderer,
        "kernel": None if config.residual == "none" else dataclasses.asdict(config.kernel),
        "strategies": strategies_out,
        **({"kinds": kinds, "by_kind": per_kind} if kinds else {}),
        "doors": door_table(doors.params),
        "reference_moses_2020": dict(MOSES_REFERENCE),
        "seconds": time.perf_counter() - start,
    }


def door_kinds(params: Sequence[Any]) -> list[str] | None:
    """Each test item's mechanism kind, where the items are of several kinds; else None (doors
    alone, or the tests' closed-form doors), and ``adapt.json`` stays as it was."""
    if not all(isinstance(p, DoorParams | SliderParams) for p in params):
        return None
    kinds = [mechanism_kind(p) for p in params]
    return kinds if len(set(kinds)) > 1 else None


def kind_summary(episodes: Episodes, kinds: Sequence[str], kind: str, cap: int) -> dict[str, Any]:
    """:func:`~learning.metrics.summarise_episodes` of the items of ``kind``, and the share of
    their first tries whose primitive is the kind's own (``first_primitive_match``: an arc on
    a door, a line on a slider)."""
    rows = np.array([k == kind for k in kinds])
    fields = [f.name for f in dataclasses.fields(Episodes)]
    mine = Episodes(
        *(
            value[rows] if isinstance(value, np.ndarray) else value
            for value in (getattr(episodes, name) for name in fields)
        )
    )
    out = summarise_episodes(mine, cap) | {"n_doors": int(rows.sum())}
    if mine.first_actions is not None:
        first = mine.first_actions
        tried = ~np.isnan(first).any(axis=1)
        codes = first[tried, 3] if first.shape[1] > 3 else np.zeros(int(tried.sum()))
        own = PRIMITIVES.index(MECHANISM_PRIMITIVES[kind][0])
        out["first_primitive_match"] = float(np.mean(codes == own)) if tried.any() else None
    return out


DOOR_FIELDS = ("handle_offset", "hinge_side", "width", "opening_limit")
"""The parameters of each test door that ``adapt.json`` keeps (``doors``), to tell which doors a
strategy fails: the hinge-to-handle distance the radius must match, the side, the size, the
limit the goal must reach."""


def door_table(params: Sequence[Any]) -> dict[str, list] | None:
    """The doors' :data:`DOOR_FIELDS` as columns, or None for doors that are not
    ``doors.DoorParams`` (the tests' closed-form doors)."""
    if not all(isinstance(p, DoorParams) for p in params):
        return None
    return {name: [getattr(p, name) for p in params] for name in DOOR_FIELDS}
