"""Blocks shared by the three models: MLPs, Gaussian heads with std floors, image codecs.

Every standard deviation a model outputs is ``floor + (1 - floor) * softplus(raw)``: bounded
away from zero (so neither a posterior nor a likelihood can collapse to a point, which would
make KL terms or NLLs blow up), and close to 1 at initialisation, the prior's scale.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import Tensor, nn
from torch.distributions import Normal, kl_divergence
from torch.nn.functional import conv2d, interpolate, softplus


def mlp(sizes: Sequence[int]) -> nn.Sequential:
    """Linear layers of the given sizes with SiLU between them (none after the last)."""
    layers: list[nn.Module] = []
    for i, (d_in, d_out) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
        if i:
            layers.append(nn.SiLU())
        layers.append(nn.Linear(d_in, d_out))
    return nn.Sequential(*layers)


def floored_std(raw: Tensor, floor: float) -> Tensor:
    """A standard deviation >= ``floor`` from an unconstrained value."""
    return floor + (1.0 - floor) * softplus(raw)


def normal(loc: Tensor, scale: Tensor) -> Normal:
    return Normal(loc, scale, validate_args=False)


def standard_normal(shape: Sequence[int], like: Tensor) -> Normal:
    """The N(0, I) prior, shaped ``shape``, on ``like``'s device and dtype."""
    zeros = like.new_zeros(shape)
    return normal(zeros, torch.ones_like(zeros))


def kl(q: Normal, p: Normal) -> Tensor:
    """KL(q || p) of diagonal Normals [nats], summed over the last (latent) dimension."""
    return kl_divergence(q, p).sum(-1)


def rsample(q: Normal, generator: torch.Generator | None) -> Tensor:
    """A reparameterised draw from ``q`` using ``generator`` (so runs are reproducible)."""
    eps = torch.randn(q.loc.shape, generator=generator, device=q.loc.device, dtype=q.loc.dtype)
    return q.loc + q.scale * eps


class GaussianMLP(nn.Module):
    """An MLP whose output is a diagonal Normal of size ``sizes[-1]`` with a floored std."""

    def __init__(self, sizes: Sequence[int], floor: float):
        super().__init__()
        self.net = mlp([*sizes[:-1], 2 * sizes[-1]])
        self.floor = floor

    def forward(self, x: Tensor) -> Normal:
        loc, raw = self.net(x).chunk(2, dim=-1)
        return normal(loc, floored_std(raw, self.floor))


class RewardHead(nn.Module):
    """MLP from concatenated inputs to a Normal over one reward (in normalised units)."""

    def __init__(self, d_in: int, hidden: int, floor: float):
        super().__init__()
        self.net = mlp([d_in, hidden, hidden, 2])
        self.floor = floor

    def forward(self, x: Tensor) -> tuple[Tensor, Tensor]:
        loc, raw = self.net(x).unbind(-1)
        return loc, floored_std(raw, self.floor)

    def of_queries(self, context: Tensor | None, features: Tensor) -> tuple[Tensor, Tensor]:
        """The Normal over each query's reward, (B, q) each, from the queries' features
        (B, q, F) beside the door's context (B, C) (none: the features alone)."""
        if context is None:
            return self(features)
        c = context.unsqueeze(1).expand(-1, features.shape[1], -1)
        return self(torch.cat([c, features], -1))

    def nll(
        self, context: Tensor | None, features: Tensor, rewards: Tensor
    ) -> tuple[Tensor, dict[str, Tensor]]:
        """The mean negative log-likelihood of ``rewards`` (B, q, normalised units) under
        :meth:`of_queries`, and its term (``reward_nll``)."""
        loc, scale = self.of_queries(context, features)
        nll = -normal(loc, scale).log_prob(rewards)
        return nll.mean(), {"reward_nll": nll.mean()}


