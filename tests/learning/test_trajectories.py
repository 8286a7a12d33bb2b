"""Each grid model's first losses, pinned: a silent change in training fails here.

Three epochs of each model (batch 2, one thread) on the session's rendered store; every epoch's
mean loss must match ``trajectories.json`` to a relative ``RTOL``. How the tolerance was chosen
(docs/conventions.md, "Pinned trajectories"): lowering the CPU kernels torch, oneDNN and MKL
may use to SSE4 (``ATEN_CPU_CAPABILITY=default ONEDNN_MAX_CPU_ISA=SSE41
MKL_ENABLE_INSTRUCTIONS=SSE4_2``, a stand-in for another x86 machine) or using two threads
moves these losses by at most 2e-7; another random stream (the epochs' generators shifted)
moves them by 2.5e-2 or more, a 1 % change of ``free_nats`` or of the KL annealing fraction by
3e-4 to 8e-3, a 0.1 % change of the learning rate by 1.2e-5 to 1.1e-3. The pinned values also
record the store's image digest: another renderer output changes what training sees, and the
test says so rather than reporting a changed loss.

To re-pin after an intended change: ``python -m tests.learning.test_trajectories STORE``
prints the JSON for a store made as ``rendered_config`` makes it.
"""

from __future__ import annotations

import hashlib
import json
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

from doors.data.store import open_store
from learning.config import TrainConfig
from learning.train import train

PINNED = Path(__file__).with_name("trajectories.json")
RTOL = 1e-5
MODELS = ("ssnp", "np", "ns", "oracle", "probe")


def images_digest(store: Path) -> str:
    """SHA-256 of the store's training images."""
    images = np.asarray(open_store(store)["train/images"][:])
    return hashlib.sha256(images.tobytes()).hexdigest()


def epoch_losses(store: Path, model: str) -> list[float]:
    """The mean loss of each epoch of every phase of a short one-thread run of ``model``."""
    with tempfile.TemporaryDirectory() as out:
        cfg = TrainConfig(model=model, data=str(store), labeled=0.6, out=out, epochs=3,
                          finetune_epochs=2, batch_size=2, threads=1, device="cpu")  # fmt: skip
        run = train(cfg, progress=False)
        lines = (run / "metrics.jsonl").read_text().splitlines()
        return [json.loads(line)["loss"] for line in lines]


@pytest.mark.parametrize("model", MODELS)
def test_first_losses_are_the_pinned_ones(model, rendered_store):
    pinned = json.loads(PINNED.read_text())
    assert images_digest(rendered_store) == pinned["images_sha256"], (
        "the fixture store's images changed (renderer or generator): the losses below would "
        "not be comparable; re-pin if that was intended"
    )
    losses = epoch_losses(rendered_store, model)
    expected = pinned["losses"][model]
    assert len(losses) == len(expected)
    # relative to the loss, or to 1e-3 for a loss near zero
    scale = np.maximum(np.abs(expected), 1e-3)
    assert np.all(np.abs(np.array(losses) - expected) <= RTOL * scale), (losses, expected)


if __name__ == "__main__":
    store = Path(sys.argv[1])
    record = {
        "images_sha256": images_digest(store),
        "losses": {model: epoch_losses(store, model) for model in MODELS},
    }
    print(json.dumps(record, indent=1))
