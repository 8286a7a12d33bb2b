"""Whether a door store is still what its generator wrote: per-block digests and verification.

Each block of each split gets a digest when it is generated (in the process or cluster task
that computes it) and the digest is written with the block, before its completion flag, into
``{split}/block_digest``: one string per block, ``"sha256:<64 hex digits>"`` (format in
docs/dataset.md). The digest covers the block's decoded values, so it catches what the
completion flags cannot: a chunk that was truncated, overwritten or lost after the block was
written (zarr reads a missing chunk as zeros without complaint).

:func:`check_block` decodes every chunk of one block and recomputes its digest;
:func:`iter_checks` checks many blocks, in several processes. Every store of the schema
:func:`doors.data.store.open_store` reads has digests (they came before schema version 2).
:func:`read_rows` is how readers turn a decode failure into one :class:`DamagedStore` error
that names the store, the split, the block and the repair command.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np
import zarr

from doors.data.store import COMPLETE_ARRAY, DIGEST_ARRAY, store_array, store_group
from doors.engine import LocalEngine
from doors.errors import DamagedStore, DoorError

DIGEST_ALGORITHM = "sha256"


def block_digest(arrays: dict[str, Any]) -> str:
    """The digest of one block's arrays (name -> array with the block's doors first).

    SHA-256 over the arrays in name order, each as its name, dtype, shape and values (strings
    UTF-8 encoded, each preceded by its byte length), so the digest depends on the values alone
    and not on how they were compressed or chunked.
    """
    h = hashlib.sha256()
    for name in sorted(arrays):
        value = np.asarray(arrays[name])
        strings = value.dtype.kind in "OUT"
        h.update(f"{name}|{'str' if strings else value.dtype.str}|{value.shape}|".encode())
        if strings:
            for item in value.ravel():
                data = str(item).encode("utf-8")
                h.update(len(data).to_bytes(8, "little") + data)
        else:
            h.update(np.ascontiguousarray(value).tobytes())
    return f"{DIGEST_ALGORITHM}:{h.hexdigest()}"


def block_arrays(root: zarr.Group, split: str) -> list[str]:
    """The per-door arrays of a split that a block's digest covers (all but the flags)."""
    group = store_group(root, split)
    names = [name for name, _ in group.arrays() if name not in (COMPLETE_ARRAY, DIGEST_ARRAY)]
    if "params" in group:
        names += [f"params/{name}" for name, _ in store_group(group, "params").arrays()]
    return sorted(names)


@dataclass(frozen=True)
class BlockCheck:
    """The outcome of checking one block: ``problem`` is None for a block that is whole."""

    split: str
    block: int
    problem: str | None
    digest_checked: bool


def check_block(path: str | os.PathLike, split: str, block: int, block_size: int) -> BlockCheck:
    """Decode every array of one block and compare its digest with the stored one."""
    root = zarr.open_group(str(path), mode="r")
    n = store_array(root, f"{split}/{COMPLETE_ARRAY}").shape[0]
    if not 0 <= block < n:
        raise DoorError(f"{split} has no block {block}")
    start = block * block_size
    arrays: dict[str, np.ndarray] = {}
    for name in block_arrays(root, split):
        array = store_array(root, f"{split}/{name}")
        stop = min(start + block_size, array.shape[0])
        try:
            arrays[name] = np.asarray(array[start:stop])
        except Exception as error:  # the codecs raise RuntimeError, ValueError, ...
            return BlockCheck(split, block, f"{name} cannot be decoded: {error}", False)
        if arrays[name].shape[:1] != (stop - start,):
            return BlockCheck(split, block, f"{name} has the wrong shape", False)
    try:
        stored = str(store_array(root, f"{split}/{DIGEST_ARRAY}")[block])
    except Exception as error:
        return BlockCheck(split, block, f"its digest cannot be decoded: {error}", False)
    if not stored:
        return BlockCheck(split, block, "no digest was recorded for it", False)
    if stored != block_digest(arrays):
        return BlockCheck(split, block, "its values differ from its digest", True)
    return BlockCheck(split, block, None, True)


def complete_blocks(root: zarr.Group, splits: Iterable[str]) -> list[tuple[str, int]]:
    """``(split, block)`` of every block marked complete."""
    return [
        (split, int(block))
        for split in splits
        for block in np.flatnonzero(
            np.asarray(store_array(root, f"{split}/{COMPLETE_ARRAY}")[:], dtype=bool)
        )
    ]


def iter_checks(
    path: str | os.PathLike, blocks: list[tuple[str, int]], block_size: int, workers: int = 1
) -> Iterator[BlockCheck]:
    """:func:`check_block` of each block, in this process or in ``workers`` processes (the
    decoding and hashing are CPU-bound), as they finish."""
    check = partial(_check, path, block_size)
    with LocalEngine(max(1, workers)) as engine:
        for _, result in engine.map_unordered(check, blocks):
            yield result


def _check(path: str | os.PathLike, block_size: int, block: tuple[str, int]) -> BlockCheck:
    return check_block(path, *block, block_size)


def summarise_checks(checks: Iterable[BlockCheck]) -> dict[str, Any]:
    """The ``verify`` section of ``doors.inspect --json``."""
    checks = sorted(checks, key=lambda c: (c.split, c.block))
    damaged = [
        {"split": c.split, "block": c.block, "problem": c.problem} for c in checks if c.problem
    ]
    return {
        "blocks_checked": len(checks),
        "digests_checked": sum(c.digest_checked for c in checks),
        "damaged": damaged,
        "whole": not damaged,
    }


def read_rows(
    array: zarr.Array, rows: slice | np.ndarray, store: object, split: str, block_size: int
) -> np.ndarray:
    """``array[rows]`` (a slice or an array of door indices along the first axis; only those
    rows are requested), or :class:`DamagedStore` naming the first block of ``rows`` that
    cannot be decoded."""

    def get(selection: slice | np.ndarray) -> np.ndarray:
        if isinstance(selection, slice):
            return np.asarray(array[selection])
        return np.asarray(array.oindex[np.asarray(selection, dtype=np.int64)])

    try:
        return get(rows)
    except Exception as error:  # the codecs raise RuntimeError, ValueError, ...
        if isinstance(rows, slice):
            rows = np.arange(*rows.indices(array.shape[0]))
        blocks = np.asarray(rows, dtype=np.int64) // block_size
        for block in np.unique(blocks):
            try:
                get(np.asarray(rows)[blocks == block])
            except Exception as block_error:
                name = array.path.split("/", 1)[-1]
                raise DamagedStore(store, split, int(block), f"{name}: {block_error}") from error
        raise


def read_split(group: zarr.Group, name: str, rows: slice | np.ndarray = slice(None)) -> np.ndarray:
    """:func:`read_rows` of the array ``name`` of a split's group (``root["test"]``): the store,
    the split and the block size are the group's."""
    array = store_array(group, name)
    store = getattr(group.store, "root", group.store)
    return read_rows(array, rows, store, group.path.split("/")[0], array.chunks[0])
