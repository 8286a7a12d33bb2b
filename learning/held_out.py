"""The test split, read one way: consecutive test doors as :class:`DoorBatch`es.

Evaluation (:mod:`learning.evaluate`) scores them batch by batch; the deployment
(:mod:`learning.adapt`) meets them with their ``doors.DoorParams`` for the simulator. The
arrays are the store's (docs/conventions.md); every read is checked by
``doors.data.integrity.read_split``.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Iterator

import numpy as np
import zarr

from doors import DoorParams
from doors.data.integrity import read_split
from doors.data.store import array_shape, param_array
from doors.mechanism import MECHANISMS, Mechanism, mechanism_from_dict


@dataclasses.dataclass(frozen=True)
class DoorBatch:
    """Consecutive test doors as the store holds them (shapes in the conventions' schema)."""

    images: np.ndarray  # (B, m, H, W, 3) uint8, the first m stored images
    actions: np.ndarray  # (B, n, 3) raw actions
    rewards: np.ndarray  # (B, n) [m]
    candidates: np.ndarray  # (B, C, 3)
    candidate_rewards: np.ndarray  # (B, C) [m]
    optimal_reward: np.ndarray  # (B,) [m], as stored (float32)
    params: dict[str, np.ndarray]  # params/<name> columns (B,) the model reads, or none
    door_params: tuple[Mechanism, ...] | None  # each item's, for the simulator, if asked for


def n_test_doors(split: zarr.Group, max_doors: int | None = None) -> int:
    """The number of test doors, or ``max_doors`` if that is fewer."""
    n = array_shape(split, "images")[0]
    return n if max_doors is None else min(max_doors, n)


def read_doors(
    split: zarr.Group,
    doors: slice,
    images_per_door: int,
    param_names: tuple[str, ...] = (),
    door_params: bool = False,
) -> DoorBatch:
    """The test doors ``doors`` with their first ``images_per_door`` images, the
    ``params/<name>`` columns of ``param_names`` (what a reference model reads) and, with
    ``door_params``, each door's ``doors.DoorParams`` (``params/json``)."""
    return DoorBatch(
        images=read_split(split, "images", doors)[:, :images_per_door],
        actions=read_split(split, "actions", doors).astype(np.float32),
        rewards=read_split(split, "rewards", doors).astype(np.float32),
        candidates=read_split(split, "candidates", doors).astype(np.float32),
        candidate_rewards=read_split(split, "candidate_rewards", doors).astype(np.float32),
        optimal_reward=read_split(split, "optimal_reward", doors),
        params={name: read_split(split, param_array(name), doors) for name in param_names},
        door_params=_door_params(split, doors) if door_params else None,
    )


def iter_batches(
    split: zarr.Group,
    n_doors: int,
    images_per_door: int,
    batch_doors: int,
    param_names: tuple[str, ...] = (),
    images: np.ndarray | None = None,
) -> Iterator[DoorBatch]:
    """:func:`read_doors` of the first ``n_doors`` test doors, ``batch_doors`` at a time; with
    ``images`` (n_doors, m, H, W, 3), those doors' images shown instead of the stored ones
    (another renderer's of the same views)."""
    for start in range(0, n_doors, batch_doors):
        doors = slice(start, min(start + batch_doors, n_doors))
        batch = read_doors(split, doors, images_per_door, param_names)
        if images is not None:
            batch = dataclasses.replace(batch, images=images[doors, :images_per_door])
        yield batch


def _door_params(split: zarr.Group, doors: slice) -> tuple[Mechanism, ...]:
    """The items' parameters (``params/json``), each of its kind (the ``kind`` array of a store
    of several kinds; doors otherwise)."""
    texts = read_split(split, "params/json", doors)
    if "kind" not in split:
        return tuple(DoorParams.from_dict(json.loads(str(text))) for text in texts)
    kinds = read_split(split, "kind", doors)
    return tuple(
        mechanism_from_dict(MECHANISMS[int(code)], json.loads(str(text)))
        for code, text in zip(kinds, texts, strict=True)
    )
