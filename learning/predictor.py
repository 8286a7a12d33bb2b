"""A trained model behind numpy arrays in metres: ``predict`` and ``sample``, and ``load``.

``predict`` returns the moments of the predictive mixture over ``predict_samples`` draws of
c_a ~ q(c_a | context) (drawn with a fixed seed, so it is deterministic): mean = E[mu],
std = sqrt(E[sigma^2 + mu^2] - mean^2), which holds both the decoder's (aleatoric) std and the
spread due to the uncertain c_a. The validation RMSE of training uses the same function.
"""

from __future__ import annotations

import hashlib
import os
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import Tensor

from doors.config_flags import POSITIVE
from doors.data.dataset import param_columns, param_matrix
from learning.config import TrainConfig
from learning.data import Featurizer
from learning.errors import InputError, RunDirError
from learning.interface import DoorModel
from learning.models import build_model
from learning.registry import info

DoorParamsInput = Sequence[Any] | Mapping[str, np.ndarray] | None
"""Doors' true parameters: ``doors.DoorParams`` objects or the store's ``params/`` columns."""


def derive_seed(*entropy: int) -> int:
    """A 32-bit seed derived from integers (``numpy.random.SeedSequence``): distinct tuples
    give unrelated streams."""
    return int(np.random.SeedSequence([int(e) for e in entropy]).generate_state(1)[0])


def door_seeds(seed: int | Sequence[int], batch: int) -> list[int]:
    """One random seed per door of a batch: ``seed`` itself when it is a sequence of ``batch``
    seeds, else :func:`derive_seed` ``(seed, row)`` for each row."""
    if isinstance(seed, (int, np.integer)):
        return [derive_seed(seed, row) for row in range(batch)]
    seeds = [int(s) for s in seed]
    if len(seeds) != batch:
        raise InputError(f"seed must be one int or {batch} seeds, one per door, got {len(seeds)}")
    return seeds


def predictive_moments(
    model: DoorModel,
    context: Tensor | None,
    ctx_features: Tensor,
    ctx_rewards: Tensor,
    query_features: Tensor,
    n_samples: int,
    generator: torch.Generator | None,
) -> tuple[Tensor, Tensor]:
    """Mean and std [m], each (B, q), of the model's predictive mixture."""
    loc, scale = model.reward_distribution(
        context, ctx_features, ctx_rewards, query_features, n_samples, generator
    )
    mean = loc.mean(0)
    var = (scale.square() + loc.square()).mean(0) - mean.square()
    return mean, var.clamp_min(0.0).sqrt()


CONTEXT_CACHE_DOORS = 4096
"""Doors whose image contexts a :class:`Predictor` remembers (a few MB at most)."""


