"""Every number docs/conventions.md states is rendered here from the file or the code it comes
from: a changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

The action layout comes from ``planning.actions`` (``ACTION_COLUMNS``, ``PRIMITIVES``,
``ActionSpace.feature_dim``), the store's schema from ``doors.data.store`` and the label codes
from ``doors.data.channels``, ``doors.data.keypoints``, ``planning.OUTCOMES`` and
``doors.MECHANISMS``; the pinned trajectories' settings from tests/learning/trajectories.py and
tests/_rendered.py. The rest are the text's own definitions (:data:`FACTS`).
"""

from __future__ import annotations

import re

import pytest
from _doc_numbers import ROOT, assert_change_fails, assert_rendered

import doors
import planning
from doors.data import store
from doors.data.channels import SEGMENTATION_CLASSES
from doors.data.keypoints import KEYPOINTS
from planning.actions import ACTION_COLUMNS, PRIMITIVES
from planning.contact import OUTCOMES

DOC = ROOT / "docs" / "conventions.md"
FACTS = (
    "ψ ∈ [0, 2π) is measured",  # the angle's range, as the text defines it
    "ψ = π: a hinge on the left; ψ = 0: a hinge on the right; π/2 and 3π/2: horizontal axes",
    "by φ ∈ [0, θ̂]",
    "is 0.\n- The optimal action",  # a line's radius
    "to\n[-1, 1]",  # the features' range
    "a fifth\nfeature, 1 for a line and 0 for an arc",  # the primitive feature's coding
    "A line's radius feature is 0 (its radius bound is the\nconstant 0)",
    "| (N, m, H, W, 3) | uint8 | RGB images |",  # three colour channels
    "(0: nothing drawn)",  # the depth channel's blank
    "(`hinge_side`: 0 left, 1 right)",  # DoorParams' encoding
    "(RGB in [0, 1])",
    "(of 1e-3 for a loss near 0)",  # the pinned losses' tolerance (test_trajectories.py)
    "`exit_status`, 2 by default",  # doors.cli (tests/doors/test_cli.py)
    "print one line, exit status 2",
    "regret, RMSE, 95 % confidence half-widths",  # learning.metrics.ci95's level
)
"""Phrases whose numbers are the text's own definitions or a behaviour another test holds."""


def layout_quotes() -> list[str]:
    arc, line = (PRIMITIVES.index(p) for p in ("arc", "line"))
    width = len(ACTION_COLUMNS)
    arcs = planning.ActionSpace("busybox").feature_dim
    both = planning.ActionSpace("busybox", primitives=PRIMITIVES).feature_dim
    return [
        f"`primitive` {arc} is an **arc** (the door's\nprimitive), {line} a **line**",
        f"({width - 1}: arcs\nalone, {width}: both primitives)",
        f"`feature_dim` is {arcs} for arcs alone, {both} with the `primitive` column",
    ]


def schema_quotes() -> list[str]:
    doors_only, version = store.DOORS_ONLY_VERSION, store.SCHEMA_VERSION
    assert (doors_only, version) == store.READ_VERSIONS
    outcomes_version = doors_only - 1  # the version before the keypoint labels
    k = len(KEYPOINTS)
    labels = ", ".join(f"{i} {name}" for i, name in enumerate(SEGMENTATION_CLASSES))
    outcomes = ", ".join(f"{i} `{name}`" for i, name in enumerate(OUTCOMES))
    kinds = ", ".join(f"{i} {name}" for i, name in enumerate(doors.MECHANISMS))
    width = len(ACTION_COLUMNS) - 1  # a door store's arcs alone
    return [
        f"(int: {outcomes_version} added the outcomes, {doors_only} the keypoint labels,"
        f" {version}\nsliders; a store of doors alone is written as version {doors_only}",
        f"one with sliders as {version}; a reader reads {doors_only} and {version}",
        f"int8 ({kinds}, `doors.MECHANISMS`), holds {len(ACTION_COLUMNS)}-column actions",
        f"| (N, m, {k}, 2) | float32 |",
        f"| (N, m, {k}) | bool |",
        f"labels {labels} |",
        f"| `{{split}}/actions` | (N, n, {width}) | float32 |",
        f"`planning.OUTCOMES` ({outcomes}) |",
        f"| `{{split}}/optimal_action` | (N, {width}) | float32 |",
        "| `{split}/params/<colour>` | (N, 3) | float64 |",  # an RGB triple
        f"| `test/candidates` | (N, C, {width}) | float32 |",
    ]


def suite_quotes() -> list[str]:
    helper = (ROOT / "tests" / "learning" / "trajectories.py").read_text()
    rendered = (ROOT / "tests" / "_rendered.py").read_text()
    epochs = re.search(r"epochs=(\d+),", helper)
    batch = re.search(r"batch_size=(\d+),", helper)
    px = re.search(r"def rendered_config_64\(\).*?resolution=(\d+)", rendered, re.S)
    changes = re.findall(r'"(lr|kl_anneal_fraction) ([\d.]+) %"', helper)
    test_jobs = re.search(r"^TEST_JOBS \?= (\d+)$", (ROOT / "Makefile").read_text(), re.M)
    assert epochs and batch and px and changes and test_jobs
    lr, kl = dict(changes)["lr"], dict(changes)["kl_anneal_fraction"]
    return [
        f"a rendered store, a {px.group(1)} px one",
        f"{epochs.group(1)} epochs (batch {batch.group(1)}, one thread)",
        f"its {px.group(1)} px\nstore",
        f"(a {lr} % change of the learning\nrate, a {kl} % change of `kl_anneal_fraction`",
        f"pytest-xdist workers ({test_jobs.group(1)} by default;",  # the Makefile's TEST_JOBS
    ]


def phrases() -> list[str]:
    return [*layout_quotes(), *schema_quotes(), *suite_quotes(), *FACTS]


def test_every_number_of_conventions_md_is_rendered_from_its_file():
    assert_rendered(DOC.read_text(), phrases())


MUTATIONS = [
    ("`feature_dim` is 4 for arcs alone", "`feature_dim` is 3 for arcs alone"),  # the code's
    ("a reader reads 3 and 4", "a reader reads 2 and 4"),  # a schema constant
    ("3 epochs (batch 2,", "3 epochs (batch 4,"),  # a test's setting
    ("## Labeled subset", "## Labeled subset 1"),  # a number no phrase holds
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_conventions_md_fails(before, after):
    assert_change_fails(DOC.read_text(), before, after, phrases())
