"""What a door store holds, and whether it is whole (the report of ``python -m doors.inspect``).

:func:`inspect_store` gives the counts and shapes of each split, reward statistics (mean,
fraction of zero rewards, the distribution of the optimal action's reward and of the best of the
actions stored), the range of every door parameter, and an integrity check that names every
missing array and every incomplete block; with ``verify`` it also decodes every chunk and
recomputes every block's digest (:mod:`doors.data.integrity`), naming each damaged block.
Statistics cover the complete blocks only; without ``verify`` images are not decoded.
:func:`format_report` is the report as text.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from doors.cli import needs_extra
from doors.errors import DamagedStore
from doors.mechanism import MECHANISM_CLASSES, MECHANISMS
from planning.contact import OUTCOMES

with needs_extra(__name__, "data"):  # without it, MissingExtra names the data extra
    import zarr
    from tqdm import tqdm

    from doors.data.integrity import (
        complete_blocks,
        iter_checks,
        read_rows,
        summarise_checks,
    )
    from doors.data.store import (
        COMPLETE_ARRAY,
        PARAM_FIELDS,
        SPLITS,
        GenerateConfig,
        array_shape,
        array_specs,
        open_store,
        read_config,
        store_array,
    )

QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
ZERO_REWARD = 1e-6
"""Rewards at or below this [m] count as zero (the door did not move)."""


def _stats(values: np.ndarray) -> dict[str, Any]:
    values = np.asarray(values, dtype=np.float64).ravel()
    if values.size == 0:
        return {"count": 0}
    return {
        "count": int(values.size),
        "mean": float(values.mean()),
        "std": float(values.std()),
        "min": float(values.min()),
        "max": float(values.max()),
        "quantiles": {
            str(q): float(v) for q, v in zip(QUANTILES, np.quantile(values, QUANTILES), strict=True)
        },
    }


def outcome_shares(codes: np.ndarray) -> dict[str, float]:
    """The share of the actions that ended in each outcome (``planning.contact.OUTCOMES``)."""
    counts = np.bincount(np.asarray(codes, dtype=np.int64).ravel(), minlength=len(OUTCOMES))
    total = max(int(counts.sum()), 1)
    return {name: float(counts[code]) / total for code, name in enumerate(OUTCOMES)}


def _reward_stats(rewards: np.ndarray) -> dict[str, Any]:
    stats = _stats(rewards)
    if rewards.size:
        stats["zero_fraction"] = float((rewards <= ZERO_REWARD).mean())
    return stats


Reader = Callable[[str], np.ndarray | None]
"""``read(name)``: the complete doors' rows of a split's array ``name``, or None where it is
missing, of the wrong shape or cannot be decoded."""


def _split_report(
    root: zarr.Group, config: GenerateConfig, split: str, path: Path
) -> dict[str, Any]:
    n = config.n_doors(split)
    block_size = config.block_size
    expected = {name: (n, *shape) for name, (shape, _) in array_specs(config, split).items()}
    expected[COMPLETE_ARRAY] = (config.n_blocks(split),)
    missing = [name for name in expected if f"{split}/{name}" not in root]
    shapes = {
        name: array_shape(root, f"{split}/{name}") for name in expected if name not in missing
    }
    wrong_shape = {
        name: list(shape) for name, shape in shapes.items() if tuple(shape) != expected[name]
    }
    report: dict[str, Any] = {
        "doors": n,
        "images_per_door": config.images,
        "actions_per_door": config.actions,
        "resolution": config.resolution,
        "shapes": {name: list(shape) for name, shape in expected.items()},
        "missing_arrays": missing,
        "wrong_shapes": wrong_shape,
    }
    if COMPLETE_ARRAY in missing or COMPLETE_ARRAY in wrong_shape:
        report["incomplete_blocks"] = list(range(config.n_blocks(split)))
        return report
    complete = np.asarray(store_array(root, f"{split}/{COMPLETE_ARRAY}")[:], dtype=bool)
    report["incomplete_blocks"] = np.flatnonzero(~complete).tolist()
    rows = np.zeros(n, dtype=bool)
    for block in np.flatnonzero(complete):
        start, stop = config.block_range(split, int(block))
        rows[start:stop] = True
    report["complete_doors"] = int(rows.sum())

    report["unreadable"] = []

    def read(name: str) -> np.ndarray | None:
        if name in missing or name in wrong_shape:
            return None
        try:
            values = read_rows(
                store_array(root, f"{split}/{name}"), slice(None), path, split, block_size
            )
        except DamagedStore as error:
            report["unreadable"].append(f"{name}: block {error.block} cannot be decoded")
            return None
        return values[rows]

    if config.doors_only:
        report.update(_action_stats(read, split))
        report["params"] = _param_ranges(read, PARAM_FIELDS)
        return report
    # A store of several kinds: the statistics pooled, then of each kind's items alone.
    report.update(_action_stats(read, split))
    codes = read("kind")
    report["kinds"] = {}
    for kind in config.mechanisms:
        code = MECHANISMS.index(kind)
        mine = None if codes is None else codes == code

        def read_kind(name: str, mine=mine) -> np.ndarray | None:
            values = read(name)
            return None if values is None or mine is None else values[mine]

        fields = tuple(f.name for f in dataclasses.fields(MECHANISM_CLASSES[kind]))
        report["kinds"][kind] = {
            "items": None if mine is None else int(mine.sum()),
            **_action_stats(read_kind, split),
            "params": _param_ranges(read_kind, fields),
        }
    return report


def _action_stats(read: Reader, split: str) -> dict[str, Any]:
    """The statistics of a split's rewards, optimal actions and outcomes (and, for ``test``, its
    candidates'), each where its array can be read."""
    stats: dict[str, Any] = {}
    rewards = read("rewards")
    if rewards is not None:
        stats["rewards"] = _reward_stats(rewards)
    optimal = read("optimal_reward")
    if optimal is not None:
        stats["optimal_reward"] = _stats(optimal)
        if rewards is not None and rewards.size:
            # How close the best of a door's stored actions comes to its optimum.
            stats["best_action_over_optimal"] = _stats(
                rewards.max(axis=1) / np.maximum(optimal, ZERO_REWARD)
            )
    optimal_action = read("optimal_action")
    if optimal_action is not None:
        stats["optimal_action"] = {
            name: _stats(optimal_action[:, k]) for k, name in enumerate(("psi", "radius", "goal"))
        }
    outcomes = read("outcomes")
    if outcomes is not None:
        stats["outcomes"] = outcome_shares(outcomes)
    if split == "test":
        candidate_rewards = read("candidate_rewards")
        if candidate_rewards is not None:
            stats["candidate_rewards"] = _reward_stats(candidate_rewards)
        candidate_outcomes = read("candidate_outcomes")
        if candidate_outcomes is not None:
            stats["candidate_outcomes"] = outcome_shares(candidate_outcomes)
    return stats


