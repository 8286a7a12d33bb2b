"""Every number docs/results/renderers_randomised/README.md states is rendered here from the file
it comes from: a changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

The fixed look's figures are docs/results/renderers/renderers.json's, the randomised look's
this set's ``renderers.json`` and ``frontend_rand_s0/``.
"""

from __future__ import annotations

import math

import pytest
from _doc_numbers import RESULTS, assert_change_fails, assert_rendered, load, span

README = RESULTS / "renderers_randomised" / "README.md"
FACTS = (
    "(2026-12-21, issue 30)",  # the issue the set answers
    "within issue 27's 0.35.",  # issue 27's acceptance threshold, as the issue states it
)
"""Phrases whose numbers are the text's own (the issues it cites and their criterion)."""


def keypoints(figures: dict) -> list[float]:
    """The median keypoint errors in the table's order (hinge top ... handle)."""
    errors = figures["keypoint_median_px"]
    assert list(errors) == ["hinge_top", "hinge_bottom", "free_top", "free_bottom", "handle"]
    return list(errors.values())


def row(figures: dict, digits: int, bold: bool = False) -> str:
    """The table's cells of ``figures`` from the keypoints on."""
    mark = "**" if bold else ""
    geometry = figures["geometry_error_spread"]
    cells = [
        ", ".join(f"{v:.{digits}f}" for v in keypoints(figures)),
        f"{geometry['handle_offset']:.3f}",
        f"{geometry['width']:.3f}",
    ]
    return " | ".join(f"{mark}{cell}{mark}" for cell in cells) + " |"


def bounds(values: list[float]) -> str:
    """``15–23``: whole numbers the values lie between."""
    return f"{math.floor(min(values))}–{math.ceil(max(values))}"


def phrases() -> list[str]:
    fixed = load("renderers/renderers.json")
    randomised = load("renderers_randomised/renderers.json")
    own = load("renderers_randomised/frontend_rand_s0/report.json")
    seed = load("renderers_randomised/frontend_rand_s0/config.json")["seed"]
    blind = bounds(keypoints(fixed["mujoco"]))
    offset = {
        (look, images): figures[images]["geometry_error_spread"]["handle_offset"]
        for look, figures in (("fixed", fixed), ("randomised", randomised))
        for images in ("pyrender", "mujoco")
    }
    before, after = (span(keypoints(f["pyrender"]), 1) for f in (fixed, randomised))
    return [
        f"same views {blind} px off",
        f"configuration (seed {seed}, the defaults)",
        f"| the store's (pyrender) | {row(fixed['pyrender'], 2)}",
        f"| MuJoCo's renders | {row(fixed['mujoco'], 1)}",
        f"| the store's (pyrender, fixed look) | {row(randomised['pyrender'], 2)}",
        f"| **MuJoCo's renders** | {row(randomised['mujoco'], 2, bold=True)}",
        f"reads the handle offset to {own['test_error']['handle_offset']:.3f} of its spread and"
        f" the width to {own['test_error']['width']:.3f}",
        f"from {blind} px to {span(keypoints(randomised['mujoco']), 1)} px off",
        f"the handle offset from {offset['fixed', 'mujoco']:.2f} of its spread to"
        f" {offset['randomised', 'mujoco']:.2f}:",
        f"({before} px → {after} px; handle offset {offset['fixed', 'pyrender']:.3f} →"
        f" {offset['randomised', 'pyrender']:.3f})",
        *FACTS,
    ]


def test_every_number_of_the_renderers_randomised_readme_is_rendered_from_its_file():
    assert_rendered(README.read_text(), phrases())


MUTATIONS = [
    ("4.63, 2.88, 3.04**", "4.63, 2.89, 3.04**"),  # a result
    ("offset to 0.294 of", "offset to 0.284 of"),
    ("(seed 0, the defaults)", "(seed 1, the defaults)"),  # a setting
    ("2.3–4.6 px off", "2.3–4.7 px off"),
    ("**What it says.**", "**What it says (2).**"),  # a number no phrase holds
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_the_renderers_randomised_readme_fails(before, after):
    assert_change_fails(README.read_text(), before, after, phrases())
