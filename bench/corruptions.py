"""Common image corruptions at three severities, after ImageNet-C (Hendrycks and Dietterich,
ICLR 2019): what ``python -m bench.renderers`` shows a front-end besides the store's images and
MuJoCo's renders.

Each corruption takes views uint8 (..., H, W, 3) and returns views of the same shape and dtype.
The severities are ImageNet-C's levels 1, 3 and 5 of the same corruption (its
``imagenet_c/corruptions.py`` constants), except the blur's: ImageNet-C's radii, scaled from its
224 px images to 64 px views, leave level 1 at 0.29 px, which changes no pixel after rounding, so
the blur takes CIFAR-10-C's small-image levels 1, 3 and 5 (0.4, 0.7 and 1 px at 32 px), scaled
to the views' side:

| corruption | parameter | severities 1, 2, 3 (ImageNet-C's 1, 3, 5) |
|---|---|---|
| ``gaussian_noise`` | noise standard deviation [full scale] | 0.08, 0.18, 0.38 |
| ``gaussian_blur`` | standard deviation [pixels at 32 px] | 0.4, 0.7, 1.0 |
| ``brightness`` | added to the HSV value [full scale] | 0.1, 0.3, 0.5 |
| ``contrast`` | factor on the distance from the image's mean | 0.4, 0.2, 0.05 |
| ``jpeg`` | JPEG quality (Pillow's encoder) | 25, 15, 7 |

The noise is drawn from a fixed seed, so a corruption of the same views is the same every time.
"""

from __future__ import annotations

import io
from collections.abc import Callable

import numpy as np

from doors.data.looks import gaussian_blur

SEVERITIES = (1, 2, 3)
LEVELS: dict[str, tuple[float, float, float]] = {
    "gaussian_noise": (0.08, 0.18, 0.38),
    "gaussian_blur": (0.4, 0.7, 1.0),
    "brightness": (0.1, 0.3, 0.5),
    "contrast": (0.4, 0.2, 0.05),
    "jpeg": (25, 15, 7),
}
"""Each corruption's parameter at severities 1, 2 and 3 (the module docstring's table)."""
BLUR_SIZE = 32
"""The side of CIFAR-10-C's images, to which the blur's radii refer [pixels]."""


def _as_float(views: np.ndarray) -> np.ndarray:
    return views.astype(np.float32) / 255.0


def _as_uint8(pixels: np.ndarray) -> np.ndarray:
    return np.round(255.0 * np.clip(pixels, 0.0, 1.0)).astype(np.uint8)


def gaussian_noise(views: np.ndarray, sigma: float) -> np.ndarray:
    noise = np.random.default_rng(0).standard_normal(views.shape, np.float32)
    return _as_uint8(_as_float(views) + sigma * noise)


def blur(views: np.ndarray, sigma_32: float) -> np.ndarray:
    sigma = sigma_32 * views.shape[-2] / BLUR_SIZE
    flat = _as_float(views).reshape(-1, *views.shape[-3:])
    return _as_uint8(np.stack([gaussian_blur(view, sigma) for view in flat])).reshape(views.shape)


def brightness(views: np.ndarray, shift: float) -> np.ndarray:
    """The HSV value (each pixel's largest channel) raised by ``shift``, hue and saturation
    kept."""
    pixels = _as_float(views)
    value = pixels.max(-1, keepdims=True)
    raised = np.clip(value + shift, 0.0, 1.0)
    scaled = pixels * raised / np.maximum(value, 1e-6)
    return _as_uint8(np.where(value > 0.0, scaled, raised))


def contrast(views: np.ndarray, factor: float) -> np.ndarray:
    pixels = _as_float(views)
    mean = pixels.mean(axis=(-3, -2, -1), keepdims=True)
    return _as_uint8((pixels - mean) * factor + mean)


def jpeg(views: np.ndarray, quality: float) -> np.ndarray:
    from PIL import Image  # Pillow comes with matplotlib (the learning extra)

    flat = views.reshape(-1, *views.shape[-3:])
    out = np.empty_like(flat)
    for i, view in enumerate(flat):
        buffer = io.BytesIO()
        Image.fromarray(view).save(buffer, format="JPEG", quality=int(quality))
        out[i] = np.asarray(Image.open(io.BytesIO(buffer.getvalue())).convert("RGB"))
    return out.reshape(views.shape)


CORRUPTIONS: dict[str, Callable[[np.ndarray, float], np.ndarray]] = {
    "gaussian_noise": gaussian_noise,
    "gaussian_blur": blur,
    "brightness": brightness,
    "contrast": contrast,
    "jpeg": jpeg,
}


def corrupt(views: np.ndarray, name: str, severity: int) -> np.ndarray:
    """``views`` under corruption ``name`` (a key of :data:`CORRUPTIONS`) at ``severity`` (one
    of :data:`SEVERITIES`)."""
    if name not in CORRUPTIONS:
        raise ValueError(f"unknown corruption {name!r}; one of {', '.join(CORRUPTIONS)}")
    if severity not in SEVERITIES:
        raise ValueError(f"severity must be one of {SEVERITIES}, got {severity!r}")
    return CORRUPTIONS[name](views, LEVELS[name][severity - 1])
