"""Every default of the models and of training, in one place.

A run's full configuration (a :class:`TrainConfig`, holding a :class:`ModelConfig`) is written to
``RUN/config.json`` and into every checkpoint; :func:`learning.load` rebuilds the model from it.
The defaults are sized so that ``python -m learning.train`` (SSNP, 10 % labeled) on the default
dataset (8000 training doors x 10 images of 64x64) trains in minutes on a 2-core CPU (how many:
docs/benchmarks.md; why each default: docs/learning.md).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from typing import Any

from doors.config_flags import check_positive
from learning.errors import ConfigError
from learning.modules import ENCODERS
from learning.registry import info, models

DEVICES = ("auto", "cpu", "cuda")

DEFAULT_FINETUNE_EPOCHS = 300


@dataclass(frozen=True)
class ModelConfig:
    """Architecture. Sizes are counts; the resolution is in pixels."""

    image_size: int = 32
    """Side of the square images the statistician reconstructs: stored images are
    area-downsampled to it."""
    encoder_size: int | None = None
    """Side of the images the encoder sees; None: ``image_size``."""
    encoder: str = "conv"
    """Image encoder block: ``conv`` (strided convolutions, flattened) or ``keypoints``
    (CoordConv and spatial-softmax keypoints, learning.modules.KeypointEncoder)."""
    keypoints: int = 32
    """Spatial-softmax keypoints of the ``keypoints`` encoder."""
    posterior_sees_context: bool = False
    """SSNP: the action posterior is q(c_a | A, R, c) (its aggregator also gets c) instead of
    q(c_a | A, R), so c_a can encode what the interactions say beyond what the images did."""
    reward_weight: float = 1.0
    """SSNP: weight of the reward loss L_a against the image loss L_X."""
    context_prior: bool = True
    """The door's context c (the SSNP's image code; the references' parameters) reaches the
    rewards only through c_a: c_a's prior is p(c_a | c) (an MLP of c) instead of N(0, I), its
    posterior q(c_a | A, R, c), and the decoder p(r | c_a, a) does not see c. The context then
    sets the belief about the door's reward function that its interactions update, as the
    NP's interactions update N(0, I)."""
    subset_decoding: bool = False
    """Action model: also decode the door's rewards from c_a ~ q(c_a | a random subset of
    random size 0..n-1 of its pairs), as prediction does with few interactions. Off by default;
    why, with the runs that decided it: docs/learning.md, "What was tried"."""
    context_subsets: bool = False
    """SSNP training: the reward decoder gets c from a random subset (random size 1..m) of
    the door's images, so it cannot rely on c being computed from all of them."""
    context_dropout: float = 0.0
    """SSNP training: dropout rate of the entries of c the reward decoder gets."""
    channels: tuple[int, ...] = (16, 32, 64)
    """Channels of the stride-2 convolutions of the image encoder (mirrored by the decoder)."""
    hidden: int = 128
    """Width of every MLP layer."""
    c_dim: int = 32
    """Size of the door-level image latent c (Neural Statistician context)."""
    z_dim: int = 16
    """Size of the per-image latent z (viewpoint, opening angle)."""
    ca_dim: int = 32
    """Size of the action latent c_a (Neural Process)."""
    latent_std_floor: float = 0.1
    """Lower bound of every latent posterior/prior standard deviation (prior scale is 1)."""
    reward_std_floor: float = 0.05
    """Lower bound of the predicted reward std, in units of the training rewards' std."""
    free_nats: float = 0.1
    """Free bits of the action latent: KL(q(c_a | A, R) || N(0, I)) below this many nats per
    dimension and door costs nothing, so the images (c, free to the reward decoder) cannot
    squeeze c_a out entirely (posterior collapse). 0 disables."""
    pixel_std_floor: float = 0.01
    """Lower bound of the image likelihood's std, in pixel intensity units ([0, 1])."""
    predict_samples: int = 16
    """Draws of c_a whose mixture gives ``predict``'s mean and std (and the validation RMSE)."""

    def __post_init__(self) -> None:
        _check(
            self.image_size % 2 ** len(self.channels) == 0,
            "image_size",
            f"must be divisible by 2**len(channels) = {2 ** len(self.channels)}",
        )
        _check(self.encoder in ENCODERS, "encoder", f"must be one of {', '.join(ENCODERS)}")
        _check(
            self.run_encoder_size % 2 ** len(self.channels) == 0,
            "encoder_size",
            f"must be divisible by 2**len(channels) = {2 ** len(self.channels)}",
        )
        _check(self.reward_weight > 0, "reward_weight", "must be positive")
        _check(0.0 <= self.context_dropout < 1.0, "context_dropout", "must lie in [0, 1)")
        check_positive(
            self,
            *("hidden", "c_dim", "z_dim", "ca_dim", "predict_samples", "keypoints", "channels"),
            error=ConfigError,
        )
        _check(len(self.channels) > 0, "channels", "must be a non-empty list of positive counts")
        _check(self.free_nats >= 0, "free_nats", "must be non-negative")
        for name in ("latent_std_floor", "reward_std_floor", "pixel_std_floor"):
            _check(0.0 < getattr(self, name) < 1.0, name, "must lie in (0, 1)")

    @property
    def run_encoder_size(self) -> int:
        """Side of the encoder's images, with the default filled in."""
        return self.image_size if self.encoder_size is None else self.encoder_size


