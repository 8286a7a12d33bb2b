"""From the door store to model batches: door splits, action features, in-memory door sets.

Training doors are split three ways (all derived from the seed, so every model at a given
labeled fraction and seed uses the same doors):

- ``val``: a share of the labeled doors, held out whole (images too) for the validation RMSE;
- ``labeled``: the other labeled doors, the only ones whose rewards are read for training;
- ``all``: every training door except ``val``, labeled or not (for the image losses).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, replace

import numpy as np
import torch
from torch import Tensor
from torch.utils.data import DataLoader

from doors.data.dataset import BlockShuffleSampler, DoorDataset
from planning import ActionSpace

_VAL_SALT = 0x7A1


def shuffled_indices(n: int, batch_size: int, generator: torch.Generator) -> Iterator[Tensor]:
    """An epoch's minibatches of ``0 .. n-1`` (the last one may be smaller), in a random order
    drawn from ``generator`` (on its device): how every in-memory training set is visited."""
    order = torch.randperm(n, generator=generator, device=generator.device)
    for start in range(0, n, batch_size):
        yield order[start : start + batch_size]


@dataclass(frozen=True)
class Batch:
    """Doors as the models consume them (tensors on the training device).

    ``features`` (B, n, F) action features, ``rewards`` (B, n) [m] (NaN where not labeled),
    ``labeled`` (B,) bool, ``images`` uint8 (B, m, H, W, 3) or None, ``context`` (B, c_dim) or
    None (a frozen encoder's output, precomputed for a finetuning phase), ``params`` (B, P)
    the doors' true scalar parameters or None (read only for the reference models),
    ``geometry`` (B, G) the geometry front-end's standardised reading of the doors or None
    (precomputed, read only by the models built on the front-end).
    """

    features: Tensor
    rewards: Tensor
    labeled: Tensor
    images: Tensor | None = None
    context: Tensor | None = None
    params: Tensor | None = None
    geometry: Tensor | None = None

    def __len__(self) -> int:
        return len(self.labeled)

    @property
    def n_images(self) -> int:
        return 0 if self.images is None else self.images.shape[0] * self.images.shape[1]

    def select(self, index: Tensor) -> Batch:
        """The doors at ``index`` (a LongTensor on the batch's device)."""

        def pick(value: Tensor | None) -> Tensor | None:
            return None if value is None else value[index]

        return Batch(
            self.features[index],
            self.rewards[index],
            self.labeled[index],
            pick(self.images),
            pick(self.context),
            pick(self.params),
            pick(self.geometry),
        )

    def shuffled(self, batch_size: int, generator: torch.Generator) -> Iterator[Batch]:
        """Minibatches of ``batch_size`` doors in a random order drawn from ``generator``."""
        for index in shuffled_indices(len(self), batch_size, generator):
            yield self.select(index.to(self.labeled.device))


@dataclass(frozen=True)
class DoorSplits:
    """Indices (sorted int64 arrays) of the training doors, see the module docstring."""

    all: np.ndarray
    labeled: np.ndarray
    val: np.ndarray

    @property
    def every(self) -> np.ndarray:
        """Every training door, the validation doors too: what a phase that reads no labels
        trains on, whatever the labeled fraction."""
        return np.union1d(self.all, self.val)


def split_doors(
    labeled: np.ndarray, val_fraction: float, seed: int, max_doors: int | None = None
) -> DoorSplits:
    """Split training doors given their labeled mask (from ``doors.data.dataset.labeled_mask``).

    ``round(val_fraction * n_labeled)`` labeled doors (at least one when there are two or more
    labeled doors and ``val_fraction > 0``) are held out, chosen by a permutation from ``seed``.
    ``max_doors`` keeps only the first doors of the split (quick runs).
    """
    n = len(labeled) if max_doors is None else min(max_doors, len(labeled))
    labeled_idx = np.flatnonzero(labeled[:n])
    n_val = 0
    if val_fraction > 0 and len(labeled_idx) >= 2:
        n_val = min(len(labeled_idx) - 1, max(1, round(val_fraction * len(labeled_idx))))
    val = np.sort(np.random.default_rng([seed, _VAL_SALT]).permutation(labeled_idx)[:n_val])
    keep = np.setdiff1d(np.arange(n), val)
    return DoorSplits(all=keep, labeled=np.setdiff1d(labeled_idx, val), val=val)


def epoch_doors(splits: DoorSplits, labeled_repeat: int) -> np.ndarray:
    """The doors of one SSNP epoch: every training door, the labeled ones ``labeled_repeat``
    times (oversampled so that the reward loss sees them more often)."""
    return np.sort(np.concatenate([splits.all, np.repeat(splits.labeled, labeled_repeat - 1)]))


class Featurizer:
    """Raw actions (..., width) -> the action space's normalised features, as float32 tensors
    (``primitives``: the store's, arcs alone for a store of doors)."""

    def __init__(self, preset: str, primitives: tuple[str, ...] = ("arc",)):
        self.space = ActionSpace(preset=preset, primitives=tuple(primitives))
        self.dim = self.space.feature_dim

    def __call__(self, actions: np.ndarray | Tensor, device: torch.device | str = "cpu") -> Tensor:
        if isinstance(actions, Tensor):
            actions = actions.cpu().numpy()
        return torch.from_numpy(self.space.features(actions)).to(device)


def to_batch(
    item: dict, featurize: Featurizer, device: torch.device, readings: Tensor | None = None
) -> Batch:
    """A collated DataLoader item of :class:`~doors.data.dataset.DoorDataset` -> :class:`Batch`;
    ``readings`` (one row per door of the dataset) gives each door's ``geometry``."""
    images = item["images"]
    return Batch(
        features=featurize(item["actions"], device),
        rewards=item["rewards"].to(device),
        labeled=item["labeled"].to(device),
        images=images.to(device) if images.shape[1] else None,
        params=item["params"].to(device) if "params" in item else None,
        geometry=None if readings is None else readings[item["index"]].to(device),
    )


Indices = Sequence[int] | np.ndarray
"""Doors of a store by index: a sequence or an int array (as :class:`DoorSplits` holds them)."""


def door_loader(
    dataset: DoorDataset,
    indices: Indices,
    batch_size: int,
    shuffle: bool,
    seed: int,
    workers: int,
) -> DataLoader:
    """Batches of the given doors, read block by block (see BlockShuffleSampler)."""
    sampler = BlockShuffleSampler(indices, dataset.block_size, shuffle=shuffle, seed=seed)
    return DataLoader(
        dataset,
        batch_size=batch_size,
        sampler=sampler,
        num_workers=workers,
        persistent_workers=workers > 0,
    )


def load_doors(
    dataset: DoorDataset,
    indices: Indices,
    featurize: Featurizer,
    device: torch.device,
    encode: Callable[[Batch], Tensor] | None = None,
    readings: Tensor | None = None,
) -> Batch:
    """All the given doors as one in-memory :class:`Batch`, with their images (if the dataset
    reads any) or, given ``encode`` (a batch -> its context), with their contexts instead: then
    only one loader batch of images is held at a time. ``readings``: as for :func:`to_batch`."""
    parts = []
    for item in door_loader(dataset, indices, 256, shuffle=False, seed=0, workers=0):
        part = to_batch(item, featurize, device, readings)
        parts.append(part if encode is None else with_context(part, encode(part)))
    if not parts:
        raise ValueError("no doors to load")

    def cat(name: str) -> Tensor | None:
        values = [getattr(p, name) for p in parts]
        return None if values[0] is None else torch.cat(values)

    names = ("features", "rewards", "labeled", "images", "context", "params", "geometry")
    return Batch(*(cat(name) for name in names))  # type: ignore[arg-type]  # None stays None


def with_context(batch: Batch, context: Tensor) -> Batch:
    """The same doors with a precomputed context and without their images."""
    return replace(batch, images=None, context=context)
