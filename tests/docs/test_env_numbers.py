"""Every number docs/env.md states is rendered here from the file or the code it comes from: a
changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

The environment's defaults come from ``doors.env.OpenDoorEnv``'s signature and the constants it
uses (``planning.regret``, ``doors.env.episode``, ``doors.data.channels``), the agents' from
``learning.adapt``'s defaults, the measured figures from docs/benchmarks.json (the "env" stage,
its targets from the figures' notes), the test's cycle count from tests/doors/test_env.py.
"""

from __future__ import annotations

import inspect
import json
import re

import pytest
from _doc_numbers import ROOT, assert_change_fails, assert_rendered

from doors.data.channels import SEGMENTATION_CLASSES
from doors.env import OpenDoorEnv
from doors.env.episode import EXECUTED, SCREENED
from learning.adapt.config import AdaptConfig
from planning.regret import OPENED_REGRET, TRY_CAP

DOC = ROOT / "docs" / "env.md"
FACTS = (
    "gymnasium 1.x's API",  # the version the environments follow (pyproject's gym extra)
    "those of test item 0 of a store",  # a sampled episode is item 0 (doors.env.episode)
    "a line's radius set to 0",  # a line has no radius (doors.env.nearest_valid)
    "with reward 0);",  # an autoreset step's reward (doors.env.vector)
    "(m, H, W, 3)",  # an RGB view's three channels
    "along each camera's axis, 0 where nothing is drawn",  # the depth channel's blank
)
"""Phrases whose numbers are the text's own or a behaviour another test holds
(tests/doors/test_env.py)."""


def benchmark(name: str) -> dict:
    """A figure of the committed benchmark record's "env" stage (docs/benchmarks.json)."""
    stage = json.loads((ROOT / "docs" / "benchmarks.json").read_text())["stages"]["env"]
    (figure,) = [f for f in stage["figures"] if f["name"] == name]
    return figure


def target(figure: dict) -> str:
    """The target a benchmark figure's note names."""
    found = re.search(r"target ([\d,.]+)", figure["note"])
    assert found is not None, figure
    return found.group(1)


def phrases() -> list[str]:
    defaults = {
        name: p.default for name, p in inspect.signature(OpenDoorEnv.__init__).parameters.items()
    }
    assert defaults["threshold"] == OPENED_REGRET and defaults["cap"] == TRY_CAP
    labels = ", ".join(f"{i} {name}" for i, name in enumerate(SEGMENTATION_CLASSES))
    tries = benchmark("native vector env: tries per CPU-second")
    reset = benchmark("reset / the store's rendering of the same door")
    doors = re.search(r"^(\d+) BusyBox doors", tries["note"])
    assert doors is not None
    views = re.search(
        r"\((\d+) views\)", benchmark(f"one reset ({defaults['images']} views)")["name"]
    )
    assert views is not None
    cycles = re.search(
        r"for _ in range\((\d+)\):\n\s+cycle\(\)", (ROOT / "tests/doors/test_env.py").read_text()
    )
    assert cycles is not None
    return [
        f"`images` ({defaults['images']}), `resolution` ({defaults['resolution']})",
        f"`threshold` ({defaults['threshold']:g}), `cap` ({defaults['cap']})",
        f'with `"segmentation"`: {labels} (a slider\'s carriage and knob are both'
        f" {SEGMENTATION_CLASSES.index('handle')})",
        f"computed at reset: {SCREENED} actions scored by the analytic model, the {EXECUTED} best",
        f"regret below `threshold`, by default {OPENED_REGRET:g}",
        f"truncated* after `cap` tries, by default {TRY_CAP}",
        f"runs {cycles.group(1)} reset/close cycles",
        f"makes about {round(tries['value'], -3):,.0f} tries per CPU-second with {doors.group(1)}"
        f" BusyBox doors ({tries['value']:,.0f} in docs/benchmarks.md; target {target(tries)})",
        f"a reset with {views.group(1)} views costs {reset['value']:.2f}× the store's own rendering"
        f" of the same door (target {target(reset)}×)",
        f"choosing among {AdaptConfig().candidates} fresh candidates",
        f"(the cap, {TRY_CAP}, where one never opened",
        *FACTS,
    ]


def test_every_number_of_env_md_is_rendered_from_its_file():
    assert_rendered(DOC.read_text(), phrases())


MUTATIONS = [
    ("(21,414 in", "(21,415 in"),  # a measured figure
    ("1.22× the store's", "1.32× the store's"),
    ("`resolution` (64)", "`resolution` (32)"),  # a setting
    ("the 10 best and", "the 20 best and"),
    ("## Agents", "## Agents 2"),  # a number no phrase holds
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_env_md_fails(before, after):
    assert_change_fails(DOC.read_text(), before, after, phrases())