@dataclass(frozen=True)
class TrainConfig:
    """One training run. ``epochs=None`` means the model's default (learning.registry)."""

    model: str = "ssnp"
    """The model to train."""
    data: str = "data/doors"
    """The door store (python -m doors.generate)."""
    labeled: float = 0.1
    """Fraction of the training doors whose rewards are used, in (0, 1]."""
    seed: int = 0
    """Seed of the labeled subset and of training."""
    out: str | None = None
    """Run directory; None means ``runs/{model}_k{labeled}_s{seed}``."""
    epochs: int | None = None
    """Epochs (for ``ns`` and ``probe``: of the first phase); None: the model's default
    (``ModelInfo.epochs`` in learning.registry)."""
    finetune_epochs: int = DEFAULT_FINETUNE_EPOCHS
    """Epochs of the ``ns`` and ``probe`` finetuning phase (ignored by the other models)."""
    labeled_steps: int | None = None
    """The most optimiser steps of the phase on the labeled doors (the oracle's and the NP's
    training, the NS's and the probe's finetuning): its epochs are cut to fit. None: the
    model's entry in learning.registry (7000 for the references, no cap for the others), which
    leaves their 10 % runs as they are and caps their 25 % and 50 % runs."""
    step_budget: int | None = None
    """The joint models (the SSNP): train for the fewest epochs whose optimiser steps reach this
    many, in place of ``epochs`` (resolved by learning.train when it knows the run's doors, and
    written into config.json's ``epochs``). None: with ``epochs`` unset, the model's default
    budget (``ModelInfo.budget_fraction`` and ``budget_epochs``: for the SSNP the steps of its
    ``budget_epochs`` at its ``budget_fraction`` on the run's store; what that is on the default
    store: docs/learning.md); with ``epochs`` set, ``epochs``. Ignored by the other models."""
    labeled_repeat: int | None = None
    """Visits of each labeled door per SSNP epoch; None: round(0.5 / labeled), at least 1
    (so the reward part sees each labeled door about as often as at 50 % labeled)."""
    action_steps: int = 3
    """SSNP: after each training step, this many steps of the action model alone (L_a) on
    batches of labeled doors, with their image codes c encoded once per epoch (no gradient
    to the images). The action model then gets about as many updates as the NP baseline's,
    at the cost of an MLP step each."""
    images_per_door: int | None = None
    """Images of each door used in training (the first m); None: all the store has."""
    device: str = "auto"
    """Training device; ``auto``: cuda if available."""
    batch_size: int = 32
    """Doors per batch."""
    lr: float = 3e-3
    """Adam's peak learning rate; it decays by a cosine to ``lr * min_lr_fraction``."""
    min_lr_fraction: float = 0.1
    """The learning rate's floor, as a fraction of ``lr``."""
    grad_clip: float = 5.0
    """Global gradient-norm clip (0: none)."""
    kl_anneal_fraction: float = 0.5
    """KL weights rise linearly from 0 to 1 over this fraction of the (phase's) steps."""
    val_fraction: float = 0.1
    """Share of the labeled training doors held out (whole doors) for the validation RMSE."""
    max_doors: int | None = None
    """Use only the first N training doors (quick runs); None: all."""
    workers: int = 0
    """DataLoader worker processes (0: load in the training process)."""
    threads: int = 0
    """torch CPU threads (0: torch's default, one per core). On a machine shared with other
    busy jobs, 1 is far faster: threads that wait for a descheduled peer stall every op."""
    frontend: str | None = None
    """The geometry front-end directory (python -m learning.frontend) that the models built
    on it (ssnp-geo, ns-geo, probe-geo) read; None: ``runs/frontend_s{seed}``. Ignored by the
    other models."""
    phase_cache: str | None = None
    """Directory of the label-free phases (the NS's pretraining, the probe's reader) that runs
    of any labeled fraction share (learning.phase_cache); None: each run trains its own.
    learning.experiments uses RUNS/phases."""
    model_config: ModelConfig = field(default_factory=ModelConfig)

    def __post_init__(self) -> None:
        _check(
            self.model in models(),
            "model",
            f"must be one of {', '.join(models())}, got {self.model!r}",
        )
        _check(0.0 < self.labeled <= 1.0, "labeled", "must lie in (0, 1]")
        _check(self.seed >= 0, "seed", "must be a non-negative integer")
        _check(self.device in DEVICES, "device", f"must be one of {', '.join(DEVICES)}")
        check_positive(
            self,
            *("epochs", "finetune_epochs", "labeled_steps", "images_per_door", "step_budget"),
            *("batch_size", "max_doors"),
            error=ConfigError,
        )
        _check(self.action_steps >= 0, "action_steps", "must be non-negative")
        _check(self.lr > 0, "lr", "must be positive")
        _check(0.0 <= self.min_lr_fraction <= 1.0, "min_lr_fraction", "must lie in [0, 1]")
        _check(self.grad_clip >= 0, "grad_clip", "must be non-negative")
        _check(0.0 <= self.kl_anneal_fraction <= 1.0, "kl_anneal_fraction", "must lie in [0, 1]")
        _check(0.0 <= self.val_fraction < 1.0, "val_fraction", "must lie in [0, 1)")
        _check(self.workers >= 0, "workers", "must be non-negative")
        _check(self.threads >= 0, "threads", "must be non-negative")

    @property
    def run_epochs(self) -> int:
        """Epochs of the main phase, with the model's default filled in."""
        return info(self.model).epochs if self.epochs is None else self.epochs

    @property
    def run_labeled_steps(self) -> int | None:
        """The step cap of the labeled-door phase, with the model's default filled in."""
        if self.labeled_steps is not None:
            return self.labeled_steps
        return info(self.model).labeled_steps

    @property
    def run_labeled_repeat(self) -> int:
        """Visits of each labeled door per SSNP epoch, with the default filled in."""
        if self.labeled_repeat is not None:
            return self.labeled_repeat
        return max(1, round(0.5 / self.labeled))

    @property
    def run_dir(self) -> str:
        return self.out or f"runs/{self.model}_k{self.labeled:g}_s{self.seed}"

    @property
    def run_frontend(self) -> str:
        """The front-end directory, with the default filled in."""
        return self.frontend or f"runs/frontend_s{self.seed}"

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON types (lists, not tuples), as written to config.json."""
        return json.loads(json.dumps(dataclasses.asdict(self)))

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> TrainConfig:
        """Inverse of :meth:`to_dict`; unknown keys are a ConfigError, missing ones take
        today's defaults."""
        values = dict(values)
        model = dict(values.pop("model_config", {}))
        if "channels" in model:
            model["channels"] = tuple(model["channels"])
        _known(cls, values)
        _known(ModelConfig, model)
        return cls(**values, model_config=ModelConfig(**model))


