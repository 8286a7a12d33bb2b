"""How a door's images look apart from its geometry: the light, the shading, the background,
textures, other objects in view and the camera's sensor; and the random looks the generator
draws (domain randomisation, docs/dataset.md).

Pure numpy (no renderer): :class:`Appearance` says what one image looks like,
:func:`random_appearance` and :func:`varied_appearance` draw one, :func:`texture_image` and
:func:`apply_sensor` compute the pixels of a texture and of the sensor's effects.
:mod:`doors.data.render` draws the scene under an :class:`Appearance`.

Three levels (``GenerateConfig.appearance``):

- ``fixed``: ``Appearance()``, the paper's dataset: one light baked into flat face colours, a
  grey background, the door's own colours;
- ``randomised``: one :func:`random_appearance` per door (light direction, ambient, a dim
  background, colour gains);
- ``varied``: :func:`varied_appearance` (and a jittered camera, :func:`jitter_camera`):
  procedural textures on the board, the leaf and a backdrop, flat or smooth (lit, specular)
  shading, 1-3 coloured lights and distractor shapes around the board, drawn per door; a
  background from black to white, sensor noise, blur, exposure and gamma drawn per image.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from doors.data.cameras import Camera
from doors.mechanism import Mechanism

RGB = tuple[float, float, float]
Vector = tuple[float, float, float]

BAKED_LIGHT_DIRECTION = np.array([-0.4, -1.0, 0.7]) / np.linalg.norm([-0.4, -1.0, 0.7])
"""Unit vector towards the light that flat shading bakes into the face colours (world frame of the
closed door: from the robot's side, above and to the left)."""
BAKED_AMBIENT = 0.45
"""Brightness of a face turned away from the baked light; a face facing it has brightness 1."""
BACKGROUND = (0.3, 0.3, 0.3)
"""RGB of the background behind the board."""
TEXTURES = ("noise", "stripes", "checker", "grain")
"""The procedural texture patterns (:func:`texture_image`)."""
DISTRACTORS = ("box", "cylinder", "sphere")
"""The shapes of the distractor objects."""
TEXTURE_SIZE = 32
"""Side of a texture image [texels]."""


@dataclass(frozen=True)
class Light:
    """A light besides the main one: towards ``direction`` (unit, world frame) for flat shading
    and the lit shader's directional lights; at ``position`` [m] (a point light, with falloff)
    when that is given and the image is lit. ``color`` times ``intensity`` is its RGB."""

    direction: Vector
    color: RGB = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    position: Vector | None = None


@dataclass(frozen=True)
class Texture:
    """A procedural texture: ``pattern`` (one of :data:`TEXTURES`) mixing the RGB gains
    ``low`` and ``high``, one period every ``period`` metres along the surface, the pattern turned
    by ``angle`` [rad]; ``seed`` draws the noise of ``noise`` and ``grain``."""

    pattern: str
    low: RGB
    high: RGB
    period: float
    angle: float = 0.0
    seed: int = 0


@dataclass(frozen=True)
class Distractor:
    """An object that is not the door: a ``shape`` of :data:`DISTRACTORS` of ``size`` [m]
    centred at ``center`` (world frame), of colour ``color``."""

    shape: str
    center: Vector
    size: float
    color: RGB


@dataclass(frozen=True)
class Sensor:
    """The camera's sensor, applied to the rendered pixels in this order: a Gaussian blur of
    ``blur`` pixels (standard deviation), a gain ``exposure`` and the tone curve ``x ** gamma``
    (clipped to full scale), then Gaussian noise of ``noise`` (in units of full scale, drawn from
    ``seed``)."""

    blur: float = 0.0
    exposure: float = 1.0
    noise: float = 0.0
    gamma: float = 1.0
    seed: int = 0


@dataclass(frozen=True)
class Appearance:
    """How a door looks apart from its geometry and its materials' colours: the light (its
    direction, baked into the face colours or lighting the lit shader, and the brightness of
    faces turned away from it), the background, and a tint multiplying every face colour; and,
    for the varied look, the main light's colour, more lights, the shader, textures, distractors
    and the sensor. The default is the dataset's fixed look; every field left at its default
    leaves the image as the fixed look draws it."""

    light_direction: Vector = tuple(BAKED_LIGHT_DIRECTION)
    """Unit vector towards the light, in the closed door's world frame."""
    ambient: float = BAKED_AMBIENT
    """Brightness of a face turned away from the light (flat shading)."""
    background: RGB = BACKGROUND
    tint: RGB = (1.0, 1.0, 1.0)
    """RGB gains on every face colour (clipped to 1)."""
    light_color: RGB = (1.0, 1.0, 1.0)
    """RGB of the main light (flat shading: of the faces it lights)."""
    lights: tuple[Light, ...] = ()
    """Lights besides the main one."""
    lit: bool = False
    """Draw this image with pyrender's lit shader (smooth shading with specular highlights, point
    lights with falloff) even under a flat renderer."""
    roughness: float = 1.0
    """The lit shader's surface roughness (lower: sharper, brighter highlights)."""
    metallic: float = 0.0
    """The lit shader's metalness."""
    board_texture: Texture | None = None
    leaf_texture: Texture | None = None
    """On the leaf and its handle."""
    backdrop_texture: Texture | None = None
    """On a wall behind the board, which then fills the background."""
    distractors: tuple[Distractor, ...] = ()
    sensor: Sensor | None = None


def random_appearance(rng: np.random.Generator) -> Appearance:
    """A look drawn from ``rng``: a light from the robot's side (any azimuth across the door,
    from level to overhead), ambient 0.25-0.65, a background of any dim colour, and each
    colour channel of the door scaled by 0.7-1.3."""
    direction = np.array([rng.uniform(-1.0, 1.0), rng.uniform(-1.0, -0.2), rng.uniform(0.0, 1.0)])
    direction /= np.linalg.norm(direction)
    return Appearance(
        light_direction=_vector(direction),
        ambient=float(rng.uniform(0.25, 0.65)),
        background=_vector(rng.uniform(0.05, 0.6, 3)),
        tint=_vector(rng.uniform(0.7, 1.3, 3)),
    )


# The varied look -------------------------------------------------------------------------------
LIT_SHARE = 0.15
"""The share of varied doors drawn with the lit shader (a lit frame costs 2.3 flat ones)."""


def varied_appearance(
    rng: np.random.Generator, params: Mechanism, cameras: Sequence[Camera]
) -> list[Appearance]:
    """The looks of one door's images seen by ``cameras``, drawn from ``rng`` (the ranges are in
    docs/dataset.md). The scene's look is the door's, drawn once:

    - the board and the leaf: each textured half of the time, the door's colours scaled by
      0.6-1.4 per channel; a third of the time a textured wall behind the board;
    - the light: a main light from anywhere on the robot's side, 0-2 more, each white or
      coloured; flat shading with ambient 0.1-0.7, or (:data:`LIT_SHARE` of the doors) the lit
      shader with directional or point lights (some near the camera) and specular highlights;
    - 0-4 distractor shapes around the door;

    and each image draws its own background (any colour of any brightness, black to white) and
    sensor: blur up to 1.2 px half of the time, exposure 0.6-1.5, gamma 0.7-1.5, noise up to 6 %
    of full scale. (The scene's look is drawn per door because re-building the scene for each
    image would cost more than rendering it; the varied store's cost: docs/benchmarks.md.)
    """
    size = max(params.board_width, params.board_height)
    backdrop = _texture(rng, size, vivid=True) if rng.uniform() < 1 / 3 else None
    board = _texture(rng, params.board_width) if rng.uniform() < 0.5 else None
    leaf = _texture(rng, params.moving_width) if rng.uniform() < 0.5 else None
    lit = bool(rng.uniform() < LIT_SHARE)
    lights = tuple(_light(rng, cameras[0], lit) for _ in range(rng.integers(0, 3)))
    door = Appearance(
        light_direction=_vector(_robot_side_direction(rng)),
        ambient=float(rng.uniform(0.1, 0.7)),
        tint=_vector(rng.uniform(0.6, 1.4, 3)),
        light_color=_light_color(rng),
        lights=lights,
        lit=lit,
        roughness=float(rng.uniform(0.25, 1.0)),
        metallic=float(rng.uniform(0.0, 0.4)),
        board_texture=board,
        leaf_texture=leaf,
        backdrop_texture=backdrop,
        distractors=_distractors(rng, params, int(rng.integers(0, 5))),
    )
    return [
        replace(door, background=_background(rng), sensor=_sensor(rng)) for _ in range(len(cameras))
    ]


def _background(rng: np.random.Generator) -> RGB:
    return _vector(np.clip(rng.uniform(0.0, 1.0) * rng.uniform(0.6, 1.4, 3), 0.0, 1.0))


def _sensor(rng: np.random.Generator) -> Sensor:
    return Sensor(
        blur=float(rng.uniform(0.0, 1.2)) if rng.uniform() < 0.5 else 0.0,
        exposure=float(rng.uniform(0.6, 1.5)),
        noise=float(rng.uniform(0.0, 0.06)),
        gamma=float(rng.uniform(0.7, 1.5)),
        seed=int(rng.integers(2**31)),
    )


def scene_look(appearance: Appearance) -> Appearance:
    """``appearance`` without what a renderer applies per image (the background and the sensor):
    two looks with the same scene look share one scene."""
    return replace(appearance, background=BACKGROUND, sensor=None)


CAMERA_JITTER = (0.05, 0.03)
"""The varied look's camera errors: the field of view scaled by up to 1 +- 5 %, the principal
point moved by up to 3 % of the image height either way."""


def jitter_camera(rng: np.random.Generator, camera: Camera) -> Camera:
    """``camera`` with its intrinsics slightly off (:data:`CAMERA_JITTER`), drawn from ``rng``;
    the keypoint labels project through the jittered camera, so they follow."""
    fov, shift = CAMERA_JITTER
    return replace(
        camera,
        yfov=camera.yfov * float(rng.uniform(1.0 - fov, 1.0 + fov)),
        principal_offset=_pair(rng.uniform(-shift, shift, 2)),
    )


def _vector(values) -> tuple:
    return tuple(float(v) for v in values)


def _pair(values) -> tuple[float, float]:
    return float(values[0]), float(values[1])


def _robot_side_direction(rng: np.random.Generator) -> np.ndarray:
    """A unit vector into the half-space in front of the board (y < 0), tilted at most 80
    degrees from straight out of it."""
    while True:
        direction = rng.normal(size=3)
        direction[1] = -abs(direction[1])
        direction /= np.linalg.norm(direction)
        if direction[1] < -math.cos(math.radians(80.0)):
            return direction


def _light_color(rng: np.random.Generator) -> RGB:
    """White half of the time; otherwise a colour temperature or any pale colour."""
    if rng.uniform() < 0.5:
        return (1.0, 1.0, 1.0)
    color = rng.uniform(0.55, 1.0, 3)
    return _vector(color / color.max())


def _light(rng: np.random.Generator, camera: Camera, lit: bool) -> Light:
    direction = _robot_side_direction(rng)
    position = None
    if lit and rng.uniform() < 0.6:  # a point light near the camera or out to the robot's side
        eye, target = np.asarray(camera.eye), np.asarray(camera.target)
        distance = float(np.linalg.norm(eye - target))
        position = _vector(eye + rng.normal(scale=0.5 * distance, size=3))
    return Light(
        direction=_vector(direction),
        color=_light_color(rng),
        intensity=float(rng.uniform(0.2, 0.9)),
        position=position,
    )


def _texture(rng: np.random.Generator, extent: float, vivid: bool = False) -> Texture:
    """A texture with 1-8 periods over ``extent`` metres; pale gains on the door's colours,
    or (``vivid``) any two colours."""
    if vivid:
        low, high = rng.uniform(0.0, 1.0, 3), rng.uniform(0.0, 1.0, 3)
    else:
        contrast = rng.uniform(0.1, 0.6)
        high = rng.uniform(0.85, 1.0, 3)
        low = high * (1.0 - contrast)
    return Texture(
        pattern=str(rng.choice(TEXTURES)),
        low=_vector(low),
        high=_vector(high),
        period=float(extent / rng.uniform(1.0, 8.0)),
        angle=float(rng.uniform(0.0, math.pi)),
        seed=int(rng.integers(2**31)),
    )


def _distractors(rng: np.random.Generator, params: Mechanism, n: int) -> tuple[Distractor, ...]:
    """``n`` shapes in front of the board's plane, around the board but clear of the moving
    part's area (a door's closed leaf, a slider's sweep) by a margin (so they do not hide its
    keypoints)."""
    scale = max(params.board_width, params.board_height)
    left, right, bottom, top = params.moving_box
    out: list[Distractor] = []
    while len(out) < n:
        size = float(rng.uniform(0.04, 0.12) * scale)
        x = rng.uniform(-0.8, 0.8) * params.board_width
        z = rng.uniform(-0.3, 1.3) * params.board_height
        margin = 1.5 * size
        if left - margin < x < right + margin and bottom - margin < z < top + margin:
            continue
        out.append(
            Distractor(
                shape=str(rng.choice(DISTRACTORS)),
                center=(float(x), float(-0.5 * size), float(z)),
                size=size,
                color=_vector(rng.uniform(0.0, 1.0, 3)),
            )
        )
    return tuple(out)


# Pixels ----------------------------------------------------------------------------------------
def texture_image(texture: Texture, size: int = TEXTURE_SIZE) -> np.ndarray:
    """The texture's image (size, size, 3) uint8: one period of its pattern (it tiles)."""
    u, v = np.meshgrid((np.arange(size) + 0.5) / size, (np.arange(size) + 0.5) / size)
    if texture.pattern == "stripes":
        pattern = 0.5 + 0.5 * np.sin(2 * np.pi * u)
    elif texture.pattern == "checker":
        pattern = ((np.floor(2 * u) + np.floor(2 * v)) % 2).astype(float)
    elif texture.pattern in ("noise", "grain"):
        rng = np.random.default_rng(texture.seed)
        cells = 4 if texture.pattern == "noise" else 8
        pattern = _tiling_noise(rng.uniform(size=(cells, cells)), size)
        if texture.pattern == "grain":  # wood-like: rings warped by the noise
            pattern = 0.5 + 0.5 * np.sin(2 * np.pi * (u + 0.6 * pattern) * 3)
    else:
        raise ValueError(f"unknown texture pattern {texture.pattern!r}; one of {TEXTURES}")
    low, high = np.asarray(texture.low), np.asarray(texture.high)
    rgb = low + (high - low) * pattern[..., None]
    return np.round(255.0 * np.clip(rgb, 0.0, 1.0)).astype(np.uint8)


def _tiling_noise(grid: np.ndarray, size: int) -> np.ndarray:
    """Bilinear interpolation of a periodic grid of values to (size, size)."""
    cells = grid.shape[0]
    t = (np.arange(size) + 0.5) / size * cells
    i = np.floor(t).astype(int)
    f = t - i
    f = f * f * (3 - 2 * f)  # smoothstep: no creases at the cell edges
    i0, i1 = i % cells, (i + 1) % cells
    rows = grid[i0] * (1 - f)[:, None] + grid[i1] * f[:, None]
    return rows[:, i0] * (1 - f)[None, :] + rows[:, i1] * f[None, :]


def texture_coordinates(positions: np.ndarray, normals: np.ndarray, texture: Texture) -> np.ndarray:
    """Texture coordinates (N, 2) of triangle-soup vertices ``positions`` (N, 3) [m] whose faces
    have ``normals`` (N, 3): each face projected onto the plane of the two axes its normal is
    least along, in periods of ``texture``, the pattern turned by its angle."""
    dominant = np.abs(normals).argmax(1)
    planes = np.array([[1, 2], [0, 2], [0, 1]])[dominant]  # x-facing: (y, z), and so on
    uv = np.take_along_axis(positions, planes, 1) / texture.period
    c, s = math.cos(texture.angle), math.sin(texture.angle)
    return (uv @ np.array([[c, -s], [s, c]])).astype(np.float32)


def apply_sensor(image: np.ndarray, sensor: Sensor) -> np.ndarray:
    """``image`` (H, W, 3) uint8 as ``sensor`` records it (see :class:`Sensor`)."""
    if sensor.blur > 0.0:
        blurred = gaussian_blur(image.astype(np.float32), sensor.blur)
        image = np.round(blurred).astype(np.uint8)
    # The gain and the tone curve as one table over the 256 levels; the noise after them.
    levels = np.arange(256, dtype=np.float64) / 255.0
    curve = np.clip(levels * sensor.exposure, 0.0, 1.0) ** sensor.gamma
    toned = (255.0 * curve).astype(np.float32)[image]
    if sensor.noise > 0.0:
        toned += (255.0 * sensor.noise) * _noise(sensor.seed, image.shape)
    return np.round(np.clip(toned, 0.0, 255.0)).astype(np.uint8)


_NOISE_POOL: list[np.ndarray] = []
"""Standard normal float32 values drawn once per process from a fixed seed (drawing 12,288 of
them per image would cost as much as rendering it)."""


def _noise(seed: int, shape: tuple[int, ...]) -> np.ndarray:
    """Standard normal noise of ``shape``: a window of the pool at an offset given by ``seed``."""
    if not _NOISE_POOL:
        _NOISE_POOL.append(np.random.default_rng(0).standard_normal(1 << 20, np.float32))
    pool, size = _NOISE_POOL[0], math.prod(shape)
    if size > len(pool):
        raise ValueError(f"sensor noise for at most {len(pool)} values, got {size}")
    start = seed % (len(pool) - size + 1)
    return pool[start : start + size].reshape(shape)


def gaussian_blur(pixels: np.ndarray, sigma: float) -> np.ndarray:
    """A separable Gaussian blur of (H, W, C) with edge padding."""
    radius = max(1, int(math.ceil(2.5 * sigma)))
    offsets = np.arange(-radius, radius + 1)
    kernel = np.exp(-0.5 * (offsets / sigma) ** 2)
    kernel = (kernel / kernel.sum()).astype(np.float32)
    for axis in (0, 1):
        padding = [(0, 0)] * pixels.ndim
        padding[axis] = (radius, radius)
        padded = np.pad(pixels, padding, mode="edge")
        length = pixels.shape[axis]
        blurred = np.zeros_like(pixels, dtype=np.float32)
        for k, weight in enumerate(kernel):
            window = [slice(None)] * pixels.ndim
            window[axis] = slice(k, k + length)
            blurred += weight * padded[tuple(window)]
        pixels = blurred
    return pixels
