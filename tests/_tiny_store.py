"""A synthetic door store, written by the generator's own writer (doors.data.store), for tests.

The doors are not rendered: each image is a flat drawing whose layout encodes the hinge side
(a dark band on the hinge edge) and the handle offset (a bright square's distance from that
band), with per-image nuisance (the door's opening angle narrows the leaf, random brightness).
Rewards are a smooth function of the action and the door (the handle's arc length when the
action's centre direction and radius match the hinge, decaying with the mismatch), so a model
can learn them from the images and from context pairs.

Run as a script to write a store of any size (used for benchmarks before the real generator)::

    python tests/_tiny_store.py /tmp/synthetic --n-train 8000 --n-test 200 --resolution 64
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from doors import DoorParams
from doors.data.integrity import block_digest
from doors.data.store import (
    PARAM_FIELDS,
    SPLITS,
    GenerateConfig,
    array_specs,
    prepare_store,
    write_block,
)
from planning import ActionSpace

PRESET = "busybox"


def door_rewards(params: dict, actions: np.ndarray) -> np.ndarray:
    """Synthetic reward [m] of raw actions (..., 3) on one door."""
    best_psi = np.pi if params["hinge_side"] == 0 else 0.0
    dpsi = np.angle(np.exp(1j * (actions[..., 0] - best_psi)))
    align = np.exp(-0.5 * (dpsi / 1.0) ** 2) * np.exp(
        -0.5 * ((actions[..., 1] - params["handle_offset"]) / 0.08) ** 2
    )
    travel = np.minimum(actions[..., 2], params["opening_limit"])
    return (params["handle_offset"] * travel * align).astype(np.float32)


def door_images(params: dict, angles: np.ndarray, resolution: int, rng) -> np.ndarray:
    """uint8 images (m, H, W, 3) of one synthetic door at the given opening angles [rad]."""
    images = np.empty((len(angles), resolution, resolution, 3), dtype=np.uint8)
    cols = np.arange(resolution) / resolution
    for k, angle in enumerate(angles):
        width = 0.8 * np.cos(0.8 * angle)  # the leaf narrows as it opens
        left = 0.1 if params["hinge_side"] == 0 else 0.9 - width
        img = np.full((resolution, resolution, 3), 0.85)
        img[:, (cols >= left) & (cols < left + width)] = params["color"]
        hinge_col = left if params["hinge_side"] == 0 else left + width - 0.08
        img[:, (cols >= hinge_col) & (cols < hinge_col + 0.08)] = 0.1
        frac = (params["handle_offset"] - 0.05) / 0.1  # in [0, 1]
        reach = (0.2 + 0.6 * frac) * width
        hx = left + reach if params["hinge_side"] == 0 else left + width - reach
        rows = np.arange(resolution) / resolution
        img[np.ix_((rows > 0.45) & (rows < 0.6), (cols > hx - 0.06) & (cols < hx + 0.06))] = (
            1.0,
            1.0,
            0.2,
        )
        img = img * rng.uniform(0.8, 1.1)
        images[k] = np.clip(img * 255, 0, 255).astype(np.uint8)
    return images


def _split_arrays(n: int, m: int, n_actions: int, resolution: int, seed: int, split: str):
    space = ActionSpace(preset=PRESET)
    rng = np.random.default_rng([seed, SPLITS.index(split)])
    out = {
        "images": np.empty((n, m, resolution, resolution, 3), np.uint8),
        "image_angles": np.empty((n, m), np.float32),
        "actions": np.empty((n, n_actions, 3), np.float32),
        "rewards": np.empty((n, n_actions), np.float32),
        "optimal_action": np.empty((n, 3), np.float32),
        "optimal_reward": np.empty(n, np.float32),
        "params": [],
    }
    if split == "test":
        out["candidates"] = np.empty((n, 8, 3), np.float32)
        out["candidate_rewards"] = np.empty((n, 8), np.float32)
    for i in range(n):
        params = {
            "hinge_side": int(rng.integers(2)),
            "handle_offset": float(rng.uniform(0.05, 0.15)),
            "opening_limit": float(rng.uniform(0.6, np.pi / 2)),
            "color": rng.uniform(0.3, 0.7, size=3).tolist(),
        }
        angles = rng.uniform(0, params["opening_limit"], size=m)
        out["images"][i] = door_images(params, angles, resolution, rng)
        out["image_angles"][i] = angles
        out["actions"][i] = space.sample(rng, n_actions)
        out["rewards"][i] = door_rewards(params, out["actions"][i])
        best = np.array(
            [np.pi * (params["hinge_side"] == 0), params["handle_offset"], params["opening_limit"]]
        )
        out["optimal_action"][i] = best
        out["optimal_reward"][i] = door_rewards(params, best)
        out["params"].append(params)
        if split == "test":
            out["candidates"][i] = space.sample(rng, 8)
            out["candidate_rewards"][i] = door_rewards(params, out["candidates"][i])
    return out


def write_splits(path: str | Path, config: GenerateConfig, splits: dict[str, dict]) -> Path:
    """Write whole splits (name -> array over the split's doors) into a new store at ``path``
    through the generator's own writer (``doors.data.store``), block by block, and return the path.

    Arrays the test does not care about are filled in: ``params/<field>`` with the field of one
    real sampled ``doors.DoorParams`` for every door (constant columns, which the models'
    standardisers map to 0), the others with zeros. A name
    the store's schema does not have is refused, so fixtures cannot drift from the format.
    """
    root = prepare_store(path, config, overwrite=True)
    for split, given in splits.items():
        specs = array_specs(config, split)
        unknown = set(given) - set(specs)
        if unknown:
            raise KeyError(f"{split}: not in the store's schema: {sorted(unknown)}")
        arrays = {**_filler(config, split, specs), **given}
        for block in range(config.n_blocks(split)):
            start, stop = config.block_range(split, block)
            rows = {name: value[start:stop] for name, value in arrays.items()}
            write_block(root, config, split, block, rows, block_digest(rows))
    return Path(path)


def _filler(config: GenerateConfig, split: str, specs: dict) -> dict[str, np.ndarray]:
    n = config.n_doors(split)
    door = DoorParams.sample(np.random.default_rng(config.seed), preset=config.preset)
    out = {}
    for name, (shape, dtype) in specs.items():
        field = name.removeprefix("params/")
        if name.startswith("params/") and field in PARAM_FIELDS:
            value = getattr(door, field)
            value = float(value == "right") if field == "hinge_side" else value
            out[name] = np.broadcast_to(np.asarray(value, dtype=dtype), (n, *shape)).copy()
        elif dtype is str:
            out[name] = np.array(["{}"] * n, dtype=object)
        else:
            out[name] = np.zeros((n, *shape), dtype=dtype)
    return out


def write_store(
    path: str | Path,
    n_train: int = 24,
    n_test: int = 6,
    images: int = 4,
    actions: int = 6,
    resolution: int = 16,
    block_size: int = 8,
    seed: int = 0,
) -> Path:
    """Write a synthetic store to ``path`` (overwriting it) and return the path."""
    config = GenerateConfig(
        n=n_train,
        n_test=n_test,
        images=images,
        actions=actions,
        candidates=8,
        resolution=resolution,
        preset=PRESET,
        seed=seed,
        block_size=block_size,
    )
    splits = {}
    for split, n in (("train", n_train), ("test", n_test)):
        arrays = _split_arrays(n, images, actions, resolution, seed, split)
        params = arrays.pop("params")
        arrays["params/json"] = np.array([json.dumps(p) for p in params], dtype=object)
        for field in ("hinge_side", "handle_offset", "opening_limit"):
            arrays[f"params/{field}"] = np.array([p[field] for p in params], dtype=np.float64)
        splits[split] = arrays
    return write_splits(path, config, splits)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out")
    parser.add_argument("--n-train", type=int, default=8000)
    parser.add_argument("--n-test", type=int, default=200)
    parser.add_argument("--images", type=int, default=10)
    parser.add_argument("--actions", type=int, default=10)
    parser.add_argument("--resolution", type=int, default=64)
    parser.add_argument("--block-size", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    a = parser.parse_args()
    write_store(a.out, a.n_train, a.n_test, a.images, a.actions, a.resolution, a.block_size, a.seed)


if __name__ == "__main__":
    main()