class Predictor:
    """Reward predictions of a trained model for doors given as the dataset stores them.

    Attributes: ``model_name`` ('ssnp', 'np' or 'ns'), ``labeled`` (fraction), ``seed``,
    ``config`` (the run's configuration, a dict as in config.json), ``model`` (the torch module).
    """

    def __init__(
        self,
        model: DoorModel,
        config: dict[str, Any],
        preset: str,
        device: str = "cpu",
        param_names: Sequence[str] = (),
        primitives: Sequence[str] = ("arc",),
    ):
        self.model: DoorModel = model.eval()
        self.param_names = tuple(param_names)
        """The door parameters the model reads (``oracle``: as its context), in order."""
        self.config = config
        self.model_name: str = config["model"]
        self.labeled: float = config["labeled"]
        self.seed: int = config["seed"]
        self.device = torch.device(device)
        self.featurize = Featurizer(preset, tuple(primitives))
        self.n_samples: int = config["model_config"]["predict_samples"]
        self._contexts: OrderedDict[bytes, Tensor] = OrderedDict()
        """Each door's image context by the digest of its images, the most recent last: a
        robot asks about the same door at every try, and encoding its images (the front-end's
        keypoint net above all) costs more than the rest of a prediction."""

    @torch.inference_mode()
    def predict(
        self,
        images: np.ndarray | None,
        ctx_actions: np.ndarray,
        ctx_rewards: np.ndarray,
        query_actions: np.ndarray,
        params: DoorParamsInput = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Predictive mean and std of the rewards [m] of the query actions, each (B, q).

        ``images`` uint8 (B, m, H, W, 3) (ignored by ``np`` and ``oracle``, may then be None),
        ``ctx_actions`` raw actions (B, k, 3) with k >= 0, ``ctx_rewards`` (B, k) [m],
        ``query_actions`` (B, q, 3). ``params``, read only by the ``oracle``: the doors' true
        parameters, as ``doors.DoorParams`` (B of them) or as the store's ``params/<field>``
        columns (a mapping of name to (B,) array). Each door's images are encoded once,
        whatever q.
        """
        inputs = self._inputs(images, ctx_actions, ctx_rewards, query_actions, params)
        generator = torch.Generator(self.device).manual_seed(0)
        mean, std = predictive_moments(self.model, *inputs, self.n_samples, generator)
        return mean.cpu().numpy(), std.cpu().numpy()

    @torch.inference_mode()
    def sample(
        self,
        images: np.ndarray | None,
        ctx_actions: np.ndarray,
        ctx_rewards: np.ndarray,
        query_actions: np.ndarray,
        n_samples: int,
        seed: int | Sequence[int] = 0,
        params: DoorParamsInput = None,
    ) -> np.ndarray:
        """Reward functions for Thompson sampling: (n_samples, B, q) decoder means [m].

        Each draw takes c_a ~ q(c_a | context) (the prior N(0, I) when k = 0) and returns the
        decoder's mean rewards under it, independently for every door: ``seed`` is one seed
        per door, or one int from which row i's seed is derived (:func:`door_seeds`), so a
        door's draws depend on its own seed only, never on the rest of its batch. ``ns`` has
        no latent over reward functions: every draw is its predictive mean (Thompson sampling
        with it is greedy).
        """
        if n_samples < 1:
            raise InputError(f"n_samples {POSITIVE}, got {n_samples}")
        inputs = self._inputs(images, ctx_actions, ctx_rewards, query_actions, params)
        generators = [
            torch.Generator(self.device).manual_seed(s)
            for s in door_seeds(seed, len(query_actions))
        ]
        loc, _ = self.model.reward_distribution(*inputs, n_samples, generators)
        return loc.expand(n_samples, *loc.shape[1:]).cpu().numpy()

    @torch.inference_mode()
    def estimate_params(self, images: np.ndarray) -> dict[str, np.ndarray]:
        """``probe`` only: the parameters its reader estimates from each door's images, as
        columns in the store's units (name -> (B,) array)."""
        if not info(self.model_name).estimates_params:
            raise InputError(f"the {self.model_name} model does not estimate door parameters")
        standard = self._context(self._images(images, len(images)))
        scale = self.model.param_scale
        values = (standard * scale.std + scale.mean).cpu().numpy()
        return {name: values[:, i] for i, name in enumerate(self.param_names)}

    def param_spread(self) -> dict[str, float]:
        """The training doors' standard deviation of each parameter the model reads."""
        std = self.model.param_scale.std.cpu().numpy()
        return {name: float(std[i]) for i, name in enumerate(self.param_names)}

    def _context(self, inputs: Tensor) -> Tensor:
        """The model's context of ``inputs``, which a model that reads them always has."""
        context = self.model.context(inputs)
        assert context is not None
        return context

    def _images(self, images: np.ndarray | None, batch: int) -> Tensor:
        images = np.asarray(images)
        if images.dtype != np.uint8 or images.ndim != 5 or images.shape[::4] != (batch, 3):
            raise InputError(
                f"images must be uint8 ({batch}, m, H, W, 3), got {images.dtype} {images.shape}"
            )
        if images.shape[1] == 0:
            raise InputError("images must hold at least one image per door")
        return torch.from_numpy(images).to(self.device)

    def _image_contexts(self, images: np.ndarray | None, batch: int) -> Tensor:
        """The contexts (B, c) of the doors' images, each door's encoded once and remembered
        (the :data:`CONTEXT_CACHE_DOORS` most recent); the new ones are encoded together."""
        tensor = self._images(images, batch)
        stack = np.ascontiguousarray(np.asarray(images))
        shape = str(stack.shape[1:]).encode()
        keys = [hashlib.sha1(shape + door.tobytes()).digest() for door in stack]
        new = [i for i, key in enumerate(keys) if key not in self._contexts]
        if new:
            for i, row in zip(new, self._context(tensor[new]), strict=True):
                self._contexts[keys[i]] = row
        for key in keys:
            self._contexts.move_to_end(key)
        while len(self._contexts) > CONTEXT_CACHE_DOORS:
            self._contexts.popitem(last=False)
        return torch.stack([self._contexts[key] for key in keys])

    def _params(self, params: DoorParamsInput, batch: int) -> Tensor:
        if params is None:
            raise InputError(f"the {self.model_name} model needs the doors' params")
        if not isinstance(params, Mapping):
            params = param_columns(params, self.param_names)
        missing = [name for name in self.param_names if name not in params]
        if missing:
            raise InputError(f"params lack {', '.join(missing)}")
        matrix = param_matrix(np.asarray(params[n], np.float32) for n in self.param_names)
        if matrix.shape != (batch, len(self.param_names)):
            raise InputError(f"params must hold {batch} doors, got {matrix.shape[0]}")
        return torch.from_numpy(matrix).to(self.device)

    def _inputs(
        self,
        images: np.ndarray | None,
        ctx_actions: np.ndarray,
        ctx_rewards: np.ndarray,
        query_actions: np.ndarray,
        params: DoorParamsInput,
    ) -> tuple[Tensor | None, Tensor, Tensor, Tensor]:
        ctx_actions = np.asarray(ctx_actions, dtype=np.float32)
        ctx_rewards = np.asarray(ctx_rewards, dtype=np.float32)
        query_actions = np.asarray(query_actions, dtype=np.float32)
        width = self.featurize.space.width  # 3 for arcs alone, 4 with lines too
        if ctx_actions.ndim != 3 or ctx_actions.shape[-1] != width:
            raise InputError(f"ctx_actions must be (B, k, {width}), got {ctx_actions.shape}")
        batch, k = ctx_actions.shape[:2]
        if ctx_rewards.shape != (batch, k):
            raise InputError(f"ctx_rewards must be {(batch, k)}, got {ctx_rewards.shape}")
        if query_actions.ndim != 3 or query_actions.shape[::2] != (batch, width):
            raise InputError(
                f"query_actions must be ({batch}, q, {width}), got {query_actions.shape}"
            )
        context = None
        if self.model.uses_images:
            context = self._image_contexts(images, batch)
        elif self.model.uses_params:
            context = self.model.context(self._params(params, batch))
        device = self.device
        return (
            context,
            self.featurize(ctx_actions, device),
            torch.from_numpy(ctx_rewards).to(device),
            self.featurize(query_actions, device),
        )


def load(run_dir: str | os.PathLike, device: str = "cpu") -> Predictor:
    """The model of a run directory (``best.pt``, else ``last.pt``) as a :class:`Predictor`."""
    run_dir = Path(run_dir)
    for name in ("best.pt", "last.pt"):
        if (run_dir / name).is_file():
            checkpoint = torch.load(run_dir / name, map_location=device, weights_only=False)
            break
    else:
        raise RunDirError(f"{run_dir} holds no checkpoint (best.pt or last.pt)")
    config = TrainConfig.from_dict(checkpoint["config"])
    data = checkpoint["data"]
    param_names = data.get("param_names", [])
    # a -geo model of a store with sliders records its front-end's geometry (0: GEOMETRY's)
    width = len(data.get("geometry", param_names))
    model = build_model(config.model, config.model_config, data["feature_dim"], width)
    model.load_state_dict(checkpoint["model"])
    model.to(device)
    primitives = data.get("primitives", ["arc"])
    return Predictor(model, config.to_dict(), data["preset"], device, param_names, primitives)
