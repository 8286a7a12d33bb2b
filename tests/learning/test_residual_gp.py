"""learning.residual_gp: the GP on a model's residuals at a door's tried actions."""

from __future__ import annotations

import numpy as np
import pytest

from learning.errors import InputError
from learning.residual_gp import Kernel, ResidualGP


class LinearModel:
    """A stand-in model: mean 0.1 + radius, std 0.05 everywhere, blind to its context."""

    model_name, labeled, seed, config = "linear", 0.1, 0, {}

    def predict(self, images, ctx_actions, ctx_rewards, query_actions, params=None):
        query_actions = np.asarray(query_actions)
        mean = 0.1 + query_actions[..., 1]
        return mean.astype(np.float32), np.full(mean.shape, 0.05, np.float32)


def actions(*radii, psi=np.pi, goal=2.2):
    return np.array([[[psi, r, goal] for r in radii]], np.float32)


def test_kernel_is_one_on_the_diagonal_and_falls_with_each_coordinate():
    kernel = Kernel(psi=0.1, radius=0.006, goal=0.4)
    a = np.array([[np.pi, 0.08, 2.2]])
    assert kernel.correlation(a, a)[0, 0] == pytest.approx(1.0)
    for shift, scale in ((np.array([0.1, 0, 0]), 0.1), (np.array([0, 0.006, 0]), 0.006)):
        rho = kernel.correlation(a, a + shift)[0, 0]
        assert rho == pytest.approx(np.exp(-0.5 * (np.linalg.norm(shift) / scale) ** 2), rel=0.01)
    # psi wraps around the circle: 0 and 2 pi are the same direction.
    b = np.array([[0.0, 0.08, 2.2]])
    assert kernel.correlation(b, b + [2 * np.pi, 0, 0])[0, 0] == pytest.approx(1.0)


@pytest.mark.parametrize("field", ["psi", "radius", "goal", "noise"])
def test_kernel_refuses_non_positive_scales(field):
    with pytest.raises(InputError, match=field):
        Kernel(**{field: 0.0})


def test_without_tries_the_prediction_is_the_models():
    gp = ResidualGP(LinearModel())
    query = actions(0.05, 0.08, 0.12)
    mean, std = gp.predict(None, np.zeros((1, 0, 3)), np.zeros((1, 0)), query)
    assert mean == pytest.approx(0.1 + query[..., 1], abs=1e-6)
    assert std == pytest.approx(0.05)


def test_a_failed_try_is_believed_there_and_forgotten_far_away():
    gp = ResidualGP(LinearModel(), Kernel(noise=0.05))
    tried, observed = actions(0.08), np.array([[0.01]])  # the model expected 0.18
    query = actions(0.08, 0.083, 0.14)  # the same radius, 0.5 length scales away, 10 away
    mean, std = gp.predict(None, tried, observed, query)
    assert mean[0, 0] == pytest.approx(0.01, abs=0.002)
    assert std[0, 0] < 0.1 * 0.05
    assert 0.01 < mean[0, 1] < 0.1 + 0.083  # pulled towards the failure, not all the way
    assert mean[0, 2] == pytest.approx(0.1 + 0.14, abs=1e-6)
    assert std[0, 2] == pytest.approx(0.05, rel=1e-4)


