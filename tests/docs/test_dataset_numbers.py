"""Every number docs/dataset.md states is rendered here from the file or the code it comes from:
a changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

The generator's defaults and checks come from ``doors.data.store`` (``GenerateConfig``, the
schema versions, the codecs), the labels from ``doors.data.channels``, ``doors.data.keypoints``,
``planning`` and ``doors.MECHANISMS``, the cameras from ``doors.data.cameras``, the looks from
``doors.data.looks`` (the constants it names, and the ranges its samplers draw from, read off
their source), the lit shader's cost from docs/benchmarks.json, the grasp point's visibility from
the keypoint labels of the default dataset's first doors (``doors.data.generation.door_views``
and ``doors.data.keypoints.view_keypoints``, no rendering). Measurements that no committed file
holds (the store's size on disk: ``python -m bench.store_size``) are exploratory sentences that
name their command.
"""

from __future__ import annotations

import inspect
import json
import math
import re
from functools import cache

import numpy as np
import pytest
from _doc_numbers import ROOT, assert_change_fails, assert_rendered

import doors
from doors.data import cameras, looks, render, store
from doors.data.channels import SEGMENTATION_CLASSES
from doors.data.generation import SPLIT_IDS, door_views
from doors.data.keypoints import KEYPOINTS, SLIDER_KEYPOINTS, view_keypoints
from doors.data.store import GenerateConfig
from learning.experiments.config import DEFAULT_FRACTIONS
from planning.actions import PRIMITIVES
from planning.contact import OUTCOMES

DOC = ROOT / "docs" / "dataset.md"
FACTS = (
    "(N, m, H, W, 3) | uint8 | RGB images",  # three colour channels
    "0 where nothing is drawn",  # the depth channel's blank (doors.data.render)
    "(0 where nothing is drawn)",
    "`hinge_side` 0 left, 1 right",  # DoorParams' encoding
    "RGB in [0, 1]",
    "exit status 2",  # doors.cli's errors (tests/doors/test_cli.py)
    "print it on one line and exit 2",
    "exits with status 1 while any remain",  # doors.inspect (tests/doors/test_inspect.py)
    "it exits 1 if any, 0 if the store is whole",
    "row 0 at the top",  # the pixel convention the text defines
    "in [0, opening_limit]",
    "(clipped to 1)",  # a colour channel's full scale
    "its UTF-8 length (8 bytes, little endian)",  # the digest's format, as defined
    "(IROS 2017) and DOPE (Tremblay et al., CoRL 2018)",  # citations
    "resized to 2/3 and quantised to 128 colours",  # how the committed sheet was made
    "in ≥ 90 % of visible views at 64 px",  # tests/doors/test_keypoints.py
    "arcs (0) and lines (1) alike",  # rendered below from PRIMITIVES too
)
"""Phrases whose numbers are the text's own, a format it defines, or a behaviour another test
holds."""


def drawn(function, pattern: str) -> str:
    """The numbers ``pattern`` (a regex with groups) finds in ``function``'s source, joined as
    the text prints a range: ``0.1–0.7``."""
    found = re.findall(pattern, inspect.getsource(function))
    assert len(found) == 1, (function, pattern, found)
    groups = found[0] if isinstance(found[0], tuple) else (found[0],)
    return "–".join(f"{float(g):g}" for g in groups)


def uniform(function, name: str) -> str:
    """The range ``name=...rng.uniform(low, high...)`` of ``function`` draws from."""
    return drawn(function, rf"{name}=\w*\(?rng\.uniform\(([\d.]+), ([\d.]+)")


def settings_quotes() -> list[str]:
    c = GenerateConfig()
    (least,) = re.findall(r'\("resolution", (\d+)\)', inspect.getsource(GenerateConfig))
    stages = json.loads((ROOT / "docs" / "benchmarks.json").read_text())["stages"]
    speed = {f["name"]: f["value"] for f in stages["render"]["figures"]}
    lit = (
        speed["images per second, pyrender flat (doors.data.render)"]
        / speed["images per second, pyrender lit"]
    )
    fractions = ", ".join(f"{100 * f:g}" for f in (*DEFAULT_FRACTIONS, 1.0))
    return [
        f"The paper's dataset: {c.n} training doors and {c.n_test} test doors, each with m ="
        f" {c.images} images",
        f"n = {c.actions} actions with their rewards",
        f"C = {c.candidates} random candidate actions",
        f"the labeled fraction ({fractions} %)",  # the grid's fractions and the oracle's whole
        f"| `--n` | {c.n} | training doors |",
        f"| `--n-test` | {c.n_test} | test doors |",
        f"| `--images` | {c.images} | images per door (m) |",
        f"| `--actions` | {c.actions} | actions with rewards per door (n) |",
        f"| `--candidates` | {c.candidates} | regret candidates per test door (C) |",
        f"| `--resolution` | {c.resolution} | image height = width [pixels], at least {least} |",
        f"| `--seed` | {c.seed} | the dataset's seed |",
        f"| `--block-size` | {c.block_size} | doors per block",
        f"(pyrender's lit shader, ~{lit:.0f}× slower)",
        f"(its images are {(c.n + c.n_test) * c.images * c.resolution**2 * 3 / 1e9:.1f} GB raw",
    ]


