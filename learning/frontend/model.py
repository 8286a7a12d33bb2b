"""The geometry front-end's networks: keypoints in each view, then the door's geometry.

Two blocks, trained one after the other (learning/frontend/train.py) on the renderer's labels:

- :class:`KeypointNet`: one view (3, 64, 64) -> a heatmap per keypoint of
  :data:`doors.data.keypoints.KEYPOINTS` on a 32 x 32 grid, read out with a soft-argmax
  (integral regression, Sun et al., ECCV 2018): the expected pixel under the map's softmax, which
  is differentiable and places a point to a fraction of a grid cell. It also gives each
  keypoint's spread under that softmax and a visibility logit. Dilated convolutions (1, 2, 4, 8)
  give it a receptive field of the whole leaf: the hinge has no mark of its own, so telling the
  hinge edge from the free edge takes seeing where the handle is.
- :class:`GeometryHead`: the views' keypoint readings (a set of any size) -> a diagonal Gaussian
  over the door's standardised geometry (:data:`GEOMETRY`): a per-view MLP, then the mean and the
  maximum over the views, then an MLP (Deep Sets; Zaheer et al., 2017).

The architecture's sizes are ``FrontEndConfig``'s ``channels`` (the keypoint net's width),
``dilated_layers`` (its dilated convolutions, dilations 1, 2, 4, ...) and ``hidden`` (the head's
width), defaults :data:`CHANNELS`, :data:`DILATED_LAYERS` and :data:`HIDDEN`;
:meth:`FrontEnd.for_state` reads all three back off a trained front-end's weights, so they load
without a configuration of their own.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import torch
from torch import Tensor, nn

from doors.data.keypoints import KEYPOINTS
from doors.data.store import KIND
from learning.modules import Standardiser, coordinate_channels, floored_std, mlp

IMAGE_SIZE = 64
"""The side of the images the front-end reads [pixels] (the store's default resolution)."""
GRID = 32
"""The side of the heatmaps (one cell is 2 x 2 image pixels)."""
CHANNELS = 32
"""The keypoint net's default width (feature channels): the varied look underfits at 16, which
read the fixed look well (the measurements: docs/results/renderers_varied/README.md)."""
HIDDEN = 128
"""The geometry head's default width (its MLPs' hidden units)."""
DILATED_LAYERS = 4
"""The keypoint net's default number of dilated convolutions (dilations 1, 2, 4, 8: a receptive
field of the whole leaf)."""
GEOMETRY = (
    "width",
    "height",
    "hinge_side",
    "handle_offset",
    "handle_height",
    "door_x",
    "door_z",
    "board_width",
    "board_height",
    "opening_limit",
)
"""The door parameters the head reads (the store's ``params/<field>``; ``hinge_side`` 0 left, 1
right): what a view shows. Damping, friction, densities, thicknesses and the handle's length,
standoff and radius leave no trace a 64 px view can resolve, so the head is not asked for them."""
SLIDER_GEOMETRY = (
    KIND,
    "travel",
    "axis_cos2",
    "axis_sin2",
    "rest_fraction",
    "track_x",
    "track_z",
)
"""What the head reads besides :data:`GEOMETRY` on a store with sliders: the item's kind (the
store's ``kind``, 0 door, 1 slider) and a slider's travel, rest and track centre (its
``params/<field>``) and the direction of its track as ``cos 2a`` and ``sin 2a`` of its
``axis_angle`` a: a view shows the track's line, whose two directions a and a + π look alike.
An item's entry of a field its kind lacks is NaN in the targets and not trained on."""
MIXED_GEOMETRY = GEOMETRY + SLIDER_GEOMETRY
"""The head's geometry on a store with sliders; on a store of doors it is :data:`GEOMETRY`."""


def geometry_names(doors_only: bool) -> tuple[str, ...]:
    """The geometry a front-end reads off a store of doors alone (``GenerateConfig.doors_only``),
    :data:`GEOMETRY`, or off a store with sliders, :data:`MIXED_GEOMETRY`."""
    return GEOMETRY if doors_only else MIXED_GEOMETRY


def _geometry_of_width(width: int) -> tuple[str, ...]:
    for names in (GEOMETRY, MIXED_GEOMETRY):
        if len(names) == width:
            return names
    raise ValueError(f"no front-end geometry has {width} entries")


def view_features(channels: int) -> int:
    """The size of a view's descriptor: each keypoint's (column, row) in [-1, 1] and its
    heatmap's spread (in grid cells / GRID), its visibility probability, and the ``channels``
    channel means of the last feature map."""
    return 5 * len(KEYPOINTS) + channels


def as_float_images(images: Tensor) -> Tensor:
    """uint8 (N, 64, 64, 3) -> float (N, 3, 64, 64) in [0, 1]."""
    return images.permute(0, 3, 1, 2).float().mul_(1.0 / 255.0)


@dataclass(frozen=True)
class ViewReadings:
    """What :class:`KeypointNet` reads off views (N of them)."""

    pixels: Tensor
    """(N, K, 2) expected (column, row) of each keypoint, in image pixels (0 .. 64)."""
    spread: Tensor
    """(N, K, 2) standard deviation of each keypoint's heatmap softmax, in image pixels."""
    visible_logit: Tensor
    """(N, K) logit of each keypoint being visible (doors.data.keypoints' rule)."""
    features: Tensor
    """(N, channels) the mean of the last feature map."""

    def descriptor(self) -> Tensor:
        """(N, view_features(channels)): the head's input for each view, every entry of
        order 1."""
        coords = self.pixels / (0.5 * IMAGE_SIZE) - 1.0
        spread = self.spread / GRID
        visible = torch.sigmoid(self.visible_logit)
        return torch.cat([coords.flatten(1), spread.flatten(1), visible, self.features], -1)


class KeypointNet(nn.Module):
    """Views uint8 (N, 64, 64, 3) -> :class:`ViewReadings` (see the module docstring)."""

    def __init__(self, channels: int = CHANNELS, dilated_layers: int = DILATED_LAYERS) -> None:
        super().__init__()
        layers: list[nn.Module] = [
            nn.Conv2d(5, channels, 5, stride=2, padding=2),
            nn.BatchNorm2d(channels),
            nn.SiLU(),
        ]
        for d in (2**i for i in range(dilated_layers)):
            layers += [
                nn.Conv2d(channels, channels, 3, padding=d, dilation=d),
                nn.BatchNorm2d(channels),
                nn.SiLU(),
            ]
        self.body = nn.Sequential(*layers)
        self.heatmaps = nn.Conv2d(channels, len(KEYPOINTS), 1)
        self.visibility = nn.Linear(channels, len(KEYPOINTS))

    def forward(self, images: Tensor) -> ViewReadings:
        features = self.body(coordinate_channels(as_float_images(images)))
        mean, spread = soft_argmax(self.heatmaps(features), IMAGE_SIZE)
        pooled = features.mean((2, 3))
        return ViewReadings(mean, spread, self.visibility(pooled), pooled)


def soft_argmax(logits: Tensor, image_size: int) -> tuple[Tensor, Tensor]:
    """Heatmap logits (N, K, G, G) -> the expected (column, row) of each map's softmax and its
    standard deviation, (N, K, 2) each, in pixels of an ``image_size`` image (grid cell j
    covers pixels [j s, (j + 1) s) with s = image_size / G; its centre is (j + 1/2) s)."""
    grid = logits.shape[-1]
    centres = (torch.arange(grid, device=logits.device, dtype=logits.dtype) + 0.5) * (
        image_size / grid
    )
    weights = torch.softmax(logits.flatten(2), -1).view_as(logits)
    col_weights, row_weights = weights.sum(2), weights.sum(3)  # (N, K, G) each
    mean = torch.stack([col_weights @ centres, row_weights @ centres], -1)
    second = torch.stack([col_weights @ centres.square(), row_weights @ centres.square()], -1)
    return mean, (second - mean.square()).clamp_min(1e-6).sqrt()


class GeometryHead(nn.Module):
    """A set of view descriptors (B, m, ``features``) -> Normal over standardised geometry
    (B, ``outputs``): its loc and scale."""

    def __init__(
        self,
        features: int = view_features(CHANNELS),
        outputs: int = len(GEOMETRY),
        hidden: int = HIDDEN,
    ) -> None:
        super().__init__()
        self.per_view = nn.Sequential(mlp([features, hidden, hidden]), nn.SiLU())
        self.out = mlp([2 * hidden, hidden, hidden, 2 * outputs])

    def forward(self, views: Tensor, mask: Tensor | None = None) -> tuple[Tensor, Tensor]:
        h = self.per_view(views)
        if mask is None:
            pooled = torch.cat([h.mean(1), h.amax(1)], -1)
        else:  # views of different doors padded to one m: ignore the padding
            weights = mask.to(h.dtype).unsqueeze(-1)
            mean = (h * weights).sum(1) / weights.sum(1).clamp_min(1.0)
            top = h.masked_fill(~mask.unsqueeze(-1), float("-inf")).amax(1)
            pooled = torch.cat([mean, top], -1)
        loc, raw = self.out(pooled).chunk(2, -1)
        return loc, floored_std(raw, 0.01)


class FrontEnd(nn.Module):
    """The whole front-end: :class:`KeypointNet`, :class:`GeometryHead`, and the training doors'
    geometry spread (``scale``) that turns the head's standardised output into the store's units.

    Use it through :class:`learning.frontend.GeometryReader` (numpy in, numpy out, checked
    inputs); the models built on it call :meth:`standard_geometry` on tensors.
    """

    def __init__(
        self,
        channels: int = CHANNELS,
        geometry: tuple[str, ...] = GEOMETRY,
        hidden: int = HIDDEN,
        dilated_layers: int = DILATED_LAYERS,
    ) -> None:
        super().__init__()
        self.geometry = tuple(geometry)
        """The names of the head's outputs, in order: :data:`GEOMETRY` or
        :data:`MIXED_GEOMETRY` (``geometry_names`` of its store)."""
        self.keypoints = KeypointNet(channels, dilated_layers)
        self.head = GeometryHead(view_features(channels), len(self.geometry), hidden)
        self.scale = Standardiser(len(self.geometry))

    @classmethod
    def for_state(cls, state: Mapping[str, Tensor], prefix: str = "") -> FrontEnd:
        """An untrained front-end of the sizes and the geometry whose weights ``state`` holds
        (under ``prefix``), for ``load_state_dict(state)`` to fill."""
        body = f"{prefix}keypoints.body."
        convolutions = {key for key in state if key.startswith(body) and key.endswith(".weight")}
        return cls(
            channels=int(state[f"{body}0.weight"].shape[0]),
            geometry=_geometry_of_width(int(state[f"{prefix}scale.mean"].shape[0])),
            hidden=int(state[f"{prefix}head.per_view.0.0.weight"].shape[0]),
            # each block of the body is a convolution and a batch norm, both with weights
            dilated_layers=len(convolutions) // 2 - 1,
        )

    def view_descriptors(self, images: Tensor, chunk: int = 512) -> tuple[ViewReadings, Tensor]:
        """Views uint8 (B, m, 64, 64, 3) -> their readings (flattened over B x m) and
        descriptors (B, m, view_features(channels)); the views go through the net ``chunk`` at
        a time."""
        batch, m = images.shape[:2]
        flat = images.reshape(batch * m, *images.shape[2:])
        parts = [self.keypoints(flat[i : i + chunk]) for i in range(0, len(flat), chunk)]
        readings = ViewReadings(
            *(torch.cat([getattr(p, f) for p in parts]) for f in ViewReadings.__dataclass_fields__)
        )
        return readings, readings.descriptor().view(batch, m, -1)

    def standard_geometry(self, images: Tensor) -> Tensor:
        """Views uint8 (B, m, 64, 64, 3) -> estimated standardised geometry
        (B, len(self.geometry))."""
        _, descriptors = self.view_descriptors(images)
        return self.head(descriptors)[0]
