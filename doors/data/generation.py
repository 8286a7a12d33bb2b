"""The dataset generator: doors -> images, actions and rewards -> a zarr v3 store.

:func:`generate` writes (or completes) a store; its command line is ``python -m doors.generate``
(doors/generate.py): ``--n 8000`` writes the paper's dataset (8000 training and 200 test doors,
10 images and 10 actions each, 100 regret candidates per test door). The schema is in
docs/conventions.md, the image distribution, resuming and cluster use in docs/dataset.md.

The unit of work is :func:`generate_block`, a pure function of ``(config, split, start, stop)``:
every door draws its random numbers from its own stream, seeded by ``(seed, split, index)``, so
the arrays do not depend on which process computes which block, nor in which order. The driver
maps it with an engine (:mod:`doors.engine`: a local process pool, or Ray tasks on a cluster,
docs/distributed.md) and writes each block it gets back.

Interruption safety: the store's metadata is written into a temporary directory and moved into
place whole; each block's arrays are written (each chunk atomically, by zarr's local store), and
only then is the block marked in ``{split}/block_complete``. ``--resume`` redoes exactly the
blocks that are not marked.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Iterator
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

import planning
from doors import engine as engines
from doors.cli import needs_extra
from doors.errors import GenerateError
from doors.mechanism import MECHANISMS, Mechanism, sample_mechanism
from planning.actions import ARC

with needs_extra(__name__, "data"):  # without it, MissingExtra names the data extra
    import zarr
    from tqdm import tqdm

    from doors.data.cameras import Camera, sample_views
    from doors.data.integrity import block_digest, complete_blocks, iter_checks
    from doors.data.keypoints import view_keypoints
    from doors.data.looks import jitter_camera, random_appearance, varied_appearance
    from doors.data.render import DoorRenderer, shared_renderer
    from doors.data.store import (
        COMPLETE_ARRAY,
        SPLITS,
        GenerateConfig,
        array_specs,
        param_fields,
        pending_blocks,
        prepare_store,
        write_block,
    )

SPLIT_IDS = {"train": 0, "test": 1}
"""The split's entry in each door's seed: ``SeedSequence([seed, SPLIT_IDS[split], index])``."""


# The unit of work ------------------------------------------------------------------------------
def door_streams(seed: int, split: str, index: int) -> dict[str, np.random.Generator]:
    """The independent random streams of one door, derived from ``(seed, split, index)`` only.

    One stream per purpose, so that changing, say, the number of images leaves the door's
    parameters and actions unchanged.
    """
    root = np.random.SeedSequence([int(seed), SPLIT_IDS[split], int(index)])
    # Spawned children are numbered: a stream added at the end leaves the others as they were.
    params, views, actions, candidates, appearance, intrinsics = root.spawn(6)
    return {
        "params": np.random.default_rng(params),
        "views": np.random.default_rng(views),
        "actions": np.random.default_rng(actions),
        "candidates": np.random.default_rng(candidates),
        "appearance": np.random.default_rng(appearance),
        "intrinsics": np.random.default_rng(intrinsics),
    }


def door_views(
    config: GenerateConfig, split: str, index: int
) -> tuple[Mechanism, np.ndarray, list[Camera]]:
    """One item's parameters (a door's or a slider's), its images' joint coordinates (float32, as
    stored) and cameras: what its images and keypoint labels are computed from, without
    rendering."""
    return _door_views(config, index, door_streams(config.seed, split, index))


def _door_views(config: GenerateConfig, index: int, streams: dict[str, np.random.Generator]):
    params = sample_mechanism(config.kind(index), streams["params"], config.preset)
    angles, cameras = sample_views(
        streams["views"], params, config.images, config.preset, config.views
    )
    if config.appearance == "varied":
        cameras = [jitter_camera(streams["intrinsics"], camera) for camera in cameras]
    return params, angles.astype(np.float32), cameras  # rendered at exactly the stored angles


def generate_block(config: GenerateConfig, split: str, start: int, stop: int) -> dict[str, Any]:
    """The arrays of doors ``start .. stop-1`` of ``split``: name -> array with first axis
    ``stop - start``, as in :func:`array_specs`. Pure: the same arguments give the same arrays
    in any process (it renders with this process's shared renderer).
    """
    if split not in SPLITS:
        raise GenerateError(f"split must be one of {SPLITS}, got {split!r}")
    if not 0 <= start < stop <= config.n_doors(split):
        raise GenerateError(f"bad door range [{start}, {stop}) for {split}")
    renderer = shared_renderer(config.resolution, config.resolution, config.shading == "lit")
    space = config.action_space()
    specs = array_specs(config, split)
    out: dict[str, Any] = {
        name: np.empty((stop - start, *shape), dtype=object if dtype is str else dtype)
        for name, (shape, dtype) in specs.items()
    }
    for row, index in enumerate(range(start, stop)):
        door = _generate_door(config, split, index, renderer, space)
        for name, value in door.items():
            out[name][row] = value
    return out


def _generate_door(
    config: GenerateConfig, split: str, index: int, renderer: DoorRenderer, space
) -> dict[str, Any]:
    """One item's entries of every array of :func:`array_specs`."""
    streams = door_streams(config.seed, split, index)
    params, angles, cameras, views = render_door(config, split, index, renderer)
    actions = space.sample(streams["actions"], config.actions)
    optimal = planning.optimal_action(params)
    if len(optimal) < space.width:  # a door's arc, in the layout of both primitives
        optimal = np.append(optimal, ARC)
    parts = [actions, optimal[None]]
    if split == "test":
        candidates = space.sample(streams["candidates"], config.candidates)
        parts.append(candidates)
    # Rewards of actions stored as float32 are computed from the float32 values, so that a
    # stored action and its stored reward always agree.
    batch = np.concatenate(parts).astype(np.float32)
    rewards, outcomes = planning.rewards(params, batch.astype(np.float64), outcomes=True)
    rewards = rewards.astype(np.float32)
    n = config.actions
    keypoints, visible = view_keypoints(params, angles, cameras, config.resolution)
    door: dict[str, Any] = {
        "images": views.pop("rgb"),
        **views,  # depth and segmentation, where the store asks for them
        "image_angles": angles,
        "keypoints": keypoints,
        "keypoint_visible": visible,
        "actions": batch[:n],
        "rewards": rewards[:n],
        "outcomes": outcomes[:n],
        "optimal_action": batch[n],
        "optimal_reward": rewards[n],
        "params/json": json.dumps(params.to_dict()),
    }
    if not config.doors_only:
        door["kind"] = MECHANISMS.index(config.kind(index))
    for name in param_fields(config.mechanisms):
        value = getattr(params, name, None)
        if value is None:  # a field of another kind
            value = np.full(3, np.nan) if name.endswith("_color") else np.nan
        elif name == "hinge_side":
            value = float(value == "right")
        door[f"params/{name}"] = value
    if split == "test":
        door["candidates"] = batch[n + 1 :]
        door["candidate_rewards"] = rewards[n + 1 :]
        door["candidate_outcomes"] = outcomes[n + 1 :]
    return door


def render_door(
    config: GenerateConfig, split: str, index: int, renderer: DoorRenderer
) -> tuple[Mechanism, np.ndarray, list[Camera], dict[str, np.ndarray]]:
    """One item's parameters, its images' joint coordinates and cameras (:func:`door_views`),
    and its views rendered by ``renderer``: channel -> (m, ...) array, the channels of
    ``config.channels`` (``rgb`` the images), in its look, exactly as the store holds them."""
    streams = door_streams(config.seed, split, index)
    params, angles, cameras = _door_views(config, index, streams)
    look = _appearance(config, streams, params, cameras)
    views = renderer.render_view_channels(params, angles, cameras, look, config.channels)
    return params, angles, cameras, views


def _appearance(config: GenerateConfig, streams: dict[str, np.random.Generator], params, cameras):
    """The door's look: the fixed one, its own draw under ``appearance = "randomised"``, or one
    draw per image under ``varied``."""
    if config.appearance == "fixed":
        return None
    if config.appearance == "randomised":
        return random_appearance(streams["appearance"])
    return varied_appearance(streams["appearance"], params, cameras)


# Driver ----------------------------------------------------------------------------------------
def run_block(
    config: GenerateConfig, split: str, block: int
) -> tuple[str, int, dict[str, Any], str]:
    """``(split, block, arrays, digest)`` of one block: :func:`generate_block` over its door
    range and the arrays' digest, in the shape a driver hands to :func:`write_block` (what a
    pool or a cluster engine maps; the digest is computed where the block is)."""
    start, stop = config.block_range(split, block)
    arrays = generate_block(config, split, start, stop)
    return split, block, arrays, block_digest(arrays)


def _run_block(config: GenerateConfig, block: tuple[str, int]):
    return run_block(config, *block)


def _results(
    config, blocks, engine: engines.Engine
) -> Iterator[tuple[str, int, dict[str, Any], str]]:
    """Computed blocks as they finish, from ``engine``."""
    work = partial(_run_block, config)
    for _, result in engine.map_unordered(work, blocks, lambda b: f"{b[0]} block {b[1]}"):
        yield result


def resolve_workers(workers: int | str, n_blocks: int) -> int:
    """``auto``: the CPUs this process may use; never more than there are blocks to do."""
    if workers == "auto":
        try:
            workers = len(os.sched_getaffinity(0))
        except AttributeError:  # not on Linux
            workers = os.cpu_count() or 1
    return max(1, min(int(workers), n_blocks))


@dataclass(frozen=True)
class Summary:
    """What one run did."""

    doors: int
    blocks: int
    seconds: float
    images: int
    remaining_blocks: int
    repaired_blocks: int = 0
    """Damaged blocks that ``repair`` found (and, unless blocks remain, recomputed)."""

    def line(self, path: Path) -> str:
        """The one-line summary the CLI prints."""
        seconds = max(self.seconds, 1e-9)
        if self.remaining_blocks:
            state = f"{self.remaining_blocks} blocks left, complete with --resume"
        else:
            state = "complete"
        if self.repaired_blocks:
            state += f"; {self.repaired_blocks} damaged blocks found and regenerated"
        return (
            f"{path}: wrote {self.doors} doors ({self.blocks} blocks) in {self.seconds:.1f} s: "
            f"{self.doors / seconds:.1f} doors/s, {self.images / seconds:.0f} images/s; "
            f"store {state}"
        )


def generate(
    path: str | os.PathLike,
    config: GenerateConfig,
    workers: int | str = "auto",
    resume: bool = False,
    overwrite: bool = False,
    max_blocks: int | None = None,
    progress: bool = True,
    repair: bool = False,
    engine: str = "local",
    address: str | None = None,
) -> Summary:
    """Write (or complete) the store at ``path``; ``max_blocks`` stops after that many blocks.

    ``engine`` (``local`` or ``ray``, at the Ray cluster ``address`` if given) computes the
    blocks, ``workers`` of them at once at most on this machine; this process writes them.

    ``repair`` (with ``resume``) first verifies every complete block (:mod:`doors.data.integrity`)
    and unmarks the damaged ones, so they are computed again: generation being deterministic,
    the repaired store is bit-identical to one that was never damaged.
    """
    if repair and not resume:
        raise GenerateError("--repair needs --resume (it mends an existing store)")
    root = prepare_store(path, config, resume=resume, overwrite=overwrite)
    repaired = unmark_damaged(root, path, config, workers, progress) if repair else []
    blocks = pending_blocks(root, config)
    todo = blocks if max_blocks is None else blocks[:max_blocks]
    n_doors = sum(stop - start for start, stop in (config.block_range(*b) for b in todo))
    workers = resolve_workers(workers, max(len(todo), 1))
    began = time.perf_counter()
    done_doors = done_blocks = 0
    runner = engines.make_engine(engine, workers, address)
    with (
        runner,
        tqdm(total=n_doors, unit=" doors", disable=not progress, dynamic_ncols=True) as bar,
    ):
        for split, block, arrays, digest in _results(config, todo, runner):
            write_block(root, config, split, block, arrays, digest)
            size = len(arrays["images"])
            done_doors += size
            done_blocks += 1
            bar.update(size)
    return Summary(
        doors=done_doors,
        blocks=done_blocks,
        seconds=time.perf_counter() - began,
        images=done_doors * config.images,
        remaining_blocks=len(blocks) - done_blocks,
        repaired_blocks=len(repaired),
    )


def unmark_damaged(
    root: zarr.Group, path: str | os.PathLike, config: GenerateConfig, workers, progress: bool
) -> list[tuple[str, int]]:
    """Verify every complete block and clear the completion flag of each damaged one."""
    blocks = complete_blocks(root, SPLITS)
    checks = iter_checks(path, blocks, config.block_size, resolve_workers(workers, len(blocks)))
    damaged = [
        (check.split, check.block)
        for check in tqdm(
            checks,
            total=len(blocks),
            desc="verify",
            unit=" blocks",
            disable=not progress,
            dynamic_ncols=True,
        )
        if check.problem
    ]
    for split, block in damaged:
        root[f"{split}/{COMPLETE_ARRAY}"][block] = False
    return sorted(damaged)