class Standardiser(nn.Module):
    """Affine map of vectors (..., dim) to zero mean and unit spread per entry (buffers).

    Fitted once on training values and saved with the model; an entry that never varies
    (spread 0) maps to 0. NaN entries (a field an item's kind lacks) are left out of the fit.
    """

    mean: Tensor
    std: Tensor

    def __init__(self, dim: int) -> None:
        super().__init__()
        self.register_buffer("mean", torch.zeros(dim))
        self.register_buffer("std", torch.ones(dim))

    def fit(self, values: Tensor) -> None:
        known = ~torch.isnan(values)
        if bool(known.all()):
            mean = values.mean(0)
            spread = values.std(0) if len(values) > 1 else torch.zeros_like(self.std)
        else:
            count = known.sum(0)
            mean = values.nan_to_num(0.0).sum(0) / count.clamp_min(1)
            square = torch.where(known, values - mean, torch.zeros_like(values)).square().sum(0)
            spread = (square / (count - 1).clamp_min(1)).sqrt() * (count > 1)
        self.mean.copy_(mean)
        self.std.copy_(torch.where(spread > 0, spread, torch.ones_like(spread)))

    def normalise(self, values: Tensor) -> Tensor:
        return (values - self.mean) / self.std


class RewardScale(nn.Module):
    """Affine map between rewards [m] and the unit-scale values the networks work in.

    The mean and std of the labeled training rewards are set once before training and saved
    with the model (buffers), so a loaded model predicts in metres.
    """

    mean: Tensor
    std: Tensor

    def __init__(self) -> None:
        super().__init__()
        self.register_buffer("mean", torch.zeros(()))
        self.register_buffer("std", torch.ones(()))

    def fit(self, rewards: Tensor) -> None:
        self.mean.fill_(rewards.mean())
        self.std.fill_(rewards.std().clamp_min(1e-6) if rewards.numel() > 1 else 1.0)

    def normalise(self, rewards: Tensor) -> Tensor:
        return (rewards - self.mean) / self.std

    def denormalise(self, loc: Tensor, scale: Tensor) -> tuple[Tensor, Tensor]:
        return loc * self.std + self.mean, scale * self.std


def masked_mean(x: Tensor, mask: Tensor | None) -> Tensor:
    """Mean of ``x`` (B, k, D) over k where ``mask`` (B, k) is True; 0 for an empty row."""
    if mask is None:
        return x.mean(1)
    weights = mask.to(x.dtype).unsqueeze(-1)
    return (x * weights).sum(1) / weights.sum(1).clamp_min(1.0)


