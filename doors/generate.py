"""The dataset generator: doors -> images, actions and rewards -> a zarr v3 store.

``python -m doors.generate --n 8000`` writes the paper's dataset (8000 training and 200 test
doors, 10 images and 10 actions each, 100 regret candidates per test door). The schema is in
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

import dataclasses
import json
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
import zarr
from tqdm import tqdm
from zarr.codecs import BloscCodec, BloscShuffle

import planning
from doors import __version__
from doors import engine as engines
from doors.cli import ArgumentParser
from doors.errors import DoorError
from doors.integrity import (
    DIGEST_ARRAY,
    block_digest,
    complete_blocks,
    has_digests,
    iter_checks,
)
from doors.params import PRESETS, DoorParams, get_preset
from doors.render import DoorRenderer, ViewDistribution, sample_views, shared_renderer

SCHEMA_VERSION = 1
SPLITS = ("train", "test")
SPLIT_IDS = {"train": 0, "test": 1}
"""The split's entry in each door's seed: ``SeedSequence([seed, SPLIT_IDS[split], index])``."""
PARAM_FIELDS = tuple(f.name for f in dataclasses.fields(DoorParams))
"""The ``{split}/params/<field>`` arrays: every parameter (``hinge_side`` 0 left, 1 right;
colours (N, 3) RGB)."""


class GenerateError(DoorError):
    """A bad generator configuration, or an output path that cannot be used as asked."""


class InvalidConfig(GenerateError, ValueError):
    """A configuration value is out of range; ``field`` names it."""

    def __init__(self, field: str, reason: str):
        self.field = field
        self.reason = reason
        super().__init__(f"{field}: {reason}")


# Configuration ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class GenerateConfig:
    """Everything that determines the store's content (stored as the root attribute ``config``).

    The number of workers is not part of it: it changes nothing in the arrays.
    """

    n: int = 8000
    """Training doors."""
    n_test: int = 200
    """Test doors."""
    images: int = 10
    """Images per door (m)."""
    actions: int = 10
    """Actions with rewards per door (n)."""
    candidates: int = 100
    """Random actions per test door on which regret is measured (C)."""
    resolution: int = 64
    """Image height and width [pixels]."""
    preset: str = "busybox"
    """Door distribution, one of ``doors.PRESETS``."""
    seed: int = 0
    """Root of every door's random stream."""
    block_size: int = 100
    """Doors per block: the unit of work, of writing, of resuming, and the chunk length."""
    views: ViewDistribution = field(default_factory=ViewDistribution)
    """The camera distribution (angles in radians, distances for ``busybox``)."""
    shading: str = "flat"
    """``flat`` (baked light) or ``lit`` (pyrender's lit shader), see doors.render."""

    def __post_init__(self) -> None:
        for name, low in (
            ("n", 1),
            ("n_test", 1),
            ("images", 1),
            ("actions", 1),
            ("candidates", 1),
            ("resolution", 8),
            ("block_size", 1),
            ("seed", 0),
        ):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
                raise InvalidConfig(name, f"must be an integer >= {low}, got {value!r}")
        if self.preset not in PRESETS:
            raise InvalidConfig(
                "preset", f"unknown preset {self.preset!r} (known: {', '.join(PRESETS)})"
            )
        if self.shading not in ("flat", "lit"):
            raise InvalidConfig("shading", f"must be 'flat' or 'lit', got {self.shading!r}")
        if isinstance(self.views, dict):  # from a stored config
            object.__setattr__(self, "views", ViewDistribution(**_tuples(self.views)))

    def n_doors(self, split: str) -> int:
        return self.n if split == "train" else self.n_test

    def n_blocks(self, split: str) -> int:
        return -(-self.n_doors(split) // self.block_size)

    def block_range(self, split: str, block: int) -> tuple[int, int]:
        """``(start, stop)`` door indices of a block."""
        start = block * self.block_size
        return start, min(start + self.block_size, self.n_doors(split))

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe (tuples as lists), as stored in the root attributes."""
        return json.loads(json.dumps(dataclasses.asdict(self)))

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> GenerateConfig:
        """Inverse of :meth:`to_dict`."""
        return cls(**_tuples(data))


def _tuples(data: dict[str, Any]) -> dict[str, Any]:
    return {k: tuple(v) if isinstance(v, list) else v for k, v in data.items()}


# The unit of work ------------------------------------------------------------------------------
def door_streams(seed: int, split: str, index: int) -> dict[str, np.random.Generator]:
    """The independent random streams of one door, derived from ``(seed, split, index)`` only.

    One stream per purpose, so that changing, say, the number of images leaves the door's
    parameters and actions unchanged.
    """
    root = np.random.SeedSequence([int(seed), SPLIT_IDS[split], int(index)])
    params, views, actions, candidates = root.spawn(4)
    return {
        "params": np.random.default_rng(params),
        "views": np.random.default_rng(views),
        "actions": np.random.default_rng(actions),
        "candidates": np.random.default_rng(candidates),
    }


def array_specs(config: GenerateConfig, split: str) -> dict[str, tuple[tuple[int, ...], Any]]:
    """Name -> (shape of one door's entry, dtype) of every per-door array of a split."""
    m, n, res = config.images, config.actions, config.resolution
    specs: dict[str, tuple[tuple[int, ...], Any]] = {
        "images": ((m, res, res, 3), np.uint8),
        "image_angles": ((m,), np.float32),
        "actions": ((n, 3), np.float32),
        "rewards": ((n,), np.float32),
        "optimal_action": ((3,), np.float32),
        "optimal_reward": ((), np.float32),
        "params/json": ((), str),
    }
    for name in PARAM_FIELDS:
        specs[f"params/{name}"] = ((3,) if name.endswith("_color") else (), np.float64)
    if split == "test":
        specs["candidates"] = ((config.candidates, 3), np.float32)
        specs["candidate_rewards"] = ((config.candidates,), np.float32)
    return specs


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
    space = planning.ActionSpace(config.preset)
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
    """One door's entries of every array of :func:`array_specs`."""
    streams = door_streams(config.seed, split, index)
    params = get_preset(config.preset).sample(streams["params"])
    angles, cameras = sample_views(
        streams["views"], params, config.images, config.preset, config.views
    )
    angles = angles.astype(np.float32)  # render at exactly the stored angles
    actions = space.sample(streams["actions"], config.actions)
    optimal = planning.optimal_action(params)
    batch = [actions, optimal[None]]
    if split == "test":
        candidates = space.sample(streams["candidates"], config.candidates)
        batch.append(candidates)
    # Rewards of actions stored as float32 are computed from the float32 values, so that a
    # stored action and its stored reward always agree.
    batch = np.concatenate(batch).astype(np.float32)
    rewards = planning.rewards(params, batch.astype(np.float64)).astype(np.float32)
    n = config.actions
    door: dict[str, Any] = {
        "images": renderer.render_views(params, angles, cameras),
        "image_angles": angles,
        "actions": batch[:n],
        "rewards": rewards[:n],
        "optimal_action": batch[n],
        "optimal_reward": rewards[n],
        "params/json": json.dumps(params.to_dict()),
    }
    for name in PARAM_FIELDS:
        value = getattr(params, name)
        door[f"params/{name}"] = float(value == "right") if name == "hinge_side" else value
    if split == "test":
        door["candidates"] = batch[n + 1 :]
        door["candidate_rewards"] = rewards[n + 1 :]
    return door


# The store -------------------------------------------------------------------------------------
def _compressors(dtype) -> tuple | str:
    if dtype is str:
        return "auto"  # zarr's vlen-utf8 + zstd
    if dtype is np.uint8:
        # Images are mostly flat colour: zstd alone packs a block of them ~25x; shuffling the
        # bits of uint8 pixels only breaks up the runs (measured: ~8x bit-shuffled).
        return (BloscCodec(cname="zstd", clevel=3, shuffle=BloscShuffle.noshuffle),)
    return (BloscCodec(cname="zstd", clevel=3, shuffle=BloscShuffle.shuffle),)


def is_door_store(path: str | os.PathLike) -> bool:
    """Whether ``path`` holds a zarr group written by this generator (any schema version)."""
    meta = Path(path) / "zarr.json"
    try:
        attrs = json.loads(meta.read_text(encoding="utf-8")).get("attributes", {})
    except (OSError, ValueError):
        return False
    return "schema_version" in attrs and "block_size" in attrs


def _create_store(path: Path, config: GenerateConfig) -> None:
    """Write the empty store (metadata, attributes, all-False completion flags) at ``path``."""
    root = zarr.open_group(str(path), mode="w", zarr_format=3)
    root.attrs.update(
        {
            "schema_version": SCHEMA_VERSION,
            "config": config.to_dict(),
            "seed": config.seed,
            "package_version": __version__,
            "block_size": config.block_size,
        }
    )
    for split in SPLITS:
        n = config.n_doors(split)
        for name, (shape, dtype) in array_specs(config, split).items():
            root.create_array(
                f"{split}/{name}",
                shape=(n, *shape),
                chunks=(config.block_size, *shape),
                dtype=dtype,
                compressors=_compressors(dtype),
            )
        # One chunk per flag (and per digest): marking a block rewrites only its own file.
        root.create_array(
            f"{split}/block_complete",
            shape=(config.n_blocks(split),),
            chunks=(1,),
            dtype=bool,
            fill_value=False,
        )
        root.create_array(
            f"{split}/{DIGEST_ARRAY}",
            shape=(config.n_blocks(split),),
            chunks=(1,),
            dtype=str,
            fill_value="",
        )


def open_store(path: str | os.PathLike, mode: str = "r") -> tuple[zarr.Group, GenerateConfig]:
    """Open an existing door store (``mode`` ``"r"`` or ``"r+"``) and read its configuration;
    :class:`GenerateError` if ``path`` is not a door store of this schema version."""
    path = Path(path)
    if not is_door_store(path):
        raise GenerateError(f"{path} is not a door store (write one with python -m doors.generate)")
    root = zarr.open_group(str(path), mode=mode)
    version = root.attrs.get("schema_version")
    if version != SCHEMA_VERSION:
        raise GenerateError(f"{path} has schema_version {version!r}, expected {SCHEMA_VERSION}")
    try:
        config = GenerateConfig.from_dict(dict(root.attrs["config"]))
    except (KeyError, TypeError, InvalidConfig) as error:
        raise GenerateError(f"{path} has no readable generator config ({error})") from error
    return root, config


def prepare_store(
    path: str | os.PathLike, config: GenerateConfig, resume: bool = False, overwrite: bool = False
) -> zarr.Group:
    """Open the store to write ``config`` into, creating (or replacing) it as the flags allow.

    - ``path`` missing (or an empty directory): a new store is created.
    - an existing store with ``resume``: reopened; its config must equal ``config``.
    - an existing store with ``overwrite``: replaced by a new one (only a door store is ever
      deleted, and only once the new one is ready).
    - anything else existing: :class:`GenerateError`, nothing is touched.
    """
    path = Path(path)
    exists = path.exists() and not (path.is_dir() and not any(path.iterdir()))
    if exists and resume and is_door_store(path):
        root, stored = open_store(path, mode="r+")
        if stored != config:
            diff = {
                k: (v, config.to_dict()[k])
                for k, v in stored.to_dict().items()
                if config.to_dict()[k] != v
            }
            changes = ", ".join(f"{k}: stored {a!r}, asked {b!r}" for k, (a, b) in diff.items())
            raise GenerateError(f"cannot resume {path}: its config differs ({changes})")
        for stale in path.rglob("*.partial"):  # left by a write that was killed midway
            stale.unlink(missing_ok=True)
        return root
    if exists and not overwrite:
        if resume:
            raise GenerateError(f"cannot resume {path}: it exists but is not a door store")
        raise GenerateError(
            f"{path} exists; pass --resume to complete it or --overwrite to replace it"
        )
    if exists and not is_door_store(path):
        raise GenerateError(f"refusing to overwrite {path}: it is not a door store")
    path.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.", suffix=".new"))
    try:
        _create_store(staging, config)
        if path.exists():
            shutil.rmtree(path) if path.is_dir() else path.unlink()
        os.replace(staging, path)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return zarr.open_group(str(path), mode="r+")


def pending_blocks(root: zarr.Group, config: GenerateConfig) -> list[tuple[str, int]]:
    """``(split, block)`` of every block not marked complete, training blocks first."""
    return [
        (split, int(block))
        for split in SPLITS
        for block in np.flatnonzero(~np.asarray(root[f"{split}/block_complete"][:]))
    ]


def write_block(
    root: zarr.Group,
    config: GenerateConfig,
    split: str,
    block: int,
    arrays: dict[str, Any],
    digest: str | None = None,
) -> None:
    """Write a block's arrays and its digest (computed here if not given; a store from before
    digests gets none), then (only then) mark it complete."""
    start, stop = config.block_range(split, block)
    for name, value in arrays.items():
        root[f"{split}/{name}"][start:stop] = value
    if has_digests(root, split):
        root[f"{split}/{DIGEST_ARRAY}"][block] = digest or block_digest(arrays)
    root[f"{split}/block_complete"][block] = True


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

    ``repair`` (with ``resume``) first verifies every complete block (:mod:`doors.integrity`)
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
        root[f"{split}/block_complete"][block] = False
    return sorted(damaged)


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="python -m doors.generate",
        description="Generate the door dataset (images, actions, rewards) as a zarr v3 store. "
        "Schema: docs/conventions.md; distribution, resuming, clusters: docs/dataset.md.",
    )
    defaults = GenerateConfig()
    parser.add_argument("--n", type=int, default=defaults.n, help="training doors")
    parser.add_argument("--n-test", type=int, default=defaults.n_test, help="test doors")
    parser.add_argument("--out", default="data/doors", help="the store's directory")
    parser.add_argument("--images", type=int, default=defaults.images, help="images per door")
    parser.add_argument(
        "--actions", type=int, default=defaults.actions, help="actions (with rewards) per door"
    )
    parser.add_argument(
        "--candidates",
        type=int,
        default=defaults.candidates,
        help="regret candidates per test door",
    )
    parser.add_argument(
        "--resolution",
        type=int,
        default=defaults.resolution,
        help="image height and width [pixels]",
    )
    parser.add_argument("--preset", default=defaults.preset, help=f"one of {', '.join(PRESETS)}")
    parser.add_argument("--seed", type=int, default=defaults.seed, help="dataset seed (>= 0)")
    parser.add_argument(
        "--block-size",
        type=int,
        default=defaults.block_size,
        help="doors per block (unit of work, chunk length)",
    )
    parser.add_argument(
        "--shading",
        choices=("flat", "lit"),
        default=defaults.shading,
        help="flat shading with baked light, or pyrender's lit shader (slower)",
    )
    parser.add_argument(
        "--workers", default="auto", help="worker processes, or 'auto' for one per available CPU"
    )
    parser.add_argument(
        "--max-blocks",
        type=int,
        default=None,
        help="stop after writing this many blocks (complete later with --resume)",
    )
    engines.add_arguments(parser, "--workers")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument(
        "--resume",
        action="store_true",
        help="complete an interrupted store (or create it if missing)",
    )
    mode.add_argument("--overwrite", action="store_true", help="replace an existing store")
    parser.add_argument(
        "--repair",
        action="store_true",
        help="with --resume: verify every block (doors.inspect --verify) and regenerate the "
        "damaged ones, bit for bit; the configuration is the store's own",
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.workers != "auto":
        try:
            args.workers = int(args.workers)
        except ValueError:
            parser.fail(f"--workers must be a positive integer or 'auto', got {args.workers!r}")
        if args.workers < 1:
            parser.fail(f"--workers must be at least 1, got {args.workers}")
    if args.max_blocks is not None and args.max_blocks < 1:
        parser.fail(f"--max-blocks must be at least 1, got {args.max_blocks}")
    engines.check_arguments(parser, args)
    try:
        config = GenerateConfig(
            n=args.n,
            n_test=args.n_test,
            images=args.images,
            actions=args.actions,
            candidates=args.candidates,
            resolution=args.resolution,
            preset=args.preset,
            seed=args.seed,
            block_size=args.block_size,
            shading=args.shading,
        )
    except InvalidConfig as error:
        parser.fail(f"--{error.field.replace('_', '-')}: {error.reason}")
    path = Path(args.out)
    if args.repair and not args.resume:
        parser.fail("--repair needs --resume (it mends an existing store)")
    try:
        if args.repair:  # mend the store as it was generated, whatever the other flags say
            config = open_store(path)[1]
        summary = generate(
            path,
            config,
            workers=args.workers,
            resume=args.resume,
            overwrite=args.overwrite,
            max_blocks=args.max_blocks,
            progress=not args.no_progress,
            repair=args.repair,
            engine=args.engine,
            address=args.ray_address,
        )
    except (DoorError, OSError) as error:
        parser.fail(str(error))
    except KeyboardInterrupt:
        sys.stderr.write(f"interrupted; complete {path} with --resume\n")
        return 130
    print(summary.line(path))
    return 0


if __name__ == "__main__":
    sys.exit(main())