def _param_ranges(read: Reader, fields: tuple[str, ...]) -> dict[str, Any]:
    """Each parameter's range ``[min, max]`` (``hinge_side``: the share of right hinges)."""
    ranges: dict[str, Any] = {}
    for name in fields:
        values = read(f"params/{name}")
        if values is None or not values.size:
            continue
        if name == "hinge_side":
            ranges[name] = {"right_fraction": float(values.mean())}
        else:
            ranges[name] = [values.min(axis=0).tolist(), values.max(axis=0).tolist()]
    return ranges


def inspect_store(
    path: str | Path, verify: bool = False, workers: int = 1, progress: bool = False
) -> dict[str, Any]:
    """The report of the store at ``path`` (JSON-safe). ``report["complete"]`` says if every
    block is marked complete and every array is there and readable; with ``verify`` every
    chunk is also decoded and every block's digest recomputed (``report["verify"]``, and
    ``report["whole"]``). ``report["problems"]`` lists what is wrong."""
    path = Path(path)
    root = open_store(path)
    config = read_config(root)
    report: dict[str, Any] = {
        "path": str(path),
        "schema_version": root.attrs["schema_version"],
        "package_version": root.attrs.get("package_version"),
        "seed": root.attrs.get("seed"),
        "block_size": root.attrs.get("block_size"),
        "config": config.to_dict(),
        "splits": {split: _split_report(root, config, split, path) for split in SPLITS},
    }
    problems = []
    for split, part in report["splits"].items():
        problems += [f"{split}/{name} is missing" for name in part["missing_arrays"]]
        problems += [
            f"{split}/{name} has shape {tuple(shape)}, expected {tuple(part['shapes'][name])}"
            for name, shape in part["wrong_shapes"].items()
        ]
        if part["incomplete_blocks"]:
            blocks = part["incomplete_blocks"]
            problems.append(
                f"{split}: {len(blocks)} of {config.n_blocks(split)} blocks incomplete: {blocks}"
            )
        problems += [f"{split}/{what}" for what in part["unreadable"]]
    report["complete"] = not problems
    if verify:
        blocks = complete_blocks(root, SPLITS)
        checks = tqdm(
            iter_checks(path, blocks, config.block_size, workers),
            total=len(blocks),
            desc="verify",
            unit=" blocks",
            disable=not progress,
            leave=False,
        )
        report["verify"] = summarise_checks(checks)
        problems += [
            f"{d['split']} block {d['block']} is damaged: {d['problem']}"
            for d in report["verify"]["damaged"]
        ]
    report["problems"] = problems
    report["whole"] = not problems
    return report