def prepare_images(images: Tensor, size: int) -> Tensor:
    """uint8 images (..., H, W, 3) -> float (..., 3, size, size) in [0, 1].

    Integer downsampling factors average pixel blocks (area); other sizes are resampled
    bilinearly with antialiasing.
    """
    lead = images.shape[:-3]
    x = images.reshape(-1, *images.shape[-3:]).permute(0, 3, 1, 2).float()
    height, width = x.shape[-2:]
    if (height, width) != (size, size):
        if height == width and height % size == 0:
            x = block_mean(x, height // size)
        else:
            x = interpolate(x, size=(size, size), mode="bilinear", antialias=True)
    return x.mul_(1.0 / 255.0).reshape(*lead, 3, size, size)


def block_mean(x: Tensor, factor: int) -> Tensor:
    """The mean of each ``factor`` x ``factor`` pixel block of integer-valued images (N, C, H,
    W): ``avg_pool2d(x, factor)`` to the bit (sums of integers are exact in any order), as a
    per-channel convolution with a kernel of ones, faster on CPU (docs/benchmarks.md)."""
    ones = x.new_ones(x.shape[1], 1, factor, factor)
    return conv2d(x, ones, stride=factor, groups=x.shape[1]).div_(factor * factor)


class ImageEncoder(nn.Module):
    """Stride-2 4x4 convolutions then a linear layer: (N, 3, s, s) -> (N, hidden)."""

    def __init__(self, channels: Sequence[int], size: int, hidden: int):
        super().__init__()
        layers: list[nn.Module] = []
        c_in = 3
        for c_out in channels:
            layers += [nn.Conv2d(c_in, c_out, 4, stride=2, padding=1), nn.SiLU()]
            c_in = c_out
        side = size // 2 ** len(channels)
        layers += [nn.Flatten(), nn.Linear(c_in * side * side, hidden), nn.SiLU()]
        self.net = nn.Sequential(*layers)

    def forward(self, x: Tensor) -> Tensor:
        return self.net(x)


def coordinate_channels(x: Tensor) -> Tensor:
    """``x`` (N, C, H, W) with two more channels: the pixel's column and row in [-1, 1]
    (CoordConv, Liu et al., 2018), so convolutions can tell where in the image they are."""
    n, _, height, width = x.shape
    rows = torch.linspace(-1.0, 1.0, height, device=x.device, dtype=x.dtype)
    cols = torch.linspace(-1.0, 1.0, width, device=x.device, dtype=x.dtype)
    grid_y, grid_x = torch.meshgrid(rows, cols, indexing="ij")
    coords = torch.stack([grid_x, grid_y]).expand(n, -1, -1, -1)
    return torch.cat([x, coords], 1)


class SpatialSoftmax(nn.Module):
    """Feature maps (N, K, H, W) -> keypoints (N, 2K): the expected (x, y) in [-1, 1] of each
    map's softmax over pixels (Levine et al., 2016; robomimic's ``SpatialSoftmax``), with a
    learned temperature."""

    def __init__(self) -> None:
        super().__init__()
        self.log_temperature = nn.Parameter(torch.zeros(()))

    def forward(self, maps: Tensor) -> Tensor:
        n, k, height, width = maps.shape
        weights = torch.softmax(maps.flatten(2) / self.log_temperature.exp(), -1)
        weights = weights.view(n, k, height, width)
        cols = torch.linspace(-1.0, 1.0, width, device=maps.device, dtype=maps.dtype)
        rows = torch.linspace(-1.0, 1.0, height, device=maps.device, dtype=maps.dtype)
        x = (weights.sum(2) * cols).sum(-1)
        y = (weights.sum(3) * rows).sum(-1)
        return torch.cat([x, y], -1)


class KeypointEncoder(nn.Module):
    """An encoder that localises: (N, 3, s, s) -> (N, hidden).

    CoordConv input, stride-2 4x4 convolutions for all but the last of ``channels`` and a
    stride-1 3x3 one for the last (a map of side s / 2**(len - 1)), then ``keypoints``
    spatial-softmax keypoints of that map together with its channel means (what is there)
    and a linear layer. Where the hinge, the leaf's edge and the handle are is what the
    reward depends on; the keypoints carry it as coordinates instead of leaving it to be
    untangled from a flattened map.
    """

    def __init__(self, channels: Sequence[int], size: int, hidden: int, keypoints: int):
        super().__init__()
        layers: list[nn.Module] = []
        c_in = 5
        for i, c_out in enumerate(channels):
            last = i == len(channels) - 1
            conv = nn.Conv2d(c_in, c_out, 3, 1, 1) if last else nn.Conv2d(c_in, c_out, 4, 2, 1)
            layers += [conv, nn.SiLU()]
            c_in = c_out
        self.features = nn.Sequential(*layers)
        self.keypoint_maps = nn.Conv2d(c_in, keypoints, 1)
        self.keypoints = SpatialSoftmax()
        self.out = nn.Sequential(nn.Linear(2 * keypoints + c_in, hidden), nn.SiLU())

    def forward(self, x: Tensor) -> Tensor:
        maps = self.features(coordinate_channels(x))
        keypoints = self.keypoints(self.keypoint_maps(maps))
        return self.out(torch.cat([keypoints, maps.mean((2, 3))], -1))


ENCODERS = ("conv", "keypoints")


def image_encoder(
    kind: str, channels: Sequence[int], size: int, hidden: int, keypoints: int
) -> ImageEncoder | KeypointEncoder:
    """The image encoder block named ``kind`` (one of ENCODERS)."""
    if kind == "conv":
        return ImageEncoder(channels, size, hidden)
    return KeypointEncoder(channels, size, hidden, keypoints)


class ImageDecoder(nn.Module):
    """Mirror of :class:`ImageEncoder`: (N, d_in) -> pixel means (N, 3, s, s) in (0, 1)."""

    def __init__(self, d_in: int, channels: Sequence[int], size: int, hidden: int):
        super().__init__()
        side = size // 2 ** len(channels)
        reversed_channels = list(reversed(channels))
        layers: list[nn.Module] = [
            nn.Linear(d_in, hidden),
            nn.SiLU(),
            nn.Linear(hidden, reversed_channels[0] * side * side),
            nn.SiLU(),
            nn.Unflatten(1, (reversed_channels[0], side, side)),
        ]
        outs = [*reversed_channels[1:], 3]
        for i, (c_in, c_out) in enumerate(zip(reversed_channels, outs, strict=True)):
            layers.append(nn.ConvTranspose2d(c_in, c_out, 4, stride=2, padding=1))
            if i < len(outs) - 1:
                layers.append(nn.SiLU())
        self.net = nn.Sequential(*layers)

    def forward(self, x: Tensor) -> Tensor:
        return torch.sigmoid(self.net(x))
