"""learning.modules / statistician / neural_process / ssnp: shapes, KLs, floors, gradients."""

from __future__ import annotations

import dataclasses
import math

import pytest
import torch
from learning_fakes import TINY
from torch.distributions import Normal

from learning.config import TrainConfig
from learning.data import Batch
from learning.models import build_model, model_class
from learning.modules import (
    Standardiser,
    block_mean,
    floored_std,
    kl,
    masked_mean,
    prepare_images,
)
from learning.predictor import predictive_moments
from learning.registry import REGISTRY, main_model, models
from learning.training.schedule import phases

F = 4  # planning.ActionSpace.feature_dim


def random_batch(n_doors=6, m=3, n=5, resolution=32, seed=0) -> Batch:
    g = torch.Generator().manual_seed(seed)
    labeled = torch.arange(n_doors) % 2 == 0
    rewards = torch.rand(n_doors, n, generator=g) * 0.2
    return Batch(
        features=torch.rand(n_doors, n, F, generator=g) * 2 - 1,
        rewards=torch.where(labeled[:, None], rewards, torch.nan),
        labeled=labeled,
        images=torch.randint(
            0, 256, (n_doors, m, resolution, resolution, 3), generator=g, dtype=torch.uint8
        ),
    )


def test_every_registered_model_has_its_class_and_trains_as_the_registry_says():
    assert models()[: len(REGISTRY)] == tuple(m.name for m in REGISTRY)
    for about in REGISTRY:
        assert model_class(about.name).name == about.name
        model = build_model(about.name, TINY, F, param_dim=3)
        assert model.name == about.name
        stages = phases(model, TrainConfig(model=about.name, finetune_epochs=7))
        expected = [("pretrain", about.epochs), ("finetune", 7)] if about.pretrains else None
        assert [(p.name, p.epochs) for p in stages] == (expected or [("train", about.epochs)])


def test_the_registry_names_one_main_model_the_paper_s_ssnp():
    # the ablation, the report's ablation figure and their titles take it from here
    assert [m.name for m in REGISTRY if m.main] == ["ssnp"] == [main_model()]


@pytest.mark.parametrize("name", ["ssnp", "np", "ns"])
@pytest.mark.parametrize("k", [0, 3])
def test_reward_distribution_shapes_with_and_without_context(name, k):
    model = build_model(name, TINY, F)
    batch = random_batch()
    context = model.context(batch.images)
    g = torch.Generator().manual_seed(0)
    loc, scale = model.reward_distribution(
        context, batch.features[:, :k], batch.rewards.nan_to_num()[:, :k], torch.rand(6, 7, F), 5, g
    )
    expected = (1 if name == "ns" else 5, 6, 7)
    assert loc.shape == scale.shape == expected
    assert torch.isfinite(loc).all() and (scale > 0).all()


def test_empty_context_gives_the_prior():
    model = build_model("np", TINY, F)
    q = model.actions.posterior(torch.zeros(3, 0, F), torch.zeros(3, 0))
    assert torch.equal(q.loc, torch.zeros(3, TINY.ca_dim))
    assert torch.equal(q.scale, torch.ones(3, TINY.ca_dim))
    # A masked-out row is the same as an empty set; other rows are untouched.
    features, rewards = torch.rand(3, 4, F), torch.rand(3, 4)
    mask = torch.tensor([[True] * 4, [False] * 4, [True, False, False, False]])
    q = model.actions.posterior(features, rewards, mask)
    assert torch.equal(q.loc[1], torch.zeros(TINY.ca_dim))
    full = model.actions.posterior(features[:1], rewards[:1])
    assert torch.allclose(q.loc[0], full.loc[0])
    single = model.actions.posterior(features[2:, :1], rewards[2:, :1])
    assert torch.allclose(q.loc[2], single.loc[0], atol=1e-6)


