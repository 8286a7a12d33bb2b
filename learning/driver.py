"""What evaluation and deployment share: a trained run opened on a store's test split.

:func:`open_run` checks that the run is complete, opens the store's test split, loads the
model (``learning.load``) and settles how many images per door it is shown: what
:mod:`learning.evaluate` and :mod:`learning.adapt` both do before their own work.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import zarr

from doors.data.store import array_shape, open_test_split
from learning.errors import EvaluationError

if TYPE_CHECKING:
    from learning.interface import RewardPredictor


@dataclasses.dataclass(frozen=True)
class OpenRun:
    """A run's model on a store's test split, with the images per door it is shown."""

    run: Path
    data: str
    """The store as given (a path relative to where the command ran), for the records."""
    model: RewardPredictor
    split: zarr.Group
    images_per_door: int


def configured_images_per_door(model: RewardPredictor, stored: int) -> int:
    """The number of images per door the run was trained with (its config), else ``stored``."""
    config = model.config
    if dataclasses.is_dataclass(config) and not isinstance(config, type):
        config = dataclasses.asdict(config)
    value = config.get("images_per_door") if isinstance(config, dict) else None
    return stored if value is None else int(value)


def checked_images_per_door(
    model: RewardPredictor, split: zarr.Group, requested: int | None
) -> int:
    """``requested``, or the run's own number (:func:`configured_images_per_door`); an
    :class:`~learning.errors.EvaluationError` unless the store holds that many."""
    stored = array_shape(split, "images")[1]
    m = configured_images_per_door(model, stored) if requested is None else requested
    if not 1 <= m <= stored:
        raise EvaluationError(f"images per door must lie in [1, {stored}], got {m}")
    return m


def open_run(
    run_dir: str | os.PathLike, data_dir: str | os.PathLike, requested_images: int | None = None
) -> OpenRun:
    """The complete run in ``run_dir`` on the test split of the store ``data_dir``."""
    import learning

    run = Path(run_dir)
    if not (run / "summary.json").exists():
        raise EvaluationError(f"{run} is not a complete run (no summary.json); train it first")
    split = open_test_split(data_dir)
    model: Any = learning.load(run)
    width = getattr(getattr(model, "featurize", None), "space", None)
    stored = array_shape(split, "actions")[-1]
    if width is not None and width.width != stored:
        raise EvaluationError(
            f"{run} was trained on actions of {width.width} columns ({', '.join(width.primitives)}"
            f"), but {data_dir} holds actions of {stored}: evaluate it on a store of its kinds"
        )
    m = checked_images_per_door(model, split, requested_images)
    return OpenRun(run, str(data_dir), model, split, m)
