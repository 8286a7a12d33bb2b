"""The Neural Statistician (the SSNP's context learner) and the finetuned-NS baseline ``ns``.

Generative model of the m images X = {x_i} of one door (Edwards & Storkey, 2017):
c ~ N(0, I),  z_i ~ p(z | c),  x_i ~ N(decoder(c, z_i), sigma_x^2) per pixel.
Inference: a shared convolutional encoder gives h_i per image; q(c | X) from the mean of the
h_i (statistic network); q(z_i | c, x_i) from (h_i, c) (inference network).

Its loss per door, ``L_X``, is the negative ELBO in nats per pixel value:
``[sum_i -log p(x_i | c, z_i) + beta * (sum_i KL(q(z_i|c,x_i) || p(z_i|c)) + KL(q(c|X) || p(c)))]
/ (m * 3 * s * s)``. Dividing the whole ELBO by the number of observed values keeps every KL
scaled like the data it explains (and the image term comparable with the per-reward ``L_a``).
"""

from __future__ import annotations

import math
from typing import Any

import torch
from torch import Tensor, nn
from torch.distributions import Normal

from learning.config import ModelConfig
from learning.interface import DoorModel
from learning.modules import (
    GaussianMLP,
    ImageDecoder,
    RewardHead,
    RewardScale,
    image_encoder,
    kl,
    masked_mean,
    prepare_images,
    rsample,
    standard_normal,
)


class NeuralStatistician(nn.Module):
    """q(c | X), q(z | c, x), p(z | c) and p(x | c, z) over sets of door images."""

    def __init__(self, cfg: ModelConfig):
        super().__init__()
        hidden = cfg.hidden
        self.image_size = cfg.image_size
        self.encoder_size = cfg.run_encoder_size
        self.encoder = image_encoder(
            cfg.encoder, cfg.channels, self.encoder_size, hidden, cfg.keypoints
        )
        self.statistic = GaussianMLP([hidden, hidden, cfg.c_dim], cfg.latent_std_floor)
        self.inference = GaussianMLP([hidden + cfg.c_dim, hidden, cfg.z_dim], cfg.latent_std_floor)
        self.latent_decoder = GaussianMLP([cfg.c_dim, hidden, cfg.z_dim], cfg.latent_std_floor)
        self.decoder = ImageDecoder(cfg.c_dim + cfg.z_dim, cfg.channels, cfg.image_size, hidden)
        self.pixel_std_floor = cfg.pixel_std_floor

    def encode(self, x: Tensor) -> tuple[Tensor, Normal]:
        """Images (B, m, 3, s, s) in [0, 1] -> per-image features h (B, m, hidden), q(c | X)."""
        batch, m = x.shape[:2]
        h = self.encoder(x.flatten(0, 1)).view(batch, m, -1)
        return h, self.statistic(h.mean(1))

    def _pixel_nll(self, x: Tensor, mean: Tensor) -> Tensor:
        """-log N(x | mean, sigma_x^2) summed over pixels [nats], (N,) for images (N, 3, s, s).

        sigma_x (one per colour channel) is its maximum-likelihood value, the batch's RMS
        reconstruction error, not back-propagated and floored at ``pixel_std_floor``: a
        calibrated decoder (Rybkin et al., 2021), so the balance between reconstruction and
        KL follows the data instead of a hand-set variance, from the first step on.
        """
        error = x - mean
        var = error.detach().square().mean((0, 2, 3)).clamp_min(self.pixel_std_floor**2)
        pixels = x.shape[-1] * x.shape[-2]
        constant = pixels * 0.5 * (var.log().sum() + 3 * math.log(2 * math.pi))
        return 0.5 * (error.square() / var.view(3, 1, 1)).flatten(1).sum(1) + constant

    def context(self, images: Tensor) -> Tensor:
        """uint8 images (B, m, H, W, 3) -> the door representation E[q(c | X)], (B, c_dim)."""
        return self.encode(prepare_images(images, self.encoder_size))[1].loc

    def loss(
        self,
        images: Tensor,
        beta: float,
        generator: torch.Generator | None,
        subset_context: bool = False,
    ) -> tuple[Tensor, dict[str, Tensor], Tensor]:
        """Per-door ``L_X`` (B,), its terms (per-door values), and E[q(c | X)] (B, c_dim).

        Terms: ``image_nll`` [nats per pixel value], ``kl_z`` [nats per image], ``kl_c``
        [nats per door]. With ``subset_context`` the returned context is E[q(c | X')] of a
        random subset X' of random size in {1, ..., m} of each door's images instead (the
        ELBO still uses them all).
        """
        x = prepare_images(images, self.image_size)
        batch, m = x.shape[:2]
        same_size = self.encoder_size == self.image_size
        h, q_c = self.encode(x if same_size else prepare_images(images, self.encoder_size))
        c = rsample(q_c, generator)
        c_per_image = c.unsqueeze(1).expand(-1, m, -1)
        q_z = self.inference(torch.cat([h, c_per_image], -1))
        z = rsample(q_z, generator)
        p_z = self.latent_decoder(c.unsqueeze(1))  # (B, 1, z_dim), broadcast over the images
        mean = self.decoder(torch.cat([c_per_image, z], -1).flatten(0, 1))
        nll = self._pixel_nll(x.flatten(0, 1), mean).view(batch, m).sum(1)
        kl_z = kl(q_z, p_z).sum(1)
        kl_c = kl(q_c, standard_normal(q_c.loc.shape, q_c.loc))
        n_values = m * x[0, 0].numel()
        loss = (nll + beta * (kl_z + kl_c)) / n_values
        terms = {"image_nll": nll / n_values, "kl_z": kl_z / m, "kl_c": kl_c}
        if not subset_context:
            return loss, terms, q_c.loc
        size = torch.randint(1, m + 1, (batch, 1), generator=generator, device=x.device)
        rank = torch.rand(batch, m, generator=generator, device=x.device).argsort(1).argsort(1)
        return loss, terms, self.statistic(masked_mean(h, rank < size)).loc


