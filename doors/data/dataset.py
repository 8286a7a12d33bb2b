"""A torch ``Dataset`` over the door store, and the labeled subset of its doors.

The store is the zarr v3 group written by ``python -m doors.generate`` (schema in
``docs/conventions.md``). Which training doors count as *labeled* is not in the store: it is
chosen by :func:`labeled_mask` from a fraction and a seed, so every model trained at a given
(fraction, seed) sees the same labeled doors. The rewards of unlabeled doors are never read.

Arrays are chunked by blocks of doors, and reading one door decodes its whole block. The
dataset therefore keeps the last decoded block of images, and :class:`BlockShuffleSampler`
visits the doors block by block (blocks in random order, doors shuffled within a block), which
makes an epoch decode every block once instead of once per door.

Example::

    from torch.utils.data import DataLoader
    ds = DoorDataset("data/doors", "train", labeled_fraction=0.1, seed=0)
    sampler = BlockShuffleSampler(range(len(ds)), ds.block_size, seed=0)
    for batch in DataLoader(ds, batch_size=32, sampler=sampler, num_workers=2):
        batch["images"]   # uint8 (B, m, H, W, 3)
        batch["rewards"]  # float32 (B, n), NaN where batch["labeled"] is False
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any, cast

import numpy as np
import torch
import zarr
from torch.utils.data import Dataset, Sampler

from doors.data.integrity import read_rows
from doors.data.store import (
    COMPLETE_ARRAY,
    KIND,
    SPLITS,
    open_store,
    param_array,
    store_array,
    store_group,
)
from doors.errors import DatasetError
from doors.mechanism import MECHANISMS, mechanism_kind
from planning.actions import primitives_for

_PER_DOOR_ARRAYS = ("images", "actions", "rewards", COMPLETE_ARRAY)
# Salt that separates the labeled-subset stream from every other use of the same seed.
_LABEL_SALT = 0x1ABE1ED


def labeled_mask(n_doors: int, fraction: float, seed: int) -> np.ndarray:
    """The labeled doors among ``n_doors``: a bool array of shape (n_doors,).

    Exactly ``round(fraction * n_doors)`` doors are labeled (at least one when ``n_doors > 0``),
    the first ones of a permutation drawn from ``seed``. The subsets are nested: for one seed,
    every door labeled at a fraction is also labeled at any larger fraction.
    """
    if int(n_doors) != n_doors or n_doors < 0:
        raise DatasetError(f"n_doors must be a non-negative integer, got {n_doors!r}")
    if not 0.0 < fraction <= 1.0:
        raise DatasetError(f"labeled fraction must lie in (0, 1], got {fraction!r}")
    n_doors = int(n_doors)
    order = np.random.default_rng([int(seed), _LABEL_SALT]).permutation(n_doors)
    n_labeled = min(n_doors, max(1, round(fraction * n_doors))) if n_doors else 0
    mask = np.zeros(n_doors, dtype=bool)
    mask[order[:n_labeled]] = True
    return mask


def param_names(root: zarr.Group, split: str) -> tuple[str, ...]:
    """The scalar parameters a store holds for ``split``: its 1-D numeric ``params/<field>``
    arrays (``hinge_side`` 0 left, 1 right), and in a store with sliders :data:`KIND`, sorted;
    colours and ``json`` are left out."""
    if f"{split}/params" not in root:
        return ()
    group = store_group(root, f"{split}/params")
    names = [
        name
        for name, array in group.arrays()
        if array.ndim == 1 and np.dtype(array.dtype).kind == "f"
    ]
    return tuple(sorted(names + ([KIND] if f"{split}/{KIND}" in root else [])))


def param_columns(params: Iterable[Any], names: Iterable[str]) -> dict[str, np.ndarray]:
    """Doors' (or sliders') parameters as the store's ``params/<field>`` columns: float64 (N,)
    each, ``hinge_side`` encoded 0 left, 1 right, :data:`KIND` 0 door, 1 slider, NaN for a field
    the item's kind lacks."""
    params = list(params)

    def value(p: Any, name: str) -> float:
        if name == KIND:
            return float(MECHANISMS.index(mechanism_kind(p)))
        raw = getattr(p, name, None)
        if raw is None:
            return float("nan")
        return float(raw == "right") if name == "hinge_side" else float(raw)

    return {name: np.array([value(p, name) for p in params]) for name in names}