def test_kl_terms_are_non_negative_and_zero_for_equal_distributions():
    torch.manual_seed(0)
    model = build_model("ssnp", TINY, F)
    _, terms = model.loss(random_batch(), beta=1.0, generator=torch.Generator().manual_seed(1))
    for name in ("kl_z", "kl_c", "kl_ca", "kl_subset"):
        assert terms[name] >= 0, name
    q = Normal(torch.randn(5, 3), torch.rand(5, 3) + 0.1)
    assert torch.allclose(kl(q, q), torch.zeros(5), atol=1e-6)
    p = Normal(torch.zeros(3), torch.ones(3))
    samples = q.sample((20000,))
    monte_carlo = (q.log_prob(samples) - p.log_prob(samples)).sum(-1).mean(0)
    assert torch.allclose(kl(q, p), monte_carlo, rtol=0.1, atol=0.05)


def test_std_floors_hold_for_extreme_raw_values():
    raw = torch.tensor([-1e4, -10.0, 0.0, 10.0])
    std = floored_std(raw, 0.1)
    assert (std >= 0.1).all() and torch.isclose(std[0], torch.tensor(0.1))
    model = build_model("np", TINY, F)
    model.reward_scale.std.fill_(0.05)
    with torch.no_grad():
        model.actions.decoder.net[-1].bias.fill_(-1e4)
    _, scale = model.reward_distribution(
        None, torch.zeros(2, 0, F), torch.zeros(2, 0), torch.rand(2, 3, F), 2, None
    )
    assert torch.allclose(scale, torch.full_like(scale, TINY.reward_std_floor * 0.05))


def test_pixel_nll_is_the_normal_likelihood_at_the_maximum_likelihood_std():
    model = build_model("ssnp", TINY, F).statistician
    x, mean = torch.rand(4, 3, 16, 16), torch.rand(4, 3, 16, 16)
    std = (x - mean).square().mean((0, 2, 3)).sqrt().view(3, 1, 1)
    expected = -Normal(mean, std.expand_as(mean)).log_prob(x).flatten(1).sum(1)
    assert torch.allclose(model._pixel_nll(x, mean), expected, rtol=1e-5)
    # A perfect reconstruction is charged at the floor, not at zero variance.
    floor = TINY.pixel_std_floor
    perfect = model._pixel_nll(x, x)
    assert torch.allclose(
        perfect, torch.full((4,), 16 * 16 * 3 * math.log(floor * math.sqrt(2 * math.pi)))
    )


def test_prepare_images_averages_pixel_blocks():
    images = torch.randint(0, 256, (2, 3, 8, 8, 3), dtype=torch.uint8)
    x = prepare_images(images, 4)
    assert x.shape == (2, 3, 3, 4, 4)
    block = images[1, 2, 2:4, 4:6, 0].float().mean() / 255
    assert torch.isclose(x[1, 2, 0, 1, 2], block)
    assert prepare_images(images, 8).max() <= 1.0


@pytest.mark.parametrize("factor", [2, 3, 4])
def test_block_mean_is_avg_pool2d_to_the_bit(factor):
    images = torch.randint(0, 256, (5, 3, 12 * factor, 12 * factor)).float()
    pooled = block_mean(images, factor)
    assert torch.equal(pooled, torch.nn.functional.avg_pool2d(images, factor))
    channels_last = images.contiguous(memory_format=torch.channels_last)  # the stored layout
    assert torch.equal(block_mean(channels_last, factor), pooled)


def test_masked_mean_ignores_masked_rows():
    x = torch.tensor([[[1.0], [3.0], [100.0]]])
    assert masked_mean(x, torch.tensor([[True, True, False]])).item() == 2.0
    assert masked_mean(x, torch.tensor([[False, False, False]])).item() == 0.0


def _encoder_grad_norm(model) -> float:
    grads = [p.grad for p in model.statistician.encoder.parameters()]
    return math.sqrt(sum(float(g.square().sum()) for g in grads if g is not None))


def test_the_standardiser_fits_each_entry_on_its_known_values():
    values = torch.tensor([[1.0, 5.0, 2.0], [3.0, float("nan"), 2.0], [5.0, 7.0, float("nan")]])
    scale = Standardiser(3)
    scale.fit(values)
    assert scale.mean.tolist() == pytest.approx([3.0, 6.0, 2.0])
    # the sample std of (1, 3, 5) and of (5, 7); an entry that never varies keeps spread 1
    assert scale.std.tolist() == pytest.approx([2.0, 2**0.5, 1.0])
    full = values[:, :1].repeat(1, 3)
    scale.fit(full)
    assert torch.equal(scale.mean, full.mean(0)) and torch.equal(scale.std, full.std(0))


