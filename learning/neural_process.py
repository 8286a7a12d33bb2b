"""The latent Neural Process over (action, reward) pairs, and the baseline ``np`` built on it.

Action model (the SSNP's actions encoder and decoder, with ``context_dim = c_dim``; the ``np``
baseline uses it alone, ``context_dim = 0``):

- set encoder: each pair (action features, normalised reward) -> h_a, mean-pooled over the set;
- aggregator: q(c_a | A, R) = N(mu(h_a), sigma(h_a)); an empty set gives the prior N(0, I), so
  a door with no interactions is predicted from its images (SSNP) or the prior alone (NP);
- decoder: p(r | c_a, c, a) = N(mu, sigma) with sigma >= ``reward_std_floor`` (reward units).

Its loss per labeled door, ``L_a`` (the paper's, with a Gaussian NLL for its MSE), in nats per
reward: ``[sum_j -log p(r_j | c_a, c, a_j) + beta * (KL(q(c_a|A,R) || N(0,I))
+ KL(q(c_a'|A',R') || q(c_a|A,R)))] / n``, the first KL with free bits (per dimension, at
most ``free_nats`` of it is free), with c_a ~ q(c_a | A, R) and (A', R') a random
subset of random size in {1, ..., n}. The NLL is of rewards in normalised units (the training
rewards' mean and std), which only shifts it by the constant log(std).

Options (``ModelConfig``), all off in the paper's form:

- ``context_prior``: c enters only through c_a. N(0, I) becomes p(c_a | c), an MLP of c, in
  both KLs' place and at k = 0; the posterior is q(c_a | A, R, c); the decoder is
  p(r | c_a, a). A door's images then give a belief over its reward functions (with a spread
  that exploration can use) which its interactions update, the way the NP's interactions
  update N(0, I), instead of a point the decoder can lean on while c_a goes unused.
- ``posterior_sees_context``: q(c_a | A, R, c) with the decoder still seeing c.
- ``subset_decoding``: ``L_a`` also holds ``-sum_j log p(r_j | c_a', c, a_j) / n`` with c_a'
  drawn from the posterior of a random subset of size in {0, ..., n-1} (size 0: the prior):
  the rewards decoded as prediction decodes them, from few interactions or none.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch
from torch import Tensor, nn
from torch.distributions import Normal, kl_divergence

from learning.config import ModelConfig
from learning.interface import DoorModel
from learning.modules import (
    GaussianMLP,
    RewardHead,
    RewardScale,
    kl,
    masked_mean,
    mlp,
    normal,
    rsample,
    standard_normal,
)


class ActionModel(nn.Module):
    """q(c_a | A, R) and p(r | c_a, c, a); ``context_dim`` is the size of c (0: none)."""

    def __init__(self, cfg: ModelConfig, feature_dim: int, context_dim: int):
        super().__init__()
        self.ca_dim = cfg.ca_dim
        self.free_nats = cfg.free_nats
        self.subset_decoding = cfg.subset_decoding
        self.pair_encoder = mlp([feature_dim + 1, cfg.hidden, cfg.hidden])
        # With a context prior, c reaches the rewards only through c_a: p(c_a | c) replaces
        # N(0, I), the posterior is q(c_a | A, R, c), and the decoder does not see c.
        self.context_prior = (
            GaussianMLP([context_dim, cfg.hidden, cfg.ca_dim], cfg.latent_std_floor)
            if cfg.context_prior and context_dim
            else None
        )
        # q(c_a | A, R, c) when the posterior sees the context c: its aggregator gets c too.
        sees = cfg.posterior_sees_context or self.context_prior is not None
        self.posterior_context_dim = context_dim if sees else 0
        self.aggregator = GaussianMLP(
            [cfg.hidden + self.posterior_context_dim, cfg.hidden, cfg.ca_dim],
            cfg.latent_std_floor,
        )
        self.decoder_context_dim = 0 if self.context_prior is not None else context_dim
        self.decoder = RewardHead(
            cfg.ca_dim + self.decoder_context_dim + feature_dim, cfg.hidden, cfg.reward_std_floor
        )
        self.reward_scale = RewardScale()

    def prior(self, context: Tensor | None, like: Tensor) -> Normal:
        """p(c_a | c) with an image prior, else N(0, I); (B, ca_dim) for ``like`` (B, ...)."""
        if self.context_prior is not None:
            return self.context_prior(context)
        return standard_normal((like.shape[0], self.ca_dim), like)

    def posterior(
        self,
        features: Tensor,
        rewards: Tensor,
        mask: Tensor | None = None,
        context: Tensor | None = None,
    ) -> Normal:
        """q(c_a | pairs[, c]): features (B, k, F), normalised rewards (B, k), mask (B, k) or
        None, and c (B, context_dim) (used when the posterior sees the context).

        Rows with no (unmasked) pair get the prior (:meth:`prior`).
        """
        batch, k = rewards.shape
        prior = self.prior(context, features)
        if k == 0:
            return prior
        h = self.pair_encoder(torch.cat([features, rewards.unsqueeze(-1)], -1))
        pooled = masked_mean(h, mask)
        if self.posterior_context_dim:
            assert context is not None  # a posterior that reads the context is given it
            pooled = torch.cat([pooled, context], -1)
        q = self.aggregator(pooled)
        if mask is None:
            return q
        empty = ~mask.any(1, keepdim=True)
        return normal(
            torch.where(empty, prior.loc, q.loc), torch.where(empty, prior.scale, q.scale)
        )

    def decode(
        self, c_a: Tensor, context: Tensor | None, features: Tensor
    ) -> tuple[Tensor, Tensor]:
        """Normalised reward Normal (..., B, q) from c_a (..., B, ca_dim), c (B, c_dim) or None,
        and query features (B, q, F)."""
        lead = c_a.shape[:-2]
        n_query = features.shape[1]
        parts = [c_a.unsqueeze(-2).expand(*lead, -1, n_query, -1)]
        if context is not None and self.decoder_context_dim:
            parts.append(context.unsqueeze(1).expand(*lead, -1, n_query, -1))
        parts.append(features.expand(*lead, *features.shape))
        return self.decoder(torch.cat(parts, -1))

    def loss(
        self,
        features: Tensor,
        rewards: Tensor,
        context: Tensor | None,
        beta: float,
        generator: torch.Generator | None,
    ) -> tuple[Tensor, dict[str, Tensor]]:
        """Per-door ``L_a`` (B,) and its terms (per door): ``reward_nll`` [nats per reward],
        ``kl_ca`` and ``kl_subset`` [nats per door]. Rewards in metres, (B, n)."""
        batch, n = rewards.shape
        r = self.reward_scale.normalise(rewards)
        q_full = self.posterior(features, r, context=context)
        c_a = rsample(q_full, generator)
        loc, scale = self.decode(c_a, context, features)
        nll = -normal(loc, scale).log_prob(r).sum(1)
        kl_dims = kl_divergence(q_full, self.prior(context, features))
        kl_ca = kl_dims.sum(-1)
        charged = kl_dims.clamp_min(self.free_nats).sum(-1)  # free bits: no gradient below
        # A random subset (A', R') of random size in {1, ..., n}: the first `size` pairs of a
        # random permutation of each door's pairs.
        size = torch.randint(1, n + 1, (batch, 1), generator=generator, device=r.device)
        noise = torch.rand(batch, n, generator=generator, device=r.device)
        rank = noise.argsort(1).argsort(1)
        q_subset = self.posterior(features, r, rank < size, context)
        kl_subset = kl(q_subset, q_full)
        loss = (nll + beta * (charged + kl_subset)) / n
        terms = {"reward_nll": nll / n, "kl_ca": kl_ca, "kl_subset": kl_subset}
        if self.subset_decoding:
            # The rewards also decoded as prediction will decode them: from c_a drawn given
            # only a subset of random size in {0, ..., n - 1} (0: the prior).
            q_small = self.posterior(features, r, rank < size - 1, context)
            loc, scale = self.decode(rsample(q_small, generator), context, features)
            subset_nll = -normal(loc, scale).log_prob(r).sum(1)
            loss = loss + subset_nll / n
            terms["subset_nll"] = subset_nll / n
        return loss, terms

    def reward_distribution(
        self,
        context: Tensor | None,
        ctx_features: Tensor,
        ctx_rewards: Tensor,
        query_features: Tensor,
        n_samples: int,
        generator: torch.Generator | Sequence[torch.Generator] | None,
    ) -> tuple[Tensor, Tensor]:
        """Decoder Normals [m], each (n_samples, B, q), under draws c_a ~ q(c_a | context).

        One ``generator``: the same standard-normal draws for every door (so that a door's
        prediction does not depend on which other doors share its batch); one generator per
        door: each door's own draws (Thompson sampling, independent across doors).
        """
        q = self.posterior(ctx_features, self.reward_scale.normalise(ctx_rewards), context=context)
        device, dtype = q.loc.device, q.loc.dtype
        if isinstance(generator, Sequence):
            eps = torch.stack(
                [
                    torch.randn(n_samples, self.ca_dim, generator=g, device=device, dtype=dtype)
                    for g in generator
                ],
                1,
            )
        else:
            eps = torch.randn(
                n_samples, 1, self.ca_dim, generator=generator, device=device, dtype=dtype
            )
        loc, scale = self.decode(q.loc + q.scale * eps, context, query_features)
        return self.reward_scale.denormalise(loc, scale)


class RewardModel(DoorModel):
    """A model whose rewards come from an :class:`ActionModel` ``self.actions``: the reward
    scale, the batch-mean ``L_a`` and prediction are the action model's."""

    actions: ActionModel

    @property
    def reward_scale(self) -> RewardScale:
        return self.actions.reward_scale

    def mean_action_loss(
        self, batch: Any, context: Tensor | None, beta: float, generator: torch.Generator | None
    ) -> tuple[Tensor, dict[str, Tensor]]:
        """``L_a`` of the batch's (labeled) doors given their contexts, and its terms, each
        averaged over the doors."""
        loss, terms = self.actions.loss(batch.features, batch.rewards, context, beta, generator)
        return loss.mean(), {k: v.mean() for k, v in terms.items()}

    def reward_distribution(self, *inputs: Any) -> tuple[Tensor, Tensor]:
        """:meth:`ActionModel.reward_distribution` of (context, ctx_features, ctx_rewards,
        query_features, n_samples, generator)."""
        return self.actions.reward_distribution(*inputs)


class NeuralProcess(RewardModel):
    """``np``: the Neural Process alone, trained on labeled doors, blind to images."""

    name = "np"
    uses_images = False
    uses_params = False

    def __init__(self, cfg: ModelConfig, feature_dim: int):
        super().__init__()
        self.actions = ActionModel(cfg, feature_dim, context_dim=0)

    def context(self, images: Tensor | None) -> None:
        return None

    def loss(
        self, batch: Any, beta: float, generator: torch.Generator | None
    ) -> tuple[Tensor, dict[str, Tensor]]:
        """``L_a`` averaged over the batch's (all labeled) doors, and its terms."""
        return self.mean_action_loss(batch, None, beta, generator)