def schema_quotes() -> list[str]:
    doors_only, version = store.DOORS_ONLY_VERSION, store.SCHEMA_VERSION
    (level,) = set(re.findall(r"clevel=(\d+)", inspect.getsource(store)))
    k = len(KEYPOINTS)
    assert len(SLIDER_KEYPOINTS) == k
    labels = ", ".join(f"{i} {name}" for i, name in enumerate(SEGMENTATION_CLASSES))
    outcomes = ", ".join(f"{i} `{name}`" for i, name in enumerate(OUTCOMES))
    kinds = ", ".join(f"{i} {name}" for i, name in enumerate(doors.MECHANISMS))
    arc, line = (PRIMITIVES.index(p) for p in ("arc", "line"))
    leaf, board = (SEGMENTATION_CLASSES.index(n) for n in ("leaf", "board"))
    handle = SEGMENTATION_CLASSES.index("handle")
    return [
        f"root attributes `schema_version` ({doors_only})",
        f"| (N, m, {k}, 2) | float32 | the renderer's keypoint labels",
        f"| (N, m, {k}) | bool | whether each keypoint",
        f"each pixel's label, {labels} (`doors.data.channels.SEGMENTATION_CLASSES`)",
        "| (N, n, 3) | float32 | raw actions (ψ [rad], ρ̂ [m], θ̂ [rad])",
        f"`planning.rewards(..., outcomes=True)[1]`: {outcomes} (`planning.OUTCOMES`)",
        "| `optimal_action` | (N, 3) |",
        "`frame_color` | (N, 3) | float64",
        "| (N, C, 3) | float32 | the C regret candidates",
        f"compressed with Blosc-zstd (level {level};",
        f"the schema version stays {doors_only}",
        f"A store with sliders has `schema_version` {version}",
        f"the item's kind: {kinds} (`doors.MECHANISMS`)",
        f"| (N, m, {k}, 2), (N, m, {k}) | float32, bool | a door's five keypoints",
        f"| (N, n, {len(PRIMITIVES) + 2}), (N, C, {len(PRIMITIVES) + 2}) | float32 |",
        f"arcs ({arc}) and lines ({line}) alike",
        f"| `optimal_action` | (N, {len(PRIMITIVES) + 2}) |",
        f"with the primitive column {arc}, a slider's line",
        "| (N,) or (N, 3) | float64 |",
        f"a slider's carriage and knob are both `handle` ({handle})",
        f"Schema version {doors_only} added, for each image",
        f"A store of\nschema version {doors_only - 1} (without them)",
        f"**Old stores.** Schema version {doors_only - 2 + 1} added `outcomes`; a reader meets a"
        f" store of version {doors_only - 2}",
        f"a reader of\n  version {doors_only - 2} refuses a version-{doors_only - 1} store",
        f"Stores of version {doors_only - 2} written before digests",
        f"`split_id`: train {SPLIT_IDS['train']}, test {SPLIT_IDS['test']}",
        f"{SEGMENTATION_CLASSES.index('background')} background (with a varied look's backdrop",
        f"{board} board (the `base` link's visuals),\n{leaf} leaf, {handle} handle",
    ]