def choices() -> dict[str, tuple[str, ...]]:
    """The fields whose values are one of a fixed set, and that set (models: every model
    registered now)."""
    return {"model": models(), "device": DEVICES, "encoder": ENCODERS}


def special_defaults() -> dict[str, str]:
    """Defaults the flags' help states in words, where the field's default is None."""
    every = [info(name) for name in models()]
    return {
        "epochs": "per model: " + ", ".join(f"{m.name} {m.epochs}" for m in every),
        "labeled_steps": "per model: "
        + ", ".join(f"{m.name} {m.labeled_steps}" for m in every if m.labeled_steps)
        + ", none for the others",
        "frontend": "runs/frontend_s{seed}",
    }


def override(cfg: TrainConfig, values: dict[str, Any]) -> TrainConfig:
    """``cfg`` with ``values`` (field name -> value, of TrainConfig or of its ModelConfig: the
    names are distinct) put in; an unknown name is a ConfigError."""
    model_names = {f.name for f in dataclasses.fields(ModelConfig)}
    train = {k: v for k, v in values.items() if k not in model_names}
    model: dict[str, Any] = {
        k: tuple(v) if k == "channels" else v for k, v in values.items() if k in model_names
    }
    _known(TrainConfig, train)
    model_config = dataclasses.replace(cfg.model_config, **model)
    return dataclasses.replace(cfg, **train, model_config=model_config)


def _known(cls: type, values: dict[str, Any]) -> None:
    unknown = set(values) - {f.name for f in dataclasses.fields(cls)}
    if unknown:
        raise ConfigError(f"unknown {cls.__name__} keys: {', '.join(sorted(unknown))}")


def _check(ok: bool, name: str, message: str) -> None:
    if not ok:
        raise ConfigError(f"{name} {message}")