def param_matrix(columns: Iterable[np.ndarray]) -> np.ndarray:
    """Parameter columns (N,) each as the (N, P) float32 matrix a reference model reads: NaN
    (the field of another kind, in a store with sliders) as 0, the kind column telling which
    fields an item has."""
    return np.nan_to_num(np.stack(list(columns), -1).astype(np.float32), nan=0.0)


class DoorDataset(Dataset):
    """The doors of one split of a store, one item per door, read lazily.

    Each item is a dict: ``index`` (int, the door's index in the split), ``images`` (uint8
    tensor (m, H, W, 3)), ``actions`` (float32 (n, 3), raw (psi [rad], radius [m], goal [rad])),
    ``rewards`` (float32 (n,) handle displacement [m]; all NaN for an unlabeled door) and
    ``labeled`` (bool).

    ``images_per_door`` keeps the first m of the stored images of each door (they are taken at
    random angles, so the first m are a random subset); ``None`` keeps all, ``0`` reads none.
    The store is opened on first use in each process, so the dataset can be handed to
    DataLoader workers. The test split is normally used with ``labeled_fraction=1.0``.

    ``with_params`` adds ``params`` to each item: float32 (P,), the door's scalar parameters
    in the order of :attr:`param_names` (only the reference models of ``learning`` read them).
    """

    def __init__(
        self,
        path: str | os.PathLike,
        split: str,
        labeled_fraction: float,
        seed: int,
        images_per_door: int | None = None,
        with_params: bool = False,
    ):
        if split not in SPLITS:
            raise DatasetError(f"split must be one of {SPLITS}, got {split!r}")
        self.path = Path(path)
        self.split = split
        root = open_store(self.path)
        missing = [a for a in _PER_DOOR_ARRAYS if f"{split}/{a}" not in root]
        if missing:
            raise DatasetError(f"{self.path} lacks {', '.join(f'{split}/{a}' for a in missing)}")
        images = store_array(root, f"{split}/images")
        n_doors, n_images, height, width, _ = images.shape
        complete = np.asarray(store_array(root, f"{split}/{COMPLETE_ARRAY}")[:])
        if not complete.all():
            raise DatasetError(
                f"{self.path}: {split} blocks {np.flatnonzero(~complete).tolist()} are incomplete "
                "(finish the store with python -m doors.generate --resume)"
            )
        if images_per_door is None:
            images_per_door = n_images
        if not 0 <= images_per_door <= n_images:
            raise DatasetError(
                f"images_per_door must lie in [0, {n_images}] for this store, got {images_per_door}"
            )
        # the generator's GenerateConfig.to_dict(), read field by field with its defaults
        config = cast("dict[str, Any]", root.attrs.get("config", {}))
        self.preset: str = config.get("preset", "busybox")
        self.primitives: tuple[str, ...] = primitives_for(config.get("mechanisms", ["door"]))
        """The primitives of the store's actions (arcs alone for doors: three columns)."""
        block_size = cast(int, root.attrs.get("block_size", images.chunks[0]))  # written as int
        self.block_size = int(block_size)
        self.images_per_door = int(images_per_door)
        self.n_actions = int(store_array(root, f"{split}/actions").shape[1])
        self.resolution = (int(height), int(width))
        self.labeled = labeled_mask(n_doors, labeled_fraction, seed)
        self.param_names = param_names(root, split)
        if with_params and not self.param_names:
            raise DatasetError(f"{self.path} holds no {split}/params/<field> arrays")
        self.with_params = with_params
        self._process: _ProcessState | None = None

    def __len__(self) -> int:
        return len(self.labeled)

    def __getitem__(self, index: int) -> dict[str, Any]:
        if not 0 <= index < len(self):
            raise IndexError(f"door {index} out of range for {len(self)} doors")
        state = self._state()
        labeled = bool(self.labeled[index])
        if labeled:
            rewards = state.rewards[state.reward_row[index]]
        else:
            rewards = np.full(self.n_actions, np.nan, dtype=np.float32)
        item = {
            "index": int(index),
            "images": torch.from_numpy(state.images_of(index)),
            "actions": torch.from_numpy(state.actions[index]),
            "rewards": torch.from_numpy(rewards),
            "labeled": labeled,
        }
        if self.with_params:
            item["params"] = torch.from_numpy(state.params[index])
        return item

    def rewards(self, indices: Iterable[int]) -> np.ndarray:
        """Rewards [m] of the given labeled doors, float32 (len(indices), n)."""
        indices = np.asarray(list(indices), dtype=np.int64)
        if indices.size and not self.labeled[indices].all():
            raise DatasetError("rewards of unlabeled doors are not available")
        state = self._state()
        return state.rewards[state.reward_row[indices]]

    def params(self, indices: Iterable[int]) -> np.ndarray:
        """Scalar parameters of the given doors, float32 (len(indices), P), in the order of
        :attr:`param_names` (needs ``with_params``)."""
        if not self.with_params:
            raise DatasetError("this DoorDataset was opened without with_params")
        return self._state().params[np.asarray(list(indices), dtype=np.int64)]

    def _state(self) -> _ProcessState:
        # One open store per process: a handle inherited through fork is not reused.
        if self._process is None or self._process.pid != os.getpid():
            self._process = _ProcessState(self)
        return self._process

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_process"] = None
        return state


