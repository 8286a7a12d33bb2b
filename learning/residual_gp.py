"""A Gaussian process on what a reward model still gets wrong about one door.

Deployed on a new door, a latent NP conditions on the tries it made by mean-pooling them into
one latent: it barely moves its prediction at an action it has just seen fail (docs/learning.md,
"Deployment"), so a robot that trusts it tries the same radius again and again. Following CPP
(Moses et al., "Visual Prediction of Priors for Articulated Object Interaction", ICRA 2020),
:class:`ResidualGP` keeps the model as the prior and adds a Gaussian process on its residuals at
the door's tried actions:

* prior: ``r(a) = mu(a) + e(a)``, ``mu`` and ``s`` the model's predictive mean and std given
  the door's images and tries (``predict``; with ``conditioned=False`` its images only, as in
  CPP), ``e ~ GP(0, s(a) s(a') rho(a, a'))``;
* ``rho`` a squared-exponential correlation of actions: psi on the circle (chord length),
  radius and goal, each over its length scale (:class:`Kernel`);
* the tries' rewards observed with a noise of ``noise`` times the model's std there.

The posterior mean is ``mu(a) + k(a, A) K^-1 (R - mu(A))``: exact at a tried action up to the
noise, pulled towards the observed reward near it, the model's own prediction far from every
try; its std falls near the tries and stays the model's elsewhere, so untried radii keep their
uncertainty. ``predict`` and ``sample`` have the :class:`learning.interface.RewardPredictor`
signatures, so every strategy of :mod:`learning.adapt` uses it unchanged; ``sample`` draws a
joint function over a door's queries, independently for every door.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from doors.config_flags import POSITIVE
from learning.errors import InputError
from learning.predictor import door_seeds


@dataclass(frozen=True)
class Kernel:
    """Length scales of the residual's correlation between two actions, and the noise.

    The defaults follow the contact model of ``busybox`` doors: a radius off by about half the
    12 mm grasp tolerance changes the outcome; psi by a few degrees moves the rotation centre
    by a few millimetres at the handle's distance; the reward grows smoothly with the goal.
    """

    psi: float = 0.1
    """Length scale of psi [rad] along the circle (chord length between the two directions)."""
    radius: float = 0.006
    """Length scale of the radius [m]."""
    goal: float = 0.4
    """Length scale of the goal angle [rad]."""
    noise: float = 0.1
    """Std of a try's observation noise, as a fraction of the model's predictive std there
    (the simulator is deterministic; this is the model's misfit and numerical slack)."""

    def __post_init__(self) -> None:
        for name in ("psi", "radius", "goal"):
            if not getattr(self, name) > 0:
                raise InputError(f"Kernel.{name} must be positive, got {getattr(self, name)}")
        if not self.noise > 0:
            raise InputError(f"Kernel.noise must be positive, got {self.noise}")

    def correlation(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """rho (..., n, k) between raw actions a (..., n, 3) and b (..., k, 3)."""
        a = np.asarray(a, np.float64)[..., :, None, :]
        b = np.asarray(b, np.float64)[..., None, :, :]
        chord = 2.0 * np.sin(0.5 * (a[..., 0] - b[..., 0]))
        distance = (
            (chord / self.psi) ** 2
            + ((a[..., 1] - b[..., 1]) / self.radius) ** 2
            + ((a[..., 2] - b[..., 2]) / self.goal) ** 2
        )
        return np.exp(-0.5 * distance)


class ResidualGP:
    """``model`` (a :class:`learning.interface.RewardPredictor`) with a GP on its residuals."""

    def __init__(self, model: Any, kernel: Kernel | None = None, conditioned: bool = True):
        self.model = model
        self.kernel = kernel or Kernel()
        self.conditioned = conditioned
        """True: the prior is the model's prediction given the door's tries too; False: given
        its images only (CPP's form, ``--residual cpp``; docs/learning.md compares the two)."""

    def __getattr__(self, name: str) -> Any:
        # model_name, labeled, seed, config, ...: the wrapped model's.
        return getattr(self.model, name)

    def _posterior(
        self,
        images: np.ndarray | None,
        ctx_actions: np.ndarray,
        ctx_rewards: np.ndarray,
        query_actions: np.ndarray,
        params: Any,
        full_cov: bool,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Posterior mean (B, q) and covariance (B, q, q) (``full_cov``) or variance (B, q)."""
        ctx_actions = np.asarray(ctx_actions, np.float32)
        query_actions = np.asarray(query_actions, np.float32)
        k = ctx_actions.shape[1]
        both = np.concatenate([ctx_actions, query_actions], 1)
        seen = (
            (ctx_actions, ctx_rewards)
            if self.conditioned
            else (ctx_actions[:, :0], ctx_rewards[:, :0])
        )
        mean, std = self.model.predict(images, *seen, both, params=params)
        mean, std = mean.astype(np.float64), std.astype(np.float64)
        mean_q, std_q = mean[:, k:], std[:, k:]
        rho_qq = self.kernel.correlation(query_actions, query_actions) if full_cov else None
        prior = std_q[:, :, None] * std_q[:, None, :] * rho_qq if full_cov else std_q**2
        if k == 0:
            return mean_q, prior
        std_a = std[:, :k]
        k_aa = (
            std_a[:, :, None]
            * std_a[:, None, :]
            * self.kernel.correlation(ctx_actions, ctx_actions)
        )
        k_aa += np.eye(k) * (self.kernel.noise * std_a[:, :, None]) ** 2
        k_qa = (
            std_q[:, :, None]
            * std_a[:, None, :]
            * self.kernel.correlation(query_actions, ctx_actions)
        )
        residual = np.asarray(ctx_rewards, np.float64) - mean[:, :k]
        chol = np.linalg.cholesky(k_aa)
        # v = L^-1 K_aq, w = L^-1 residual: mean k_qa K^-1 r = v^T w, covariance prior - v^T v.
        v = _solve_lower(chol, np.swapaxes(k_qa, 1, 2))
        w = _solve_lower(chol, residual[:, :, None])[..., 0]
        post_mean = mean_q + np.einsum("bkq,bk->bq", v, w)
        if full_cov:
            return post_mean, prior - np.einsum("bkq,bkp->bqp", v, v)
        return post_mean, np.clip(prior - (v**2).sum(1), 0.0, None)

    def predict(
        self,
        images: np.ndarray | None,
        ctx_actions: np.ndarray,
        ctx_rewards: np.ndarray,
        query_actions: np.ndarray,
        params: Any = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Posterior mean and std [m] of the query actions' rewards, each (B, q)."""
        mean, var = self._posterior(
            images, ctx_actions, ctx_rewards, query_actions, params, full_cov=False
        )
        return mean.astype(np.float32), np.sqrt(var).astype(np.float32)

    def sample(
        self,
        images: np.ndarray | None,
        ctx_actions: np.ndarray,
        ctx_rewards: np.ndarray,
        query_actions: np.ndarray,
        n_samples: int,
        seed: int | Sequence[int] = 0,
        params: Any = None,
    ) -> np.ndarray:
        """Joint draws (n_samples, B, q) [m] of the reward function at each door's queries.

        ``seed``: one seed per door, or one int from which each row's is derived
        (:func:`learning.predictor.door_seeds`): a door's draw depends on its own seed only.
        """
        if n_samples < 1:
            raise InputError(f"n_samples {POSITIVE}, got {n_samples}")
        mean, cov = self._posterior(
            images, ctx_actions, ctx_rewards, query_actions, params, full_cov=True
        )
        batch, q = mean.shape
        seeds = door_seeds(seed, batch)
        # Jitter relative to each door's scale keeps the Cholesky factor defined when queries
        # (nearly) coincide.
        scale = np.maximum(np.einsum("bii->b", cov) / max(q, 1), 1e-12)
        cov = cov + np.eye(q) * (1e-6 * scale)[:, None, None]
        chol = _safe_cholesky(cov)
        eps = np.stack(
            [np.random.default_rng(s).standard_normal((q, n_samples)) for s in seeds]
        )  # (B, q, n)
        draws = mean[:, :, None] + chol @ eps
        return np.moveaxis(draws, -1, 0).astype(np.float32)


def _solve_lower(chol: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """L^-1 rhs for batched lower-triangular L (B, k, k) and rhs (B, k, n)."""
    # numpy has no batched triangular solve; a general solve of k <= ~100 is as cheap here.
    return np.linalg.solve(chol, rhs)


def _safe_cholesky(cov: np.ndarray) -> np.ndarray:
    """Cholesky factors of (B, q, q) covariances, through an eigendecomposition for any door
    whose factorisation fails (negative eigenvalues of round-off clipped to zero)."""
    try:
        return np.linalg.cholesky(cov)
    except np.linalg.LinAlgError:
        values, vectors = np.linalg.eigh(cov)
        return vectors * np.sqrt(np.clip(values, 0.0, None))[:, None, :]
