"""Training phases that read no labels, trained once and reused by every run that needs them.

The NS's pretraining and the probe's reader learn from the training doors' images (and, for the
probe, their parameters) alone: nothing in them depends on the labeled fraction. A run whose
``TrainConfig.phase_cache`` names a directory looks its label-free phases up there, keyed by
everything that determines them (:func:`phase_key`: the configuration fields the phase reads,
the store's generator config and block digests, the seed). On a hit the run loads the phase's
part of the model, its metrics lines and the random state that followed it, and goes on to the
next phase as if it had trained it (bit-identical: tests/learning/test_phase_cache.py). On a miss
it trains the phase and stores it. A changed field gives another key, so a stale entry is never
read; entries are written whole (the ``phase.json`` that marks one complete is written last)
and one process at a time builds each (an ``fcntl`` lock), so runs of one seed at several
fractions, at once or not, pretrain once.

One entry, ``{cache}/{model}_{phase}_s{seed}_{key[:16]}/``: ``part.pt`` (the phase's part of the
model, ``Phase.parameters``' module, and torch's random state after the phase),
``metrics.jsonl`` (the phase's lines of the run that trained it) and ``phase.json`` (the key,
what it was computed from, and the phase's seconds).
"""

from __future__ import annotations

import fcntl
import hashlib
import json
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
import zarr
from torch import nn

from doors.atomic import save_torch, write_json, write_text
from doors.data.store import DIGEST_ARRAY, open_store
from doors.errors import DatasetError
from learning.config import TrainConfig

LABEL_FREE_IGNORED = (
    "labeled",
    "out",
    "finetune_epochs",
    "labeled_steps",
    "labeled_repeat",
    "step_budget",
    "action_steps",
    "val_fraction",
    "workers",
    "threads",
    "phase_cache",
)
"""TrainConfig fields a label-free phase does not read: the labels and what is trained on them,
where the run goes, and how many processes and threads it uses (which change no value)."""


def phase_key(cfg: TrainConfig, phase: str) -> tuple[str, dict[str, Any]]:
    """``(key, inputs)``: the SHA-256 of what determines the label-free ``phase`` of ``cfg``'s
    run, and those inputs (the configuration fields it reads, with the resolved epochs, and
    the store's identity)."""
    fields = {k: v for k, v in cfg.to_dict().items() if k not in LABEL_FREE_IGNORED}
    fields["epochs"] = cfg.run_epochs
    inputs = {"phase": phase, "config": fields, "store": store_identity(cfg.data)}
    text = json.dumps(inputs, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest(), inputs


def store_identity(path: str) -> dict[str, Any]:
    """The store's generator config and the digest of its training blocks' digests: a store
    regenerated with other doors, or repaired into other bytes, is another store."""
    root = open_store(path)
    array = root[f"train/{DIGEST_ARRAY}"]
    if not isinstance(array, zarr.Array):
        raise DatasetError(f"{path}: train/{DIGEST_ARRAY} is not an array")
    digests = "\n".join(str(digest) for digest in np.asarray(array[:]))  # text, not pointers
    return {
        "config": json.loads(json.dumps(root.attrs["config"])),
        "train_digest": hashlib.sha256(digests.encode()).hexdigest(),
    }


@dataclass(frozen=True)
class CachedPhase:
    """One label-free phase's entry in the cache (see the module docstring)."""

    path: Path
    key: str
    inputs: dict[str, Any]

    @property
    def complete(self) -> bool:
        return (self.path / "phase.json").is_file()

    def store(self, part: nn.Module, metrics_lines: list[str], seconds: float) -> None:
        """Write the entry: the part's weights and the random state now, the phase's metrics
        lines and seconds; ``phase.json`` last."""
        state = {"part": part.state_dict(), "rng": torch.get_rng_state()}
        save_torch(state, self.path / "part.pt")
        write_text(self.path / "metrics.jsonl", "".join(line + "\n" for line in metrics_lines))
        write_json(
            self.path / "phase.json",
            {"key": self.key, "inputs": self.inputs, "seconds": seconds},
        )

    def restore(self, part: nn.Module) -> tuple[list[str], float]:
        """Load the part's weights and the random state; the metrics lines and seconds."""
        state = torch.load(self.path / "part.pt", map_location="cpu", weights_only=False)
        part.load_state_dict(state["part"])
        torch.set_rng_state(state["rng"])
        lines = (self.path / "metrics.jsonl").read_text().splitlines()
        return lines, float(json.loads((self.path / "phase.json").read_text())["seconds"])


@contextmanager
def held_phase(cfg: TrainConfig, phase: str) -> Iterator[CachedPhase]:
    """The cache entry of ``cfg``'s label-free ``phase``, held against other processes (they
    wait) while the caller reads or builds it."""
    key, inputs = phase_key(cfg, phase)
    root = Path(str(cfg.phase_cache))
    entry = CachedPhase(root / f"{cfg.model}_{phase}_s{cfg.seed}_{key[:16]}", key, inputs)
    root.mkdir(parents=True, exist_ok=True)
    with open(root / f".{entry.path.name}.lock", "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield entry
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