def look_quotes() -> list[str]:
    v = cameras.ViewDistribution()
    scale = {p: cameras.preset_scale(p) for p in ("cabinet", "room")}
    azimuth = [math.degrees(a) for a in v.azimuth]
    elevation = [math.degrees(a) for a in v.elevation]
    (samples,) = re.findall(r"(\d+)x multisampling", inspect.getsource(render))
    varied, sensor, jitter = looks.varied_appearance, looks._sensor, looks.CAMERA_JITTER
    pair = r"\(([\d.]+), ([\d.]+)"
    direction = [
        drawn(looks.random_appearance, pattern).replace("–", ", ")
        for pattern in (
            r"array\(\[rng\.uniform\((-?[\d.]+), (-?[\d.]+)\)",
            r", rng\.uniform\((-?[\d.]+), (-[\d.]+)\), rng",
            r"rng\.uniform" + pair + r"\)\]\)",
        )
    ]
    periods = drawn(looks._texture, r"extent / rng\.uniform" + pair)
    contrast = drawn(looks._texture, r"contrast = rng\.uniform" + pair)
    tilt = drawn(looks._robot_side_direction, r"radians\(([\d.]+)\)")
    pale = drawn(looks._light_color, r"rng\.uniform" + pair + ", 3")
    lights = int(drawn(varied, r"range\(rng\.integers\(0, (\d+)\)\)")) - 1
    point = 100 * float(drawn(looks._light, r"rng\.uniform\(\) < ([\d.]+)"))
    distractors = int(drawn(varied, r"int\(rng\.integers\(0, (\d+)\)\)")) - 1
    size = drawn(looks._distractors, r"rng\.uniform" + pair + r"\) \* scale").split("–")
    margin = drawn(looks._distractors, r"margin = ([\d.]+) \* size")
    level = drawn(looks._background, r"rng\.uniform" + pair + r"\) \*").replace("–", ", ")
    gains = drawn(looks._background, r"\* rng\.uniform" + pair + ", 3")
    blur = drawn(sensor, r"blur=float\(rng\.uniform\(0\.0, ([\d.]+)")
    noise = 100 * float(drawn(sensor, r"noise=float\(rng\.uniform\(0\.0, ([\d.]+)"))
    return [
        "**distance** {:.0f}–{:.0f} cm for `busybox`".format(*(100 * d for d in v.distance)),
        f"cabinet ≈ {scale['cabinet']:.0f}×, room ≈ {scale['room']:.0f}×",
        f"uniform in [−{-azimuth[0]:.0f}°, {azimuth[1]:.0f}°], positive towards",
        "uniform in [{:.0f}°, {:.0f}°] above the horizontal".format(*elevation),
        f"jittered by ±{100 * v.target_jitter:.0f} % of the door's width and height",
        f"vertical field of view {math.degrees(v.yfov):.0f}°",
        f"(brightness {looks.BAKED_AMBIENT:g}–1 by the face's orientation",
        "over x in [{}], y in [{}], z in [{}], normalised)".format(*direction),
        f"an ambient brightness {uniform(looks.random_appearance, 'ambient')}",
        f"background of any colour with channels {uniform(looks.random_appearance, 'background')}",
        f"gains {uniform(looks.random_appearance, 'tint')} on each colour channel",
        f"; {periods} periods across it",
        f"pale gains of contrast {contrast}",
        f"the door's colours times gains {uniform(varied, 'tint')} per channel",
        f"(at most {tilt}° from the board's normal)",
        f"(channels {pale} of the brightest)",
        f"| more lights | 0–{lights}, each",
        f"intensity {uniform(looks._light, 'intensity')} |",
        f"ambient {uniform(varied, 'ambient')}), or for {100 * looks.LIT_SHARE:.0f} % of the doors",
        f"(roughness {uniform(varied, 'roughness')}, metalness {uniform(varied, 'metallic')})",
        f"a {point:.0f} % chance of a point light",
        f"| distractors | 0–{distractors} boxes",
        "spheres of {:.0f}–{:.0f} % of the board's size".format(*(100 * float(x) for x in size)),
        f"clear of its sweep by {margin} sizes",
        f"a level uniform in [{level}] times gains {gains} per channel",
        f"Gaussian blur of σ up to {blur} px",
        f"exposure gain {uniform(sensor, 'exposure')} and gamma {uniform(sensor, 'gamma')}",
        f"Gaussian noise of σ up to {noise:.0f} % of full scale",
        f"scaled by {1 - jitter[0]:g}–{1 + jitter[0]:g}; principal point moved by up to"
        f" ±{100 * jitter[1]:.0f} % of the image height",
        f"edge pixels, blended by the {samples}× multisampling",
    ]


VIEWED = 100
"""The default dataset's first training doors whose views the text measures."""


@cache
def view_quotes() -> tuple[str, ...]:
    """The grasp point's place in the views of the first :data:`VIEWED` training doors of the
    default dataset: inside the frame, and visible (the stored ``keypoint_visible``)."""
    config = GenerateConfig()
    grasp = KEYPOINTS.index("handle")
    inside, visible = [], []
    for index in range(VIEWED):
        params, angles, cameras = door_views(config, "train", index)
        pixels, seen = view_keypoints(params, angles, cameras, config.resolution)
        with np.errstate(invalid="ignore"):  # NaN: behind the camera
            inside.append(
                np.all((pixels[:, grasp] >= 0) & (pixels[:, grasp] < config.resolution), -1)
            )
        visible.append(seen[:, grasp])
    inside, visible = np.array(inside), np.array(visible)
    assert visible.any(axis=1).all()  # "every door shows its handle"
    return (
        f"the default dataset's first {VIEWED} training doors ({inside.size} images of\n"
        f"`{config.preset}` doors, computed without rendering): the grasp point falls inside the"
        f" frame in {100 * inside.mean():.0f} % of the images and is visible (not hidden by the"
        f" leaf turned away) in {100 * visible.mean():.0f} %; every door shows its handle in at"
        f" least one of its {config.images} images.",
    )


def phrases() -> list[str]:
    return [*settings_quotes(), *schema_quotes(), *look_quotes(), *view_quotes(), *FACTS]


def test_every_number_of_dataset_md_is_rendered_from_its_file():
    assert_rendered(DOC.read_text(), phrases())


MUTATIONS = [
    ("| `--candidates` | 100 |", "| `--candidates` | 50 |"),  # a setting
    ("`schema_version` 4", "`schema_version` 5"),
    ("ambient 0.1–0.7", "ambient 0.1–0.8"),  # a look's range
    ("~2× slower", "~3× slower"),  # a benchmark
    (
        "visible (not hidden by the leaf turned away) in 74 %",
        "visible (not hidden by the leaf turned away) in 86 %",
    ),  # a computed share
    ("## Running on a cluster", "## Running on 2 clusters"),  # a number no phrase holds
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_dataset_md_fails(before, after):
    assert_change_fails(DOC.read_text(), before, after, phrases())