def test_ssnp_reward_loss_reaches_the_image_encoder():
    model = build_model("ssnp", TINY, F)
    batch = random_batch()
    labeled = batch.labeled
    context = model.context(batch.images[labeled])
    loss, _ = model.actions.loss(
        batch.features[labeled],
        batch.rewards[labeled],
        context,
        1.0,
        torch.Generator().manual_seed(0),
    )
    loss.sum().backward()
    assert _encoder_grad_norm(model) > 0


def test_ns_finetuning_loss_does_not_reach_the_image_encoder():
    model = build_model("ns", TINY, F)
    batch = random_batch()
    labeled = batch.select(torch.nonzero(batch.labeled).flatten())
    with torch.no_grad():  # as train.py precomputes it with the statistician frozen
        context = model.context(labeled.images)
    loss, _ = model.finetune_loss(
        Batch(labeled.features, labeled.rewards, labeled.labeled, context=context), 1.0, None
    )
    loss.backward()
    assert _encoder_grad_norm(model) == 0
    assert all(p.grad is not None for p in model.head.parameters())


def test_predictive_moments_combine_the_draws():
    model = build_model("np", TINY, F)
    args = (None, torch.rand(2, 3, F), torch.rand(2, 3), torch.rand(2, 4, F))
    loc, scale = model.reward_distribution(*args, 6, torch.Generator().manual_seed(3))
    mean, std = predictive_moments(model, *args, 6, torch.Generator().manual_seed(3))
    assert torch.allclose(mean, loc.mean(0))
    assert torch.allclose(
        std.square(), scale.square().mean(0) + loc.var(0, unbiased=False), atol=1e-6
    )


def test_free_bits_charge_the_action_kl_only_above_the_threshold():
    batch = random_batch()
    labeled = batch.select(torch.nonzero(batch.labeled).flatten())
    n = labeled.rewards.shape[1]
    for free in (0.0, 50.0):
        cfg = dataclasses.replace(TINY, free_nats=free, subset_decoding=True)
        model = build_model("np", cfg, F)
        g = torch.Generator().manual_seed(0)
        loss, terms = model.actions.loss(labeled.features, labeled.rewards, None, 1.0, g)
        if free:  # every dimension is below 50 nats, so each is charged exactly 50
            assert (terms["kl_ca"] < free).all()
            charged = free * cfg.ca_dim
        else:
            charged = terms["kl_ca"]
        expected = terms["reward_nll"] + terms["subset_nll"] + (charged + terms["kl_subset"]) / n
        assert torch.allclose(loss, expected, atol=1e-5)


def test_subset_decoding_adds_the_few_pair_nll_only_when_configured():
    batch = random_batch()
    labeled = batch.select(torch.nonzero(batch.labeled).flatten())
    for on in (True, False):
        model = build_model("np", dataclasses.replace(TINY, subset_decoding=on), F)
        g = torch.Generator().manual_seed(0)
        loss, terms = model.actions.loss(labeled.features, labeled.rewards, None, 1.0, g)
        assert ("subset_nll" in terms) == on


def test_a_context_prior_is_the_prediction_without_pairs_and_the_decoder_ignores_c():
    cfg = dataclasses.replace(TINY, context_prior=True)
    model = build_model("ssnp", cfg, F).actions
    context = torch.randn(3, cfg.c_dim)
    features = torch.randn(3, 4, F)
    prior = model.prior(context, features)
    empty = model.posterior(features[:, :0], torch.zeros(3, 0), context=context)
    assert torch.equal(empty.loc, prior.loc) and not torch.allclose(prior.loc[0], prior.loc[1])
    c_a = torch.randn(3, cfg.ca_dim)
    a = model.decode(c_a, context, features)[0]
    b = model.decode(c_a, context + 5.0, features)[0]
    assert torch.equal(a, b)  # c reaches the rewards only through c_a