def test_posterior_equals_a_dense_gp_computed_directly():
    rng = np.random.default_rng(0)
    kernel = Kernel(psi=0.3, radius=0.02, goal=0.5, noise=0.2)
    tried = np.stack([rng.uniform(0, 6, 5), rng.uniform(0.04, 0.14, 5), rng.uniform(1.5, 2.5, 5)])
    tried = tried.T[None].astype(np.float32)
    observed = rng.uniform(0, 0.2, (1, 5))
    query = actions(0.05, 0.09, 0.13, psi=0.1)
    mean, std = ResidualGP(LinearModel(), kernel).predict(None, tried, observed, query)

    def k(a, b):
        out = np.zeros((len(a), len(b)))
        for i, x in enumerate(a):
            for j, y in enumerate(b):
                d = [2 * np.sin((x[0] - y[0]) / 2) / 0.3, (x[1] - y[1]) / 0.02, (x[2] - y[2]) / 0.5]
                out[i, j] = 0.05**2 * np.exp(-0.5 * np.dot(d, d))
        return out

    a, q = tried[0].astype(np.float64), query[0].astype(np.float64)
    gram = k(a, a) + np.eye(5) * (0.2 * 0.05) ** 2
    weights = np.linalg.inv(gram)
    expected = 0.1 + q[:, 1] + k(q, a) @ weights @ (observed[0] - (0.1 + a[:, 1]))
    expected_var = np.diag(k(q, q) - k(q, a) @ weights @ k(a, q))
    assert mean[0] == pytest.approx(expected, abs=1e-6)
    assert std[0] == pytest.approx(np.sqrt(expected_var), rel=1e-4)


def test_draws_have_the_posterior_moments():
    gp = ResidualGP(LinearModel(), Kernel(noise=0.05))
    tried, observed = actions(0.08), np.array([[0.01]])
    query = actions(0.102, 0.08, 0.1, 0.12)
    draws = gp.sample(None, tried, observed, query, 4000, seed=1)
    mean, std = gp.predict(None, tried, observed, query)
    assert draws.shape == (4000, 1, 4)
    assert draws.mean(0) == pytest.approx(mean, abs=3e-3)
    assert draws.std(0) == pytest.approx(std, rel=0.08, abs=5e-4)
    # Joint, not independent: the queries 0.1 and 0.12 (3 length scales apart) are correlated
    # little, 0.1 and 0.102 a lot.
    assert np.corrcoef(draws[:, 0, 2], draws[:, 0, 3])[0, 1] < 0.1
    assert np.corrcoef(draws[:, 0, 0], draws[:, 0, 2])[0, 1] > 0.8


def test_each_door_draws_independently_of_its_batch():
    gp = ResidualGP(LinearModel())
    empty_a, empty_r = np.zeros((2, 0, 3)), np.zeros((2, 0))
    query = np.repeat(actions(0.05, 0.08, 0.12), 2, axis=0)
    both = gp.sample(None, empty_a, empty_r, query, 3, seed=[11, 12])
    assert not np.allclose(both[:, 0], both[:, 1])  # identical doors, different draws
    alone = gp.sample(None, empty_a[:1], empty_r[:1], query[:1], 3, seed=[12])
    assert both[:, 1] == pytest.approx(alone[:, 0])
    with pytest.raises(InputError, match="one per door"):
        gp.sample(None, empty_a, empty_r, query, 3, seed=[1, 2, 3])


def test_the_wrapper_reports_the_models_identity():
    gp = ResidualGP(LinearModel())
    assert (gp.model_name, gp.labeled, gp.seed) == ("linear", 0.1, 0)


class ContextModel(LinearModel):
    """Predicts the mean of its context's rewards everywhere once it has one, else 0.2."""

    def predict(self, images, ctx_actions, ctx_rewards, query_actions, params=None):
        mean, std = super().predict(images, ctx_actions, ctx_rewards, query_actions)
        level = np.mean(ctx_rewards, axis=1, keepdims=True) if np.size(ctx_rewards) else 0.2
        return np.broadcast_to(level, mean.shape).astype(np.float32), std


def test_the_prior_is_conditioned_on_the_tries_or_on_the_images_only():
    tried, observed, far = actions(0.08), np.array([[0.05]]), actions(0.14)
    conditioned = ResidualGP(ContextModel()).predict(None, tried, observed, far)[0]
    images_only = ResidualGP(ContextModel(), conditioned=False).predict(None, tried, observed, far)
    assert conditioned[0, 0] == pytest.approx(0.05) and images_only[0][0, 0] == pytest.approx(0.2)