def _fmt_shares(shares: dict[str, float]) -> str:
    return ", ".join(f"{name} {100 * share:.1f} %" for name, share in shares.items())


def _fmt(stats: dict[str, Any]) -> str:
    if not stats.get("count"):
        return "none (no complete block)"
    q = stats["quantiles"]
    text = (
        f"mean {stats['mean']:.4g}, std {stats['std']:.3g}, min {stats['min']:.4g}, "
        f"median {q['0.5']:.4g}, 5–95% [{q['0.05']:.4g}, {q['0.95']:.4g}], max {stats['max']:.4g}"
    )
    if "zero_fraction" in stats:
        text += f"; zero: {stats['zero_fraction']:.1%}"
    return text


def format_report(report: dict[str, Any]) -> str:
    """The human-readable report."""
    config = report["config"]
    lines = [
        f"{report['path']}: door store, schema {report['schema_version']}, package "
        f"{report['package_version']}, preset {config['preset']}, seed {report['seed']}, "
        f"block size {report['block_size']}",
    ]
    for split, part in report["splits"].items():
        lines += _split_lines(split, part)
    lines += _integrity_lines(report)
    return "\n".join(lines)


def _split_lines(split: str, part: dict[str, Any]) -> list[str]:
    """The lines of one split's report: its sizes, statistics and parameter ranges (and, in a
    store of several kinds, those of each kind)."""
    lines = [
        f"[{split}] {part['doors']} doors ({part.get('complete_doors', 0)} in complete "
        f"blocks), {part['images_per_door']} images of {part['resolution']}x"
        f"{part['resolution']}, {part['actions_per_door']} actions per door",
        "  shapes: "
        + ", ".join(
            f"{name} {tuple(shape)}"
            for name, shape in part["shapes"].items()
            if not name.startswith("params/")
        ),
    ]
    lines += _stat_lines(part, "  ")
    for kind, stats in part.get("kinds", {}).items():
        lines.append(f"  [{kind}] {stats['items']} items")
        lines += _stat_lines(stats, "    ")
    return lines


def _stat_lines(part: dict[str, Any], indent: str) -> list[str]:
    """Reward, action and outcome statistics and parameter ranges, indented."""
    lines: list[str] = []
    if "rewards" in part:
        lines.append(f"{indent}rewards [m]: {_fmt(part['rewards'])}")
    if "optimal_reward" in part:
        lines.append(f"{indent}optimal reward [m]: {_fmt(part['optimal_reward'])}")
    if "best_action_over_optimal" in part:
        lines.append(
            f"{indent}best stored action / optimum: {_fmt(part['best_action_over_optimal'])}"
        )
    if "optimal_action" in part:
        for name, stats in part["optimal_action"].items():
            lines.append(f"{indent}optimal {name}: {_fmt(stats)}")
    if "outcomes" in part:
        lines.append(f"{indent}outcomes of the actions: {_fmt_shares(part['outcomes'])}")
    if "candidate_rewards" in part:
        lines.append(f"{indent}candidate rewards [m]: {_fmt(part['candidate_rewards'])}")
    if "candidate_outcomes" in part:
        lines.append(
            f"{indent}outcomes of the candidates: {_fmt_shares(part['candidate_outcomes'])}"
        )
    if part.get("params"):
        lines.append(f"{indent}parameters (min .. max):")
        for name, span in part["params"].items():
            if name == "hinge_side":
                lines.append(f"{indent}  hinge_side: {span['right_fraction']:.1%} right")
            else:
                low, high = (np.round(np.asarray(v, dtype=float), 4).tolist() for v in span)
                lines.append(f"{indent}  {name}: {low} .. {high}")
    return lines


def _integrity_lines(report: dict[str, Any]) -> list[str]:
    """The verdict (complete, INCOMPLETE or DAMAGED), what was checked, each problem and the
    command that mends it."""
    verify = report.get("verify")
    if verify is None:
        checked = "completion flags only; --verify decodes every chunk and checks its digest"
    else:
        checked = (
            f"{verify['blocks_checked']} blocks decoded, {verify['digests_checked']} digests "
            "recomputed"
        )
    if report["whole"]:
        return [f"integrity: complete ({checked})"]
    lines = [f"integrity: {'INCOMPLETE' if not report['complete'] else 'DAMAGED'} ({checked})"]
    lines += [f"  - {problem}" for problem in report["problems"]]
    if verify is not None and verify["damaged"]:
        lines.append(
            f"  (repair it with python -m doors.generate --out {report['path']} --resume --repair)"
        )
    if not report["complete"]:
        lines.append("  (complete it with python -m doors.generate ... --resume)")
    return lines