class _ProcessState:
    """What one process holds of the store: the open group, small arrays, one block of images."""

    def __init__(self, dataset: DoorDataset):
        self.pid = os.getpid()
        root = open_store(dataset.path)
        split = dataset.split
        self.path, self.split = dataset.path, split
        self.images_array = store_array(root, f"{split}/images")
        self.images_per_door = dataset.images_per_door
        self.block_size = dataset.block_size
        self.actions = self._read(store_array(root, f"{split}/actions")).astype(np.float32)
        labeled_rows = np.flatnonzero(dataset.labeled)
        # Only the rows of labeled doors are requested from the store.
        rewards = store_array(root, f"{split}/rewards")
        self.rewards = self._read(rewards, labeled_rows).astype(np.float32)
        self.reward_row = np.full(len(dataset.labeled), -1, dtype=np.int64)
        self.reward_row[labeled_rows] = np.arange(len(labeled_rows))
        if dataset.with_params:
            names = dataset.param_names
            self.params = param_matrix(
                self._read(store_array(root, f"{split}/{param_array(n)}")) for n in names
            )
        self._block: int | None = None
        self._block_images: np.ndarray | None = None

    def _read(self, array: zarr.Array, rows: slice | np.ndarray = slice(None)) -> np.ndarray:
        """``array[rows]``; a chunk that cannot be decoded is a DamagedStore naming its block."""
        return read_rows(array, rows, self.path, self.split, self.block_size)

    def images_of(self, index: int) -> np.ndarray:
        shape = self.images_array.shape
        if self.images_per_door == 0:
            return np.zeros((0, *shape[2:]), dtype=np.uint8)
        block = index // self.block_size
        if block != self._block:
            start = block * self.block_size
            stop = min(start + self.block_size, shape[0])
            self._block_images = self._read(self.images_array, slice(start, stop))[
                :, : self.images_per_door
            ]
            self._block = block
        assert self._block_images is not None  # read with self._block
        return self._block_images[index - block * self.block_size]


class BlockShuffleSampler(Sampler[int]):
    """Yields ``indices`` block by block: blocks in random order, doors shuffled within a block.

    The order of epoch ``e`` depends only on ``(seed, e)``: call :meth:`set_epoch` before each
    epoch. With ``shuffle=False`` the indices come sorted.
    """

    def __init__(
        self, indices: Iterable[int], block_size: int, shuffle: bool = True, seed: int = 0
    ):
        if block_size < 1:
            raise DatasetError(f"block_size must be at least 1, got {block_size}")
        self.indices = np.sort(np.asarray(list(indices), dtype=np.int64))
        self.block_size = int(block_size)
        self.shuffle = shuffle
        self.seed = int(seed)
        self.epoch = 0

    def set_epoch(self, epoch: int) -> None:
        self.epoch = int(epoch)

    def __len__(self) -> int:
        return len(self.indices)

    def __iter__(self) -> Iterator[int]:
        if not self.shuffle:
            return iter(self.indices.tolist())
        rng = np.random.default_rng([self.seed, self.epoch])
        blocks = self.indices // self.block_size
        order = []
        for block in rng.permutation(np.unique(blocks)):
            order.append(rng.permutation(self.indices[blocks == block]))
        return iter(np.concatenate(order).tolist() if order else [])