class NSBaseline(DoorModel):
    """``ns``: a Neural Statistician pretrained on all images, then a reward MLP on labeled doors.

    The MLP maps (E[q(c | X)], action features) to a Normal over the reward; it is trained with
    the statistician frozen, so the reward never shapes the image features, and it has no
    latent over reward functions: context pairs are ignored (no adaptation to a door).
    """

    name = "ns"
    uses_images = True
    uses_params = False

    def __init__(self, cfg: ModelConfig, feature_dim: int, extra_context: int = 0):
        super().__init__()
        self.statistician = NeuralStatistician(cfg)
        self.head = RewardHead(
            cfg.c_dim + extra_context + feature_dim, cfg.hidden, cfg.reward_std_floor
        )
        self.reward_scale = RewardScale()

    def context(self, images: Tensor) -> Tensor:
        return self.statistician.context(images)

    @property
    def phase_parts(self) -> tuple[nn.Module, nn.Module]:
        """What pretraining trains (the statistician), then finetuning (the reward MLP)."""
        return self.statistician, self.head

    def pretrain_loss(
        self, batch: Any, beta: float, generator: torch.Generator | None
    ) -> tuple[Tensor, dict[str, Tensor]]:
        """Phase 1: the statistician's ``L_X`` averaged over the batch's doors, and its terms."""
        loss, terms, _ = self.statistician.loss(batch.images, beta, generator)
        return loss.mean(), {k: v.mean() for k, v in terms.items()}

    def finetune_loss(
        self, batch: Any, beta: float, generator: torch.Generator | None
    ) -> tuple[Tensor, dict[str, Tensor]]:
        """Phase 2: reward NLL per reward (normalised units); ``batch.context`` is precomputed."""
        return self.head.nll(
            batch.context, batch.features, self.reward_scale.normalise(batch.rewards)
        )

    def reward_distribution(
        self,
        context: Tensor,
        ctx_features: Tensor,
        ctx_rewards: Tensor,
        query_features: Tensor,
        n_samples: int,
        generator: torch.Generator | None,
    ) -> tuple[Tensor, Tensor]:
        """Predictive Normal [m], each (1, B, q): one function per door, context ignored."""
        loc, scale = self.reward_scale.denormalise(*self.head.of_queries(context, query_features))
        return loc.unsqueeze(0), scale.unsqueeze(0)
