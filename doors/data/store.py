"""The door store's format, in one place: its schema, its configuration, how it is created,
opened, written block by block and read for evaluation.

A store is a zarr v3 group (schema in docs/conventions.md, resuming and integrity in
docs/dataset.md). Its root attributes hold ``schema_version`` (:data:`SCHEMA_VERSION`), the
generator's :class:`GenerateConfig` as ``config``, ``seed``, ``package_version`` and
``block_size``. Each split (:data:`SPLITS`) holds the per-door arrays of :func:`array_specs`,
chunked by blocks of doors, a completion flag per block (:data:`COMPLETE_ARRAY`) and a digest per
block (:data:`DIGEST_ARRAY`, :mod:`doors.data.integrity`).

The generator (:mod:`doors.data.generation`) writes through :func:`prepare_store` and
:func:`write_block`; every reader (:mod:`doors.data.dataset`, :mod:`doors.data.inspection`,
:mod:`doors.data.sheet`, ``learning.evaluate``, ``learning.adapt``) opens a store with
:func:`open_store` or :func:`open_test_split`, which check the schema version and raise one
:class:`doors.errors.DatasetError`. Nothing here renders: readers load no OpenGL.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import zarr
from zarr.codecs import BloscCodec, BloscShuffle

from doors import __version__
from doors.data.cameras import ViewDistribution
from doors.data.channels import CHANNELS
from doors.data.keypoints import KEYPOINTS
from doors.errors import DatasetError, GenerateError, InvalidConfig, UnknownMechanism, UnknownPreset
from doors.mechanism import MECHANISM_CLASSES, MECHANISMS
from doors.params import PRESETS, DoorParams
from doors.slider import SLIDER_PRESETS
from planning.actions import ActionSpace, primitives_for

if TYPE_CHECKING:
    from zarr.core.array import CompressorsLike

SCHEMA_VERSION = 4
"""2 added ``outcomes`` and ``test/candidate_outcomes``; 3 added the renderer's keypoint labels
``keypoints`` and ``keypoint_visible`` (:mod:`doors.data.keypoints`); 4 added sliders: the
``kind`` of each item, the parameters of every kind, and actions of both primitives. A store of
doors alone is written as version 3, which its arrays are to the byte (:data:`DOORS_ONLY_VERSION`),
so that it stays what readers of version 3 read. Older stores must be regenerated
(``python -m doors.generate ... --overwrite``)."""
DOORS_ONLY_VERSION = 3
"""The schema version of a store of doors alone."""
READ_VERSIONS = (DOORS_ONLY_VERSION, SCHEMA_VERSION)
"""The versions :func:`open_store` reads."""
SPLITS = ("train", "test")
PARAM_FIELDS = tuple(f.name for f in dataclasses.fields(DoorParams))
"""The ``{split}/params/<field>`` arrays of a store of doors: every parameter (``hinge_side`` 0
left, 1 right; colours (N, 3) RGB). A store with sliders has :func:`param_fields`."""
TEST_ARRAYS = (
    "images",
    "actions",
    "rewards",
    "candidates",
    "candidate_rewards",
    "optimal_reward",
    "params/json",
)
"""The arrays of the ``test`` split that evaluation and adaptation read."""
COMPLETE_ARRAY = "block_complete"
"""The per-split array of completion flags: one bool per block, set once the block is written."""
DIGEST_ARRAY = "block_digest"
"""The per-split array of block digests (one string per block, :mod:`doors.data.integrity`)."""


# Configuration ---------------------------------------------------------------------------------


SHADINGS = ("flat", "lit")
APPEARANCES = ("fixed", "randomised", "varied")
"""The looks of a store's images (doors.data.looks)."""
LOOK_FIELDS = ("shading", "appearance", "channels")
"""The GenerateConfig fields that change what a store shows of its views, not its doors
(``GenerateConfig.same_doors``)."""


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
    """Door distribution, a name in ``doors.PRESETS``."""
    seed: int = 0
    """Root of every door's random stream (>= 0)."""
    block_size: int = 100
    """Doors per block: the unit of work, of writing, of resuming, and the chunk length."""
    views: ViewDistribution = field(default_factory=ViewDistribution)
    """The camera distribution (angles in radians, distances for ``busybox``)."""
    shading: str = "flat"
    """``flat`` (baked light) or ``lit`` (pyrender's lit shader), see doors.data.render."""
    appearance: str = "fixed"
    """``fixed``: every door in the same light, colours and background (the paper's dataset);
    ``randomised``: each door's own, drawn by ``doors.data.looks.random_appearance`` from the
    door's stream; ``varied``: each image's own, drawn by ``doors.data.looks.varied_appearance``
    (textures, lights, shaders, backgrounds from black to white, distractors, sensor effects),
    through a camera whose intrinsics are slightly off (``doors.data.looks.jitter_camera``; the
    keypoint labels follow it). Domain randomisation: docs/dataset.md."""
    channels: tuple[str, ...] = ("rgb",)
    """What the store holds of each view (``doors.data.channels.CHANNELS``): ``rgb`` (the
    ``images``, always), and on request ``depth`` [m] and ``segmentation`` (arrays of those
    names). A store of images only does not record the field, so its attributes are those of a
    store written before it existed."""
    mechanisms: tuple[str, ...] = ("door",)
    """The kinds of its items (``doors.MECHANISMS``): item ``i`` is of kind
    ``mechanisms[i % len(mechanisms)]``, so a store of doors and sliders holds half of each. A
    store of doors alone does not record the field (as ``channels``)."""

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
            raise UnknownPreset(self.preset, tuple(PRESETS))
        if self.shading not in SHADINGS:
            raise InvalidConfig("shading", f"must be 'flat' or 'lit', got {self.shading!r}")
        if self.appearance not in APPEARANCES:
            raise InvalidConfig(
                "appearance", f"must be one of {', '.join(APPEARANCES)}, got {self.appearance!r}"
            )
        channels = tuple(self.channels)
        unknown = [c for c in channels if c not in CHANNELS]
        if unknown or "rgb" not in channels or len(set(channels)) != len(channels):
            raise InvalidConfig(
                "channels",
                f"must be rgb and any of {', '.join(CHANNELS[1:])}, each once; got {channels!r}",
            )
        # one spelling per set of channels: rgb first, then the others in CHANNELS' order
        object.__setattr__(self, "channels", tuple(c for c in CHANNELS if c in channels))
        mechanisms = tuple(self.mechanisms)
        for kind in mechanisms:
            if kind not in MECHANISMS:
                raise UnknownMechanism(kind, MECHANISMS)
        if not mechanisms or len(set(mechanisms)) != len(mechanisms):
            raise InvalidConfig("mechanisms", f"must name each kind once, got {mechanisms!r}")
        if "slider" in mechanisms and self.preset not in SLIDER_PRESETS:
            raise InvalidConfig(
                "mechanisms", f"preset {self.preset!r} has no slider (sliders: "
                f"{', '.join(SLIDER_PRESETS)})",
            )  # fmt: skip
        object.__setattr__(self, "mechanisms", tuple(k for k in MECHANISMS if k in mechanisms))
        if isinstance(self.views, dict):  # from a stored config
            object.__setattr__(self, "views", ViewDistribution(**_tuples(self.views)))

    def n_doors(self, split: str) -> int:
        return self.n if split == "train" else self.n_test

    @property
    def doors_only(self) -> bool:
        """Whether every item is a door (the paper's store, schema version 3)."""
        return self.mechanisms == ("door",)

    def kind(self, index: int) -> str:
        """The mechanism kind of item ``index`` (of either split)."""
        return self.mechanisms[index % len(self.mechanisms)]

    def action_space(self) -> ActionSpace:
        """The space the store's actions are drawn from: each kind's own primitive (arcs alone,
        three columns, for doors; with sliders, lines too and the ``primitive`` column)."""
        return ActionSpace(self.preset, primitives=primitives_for(self.mechanisms))

    def same_doors(self, other: GenerateConfig) -> bool:
        """Whether a store of ``other`` holds this one's doors, hinge angles, camera poses, actions
        and rewards: every field equal but the look's (:data:`LOOK_FIELDS`)."""
        mine, theirs = dataclasses.asdict(self), dataclasses.asdict(other)
        return all(mine[k] == theirs[k] for k in mine if k not in LOOK_FIELDS)

    def n_blocks(self, split: str) -> int:
        return -(-self.n_doors(split) // self.block_size)

    def block_range(self, split: str, block: int) -> tuple[int, int]:
        """``(start, stop)`` door indices of a block."""
        start = block * self.block_size
        return start, min(start + self.block_size, self.n_doors(split))

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe (tuples as lists), as stored in the root attributes (without ``channels``
        when it is images only: see that field)."""
        data = json.loads(json.dumps(dataclasses.asdict(self)))
        if self.channels == ("rgb",):
            del data["channels"]
        if self.doors_only:
            del data["mechanisms"]
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> GenerateConfig:
        """Inverse of :meth:`to_dict`."""
        return cls(**_tuples(data))


def _tuples(data: dict[str, Any]) -> dict[str, Any]:
    return {k: tuple(v) if isinstance(v, list) else v for k, v in data.items()}


# Arrays ----------------------------------------------------------------------------------------
KIND = "kind"
"""A store with sliders: the per-item array of its mechanism kind (0 door, 1 slider), which
readers of the parameters take as one more parameter beside the ``params/<field>`` columns."""


def param_array(name: str) -> str:
    """The array of a split that holds the parameter ``name``: :data:`KIND`, or
    ``params/<name>``."""
    return KIND if name == KIND else f"params/{name}"


def param_fields(mechanisms: tuple[str, ...]) -> tuple[str, ...]:
    """The ``params/<field>`` columns of a store of these kinds: every kind's fields, in the
    order of :data:`doors.MECHANISMS` and of each record (a door's alone: :data:`PARAM_FIELDS`).
    An item's entry of a field its kind lacks is NaN."""
    names: list[str] = []
    for kind in mechanisms:
        names += [
            f.name for f in dataclasses.fields(MECHANISM_CLASSES[kind]) if f.name not in names
        ]
    return tuple(names)


def array_specs(config: GenerateConfig, split: str) -> dict[str, tuple[tuple[int, ...], Any]]:
    """Name -> (shape of one item's entry, dtype) of every per-item array of a split."""
    m, n, res = config.images, config.actions, config.resolution
    width = config.action_space().width
    specs: dict[str, tuple[tuple[int, ...], Any]] = {
        "images": ((m, res, res, 3), np.uint8),
        "image_angles": ((m,), np.float32),
        "keypoints": ((m, len(KEYPOINTS), 2), np.float32),
        "keypoint_visible": ((m, len(KEYPOINTS)), np.bool_),
        "actions": ((n, width), np.float32),
        "rewards": ((n,), np.float32),
        "outcomes": ((n,), np.int8),
        "optimal_action": ((width,), np.float32),
        "optimal_reward": ((), np.float32),
        "params/json": ((), str),
    }
    if "depth" in config.channels:
        specs["depth"] = ((m, res, res), np.float32)
    if "segmentation" in config.channels:
        specs["segmentation"] = ((m, res, res), np.uint8)
    if not config.doors_only:
        specs[KIND] = ((), np.int8)
    for name in param_fields(config.mechanisms):
        specs[f"params/{name}"] = ((3,) if name.endswith("_color") else (), np.float64)
    if split == "test":
        specs["candidates"] = ((config.candidates, width), np.float32)
        specs["candidate_rewards"] = ((config.candidates,), np.float32)
        specs["candidate_outcomes"] = ((config.candidates,), np.int8)
    return specs


# The store -------------------------------------------------------------------------------------
def _compressors(dtype: Any) -> CompressorsLike:
    if dtype is str:
        return "auto"  # zarr's vlen-utf8 + zstd
    if dtype is np.uint8:
        # Images are mostly flat colour, which zstd packs in long runs; shuffling the bits of
        # uint8 pixels only breaks the runs up.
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
            "schema_version": DOORS_ONLY_VERSION if config.doors_only else SCHEMA_VERSION,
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
            f"{split}/{COMPLETE_ARRAY}",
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


def open_store(path: str | os.PathLike, mode: Literal["r", "r+"] = "r") -> zarr.Group:
    """Open an existing door store (``mode`` ``"r"`` or ``"r+"``) of this schema version, or
    raise :class:`DatasetError` saying what is wrong."""
    path = Path(path)
    if not path.is_dir():
        missing = "" if path.exists() else " (it does not exist)"
        raise DatasetError(
            f"{path} is not a directory{missing}; generate a store with python -m doors.generate"
        )
    if not is_door_store(path):
        raise DatasetError(
            f"{path} is not a door store (no zarr group written by python -m doors.generate)"
        )
    try:
        root = zarr.open_group(str(path), mode=mode)
    except (FileNotFoundError, ValueError, TypeError, zarr.errors.BaseZarrError) as err:
        raise DatasetError(f"{path} is not a zarr door store ({err})") from err
    version = root.attrs.get("schema_version")
    if version not in READ_VERSIONS:
        older = isinstance(version, int) and version < SCHEMA_VERSION
        remedy = (
            f"regenerate it: python -m doors.generate --out {path} --overwrite ..."
            if older
            else "read it with the newer ssnp-doors that wrote it"
        )
        raise DatasetError(
            f"{path} has schema_version {version!r}, this ssnp-doors reads "
            f"{' and '.join(map(str, READ_VERSIONS))} "
            f"({'an older' if older else 'a newer'} store format); {remedy}"
        )
    return root


def read_config(root: zarr.Group) -> GenerateConfig:
    """The configuration a store was generated with (its root attribute ``config``)."""
    try:
        # any JSON as stored: dict() raises the TypeError of one that is not a mapping
        stored: Any = root.attrs["config"]
        return GenerateConfig.from_dict(dict(stored))
    except (KeyError, TypeError, InvalidConfig, UnknownPreset) as error:
        raise DatasetError(f"{root.store} has no readable generator config ({error})") from error


def open_test_split(path: str | os.PathLike) -> zarr.Group:
    """The ``test`` group of a door store, checked for the arrays evaluation and adaptation
    read (:data:`TEST_ARRAYS`)."""
    root = open_store(path)
    missing = [name for name in TEST_ARRAYS if f"test/{name}" not in root]
    if missing:
        raise DatasetError(f"dataset {path} lacks test arrays {', '.join(missing)}")
    return store_group(root, "test")


def store_array(group: zarr.Group, name: str) -> zarr.Array:
    """The array ``name`` of a store's group (a split): a :class:`~doors.errors.DatasetError`
    if it is a group, not an array."""
    array = group[name]
    if not isinstance(array, zarr.Array):
        raise DatasetError(f"{name} in the store is a group, not an array")
    return array


def store_group(group: zarr.Group, name: str) -> zarr.Group:
    """The group ``name`` of a store's group (a split of the root, ``params`` of a split): a
    :class:`~doors.errors.DatasetError` if it is an array, not a group."""
    found = group[name]
    if not isinstance(found, zarr.Group):
        raise DatasetError(f"{name} in the store is an array, not a group")
    return found


def store_rows(group: zarr.Group, name: str, start: int = 0, stop: int | None = None) -> np.ndarray:
    """Rows ``start .. stop-1`` (all of them by default) of the array ``name`` of a store's
    group, as numpy: a :class:`~doors.errors.DatasetError` if it is a group, not an array."""
    return np.asarray(store_array(group, name)[start:stop])


def array_shape(group: zarr.Group, name: str) -> tuple[int, ...]:
    """The shape of the array ``name`` of a store's group (a split): a
    :class:`~doors.errors.DatasetError` if it is a group, not an array."""
    return store_array(group, name).shape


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
        root = open_store(path, mode="r+")
        stored = read_config(root)
        if stored != config:
            mine, asked = dataclasses.asdict(stored), dataclasses.asdict(config)
            diff = {k: (v, asked[k]) for k, v in mine.items() if asked[k] != v}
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
        for block in np.flatnonzero(~np.asarray(store_array(root, f"{split}/{COMPLETE_ARRAY}")[:]))
    ]


def write_block(
    root: zarr.Group,
    config: GenerateConfig,
    split: str,
    block: int,
    arrays: dict[str, Any],
    digest: str,
) -> None:
    """Write a block's arrays and their ``digest`` (:func:`doors.data.integrity.block_digest`),
    then (only then) mark the block complete."""
    start, stop = config.block_range(split, block)
    for name, value in arrays.items():
        store_array(root, f"{split}/{name}")[start:stop] = value
    store_array(root, f"{split}/{DIGEST_ARRAY}")[block] = digest
    store_array(root, f"{split}/{COMPLETE_ARRAY}")[block] = True
