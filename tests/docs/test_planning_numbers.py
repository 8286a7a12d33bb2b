"""Every number docs/planning.md states is rendered here from the file or the code it comes
from: a changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

The bounds come from ``planning.ActionSpace`` and ``planning.presets``, the gripper's limits
from ``planning.GripperLimits.for_preset`` and ``planning.planner.plan_profiles``, the contact
constants from ``planning.contact``, the sampling constants from ``ActionSpace``'s defaults, the
CLI's defaults from ``planning.rollout.__main__``; the uniform sampler's share of good actions
and the trajectories' sample counts are computed here, on the CLI's default sample (its doors,
actions and seed), as ``planning.landscape.reward_ratios`` and ``planning.planner.sample_times``
count them. The measured landscapes and outcome shares
(``python -m planning.rollout ...``, no committed record) are exploratory sentences that name
their command; where the text quotes one of their figures again, it is rendered from the
document's own table, so the two stay the same.
"""

from __future__ import annotations

import importlib
import inspect
import math
import re
from functools import cache

import numpy as np
import pytest
from _doc_numbers import ROOT, assert_change_fails, assert_rendered

import doors
import planning
from planning import actions, presets
from planning.actions import optimal_action
from planning.contact import GRASP_TOLERANCE, ContactModel
from planning.planner import GripperLimits, plan_profiles
from planning.rollout import CHUNK, Setup, rewards

DOC = ROOT / "docs" / "planning.md"
PRESETS = ("busybox", "cabinet", "room")
FACTS = (
    "psi = pi: hinge on the left;\npsi = 0: hinge on the right; pi/2, 3pi/2: horizontal axes",
    "psi = pi gives `(0, 0, -1)` and psi = 0 gives",  # the text's own definitions
    "goal from 0 to the largest opening limit",
    "around 0 or pi, each with probability 1/2",
    "Ruckig (community version, pip `ruckig`) 1-DoF",
    "[m/s^2]",  # units
    "[m/s^3]",
    "reads the 7 segment durations",  # a Ruckig profile's seven segments
    "The chosen range is 10-40 %",  # tests/planning/test_rollout.py holds it
    "(500 actions x 5 doors x 3 presets)",  # tests/planning/test_contact.py
    "perturbing 300 actions by 1e-6",
    "earns less than 20 % of the optimum",
    "its `radius` is 0 and its\n`goal` lies from 0 to",  # a line's layout
    "(a\nline's radius feature is 0), and a last feature that is 1 for a line and 0 for an arc",
    "(`tests/planning/test_rollout.py`, 5 sliders per preset;",
    "(mod 2 pi)",
    "(`Lines.arm` is 1, so",  # a line is planned in metres: its "arm" is one
    "and earn 0 (the peak at 0)",  # a line into the end it rests at
    "(the peak at 1)",
    "the doors' 10–40 % range",
    "`times`\n  (T,) [s], `gripper` (T, 3) the planned path, `handle` (T, 3)",  # array shapes
    "`event_point` (3,)",
    "exits with status 2",  # doors.cli's errors (tests/planning/test_rollout_cli.py)
    "![rollouts on busybox door 3",  # the transcript's --seed 3
    "1. **Follow.**",  # the text's own lists
    "2. **Slip**",
    "3. **Jam**",
    "4. **Limit",
)
"""Phrases whose numbers are the text's own, a definition, or a behaviour another test holds."""


def decimals(x: float) -> str:
    """A bound as the bounds table prints it: 3 decimals, 4 where that is exact."""
    return f"{x:.4f}" if round(x, 3) != x and round(x, 4) == x else f"{x:.3f}"


def doc_table(header: str) -> dict[str, list[str]]:
    """The rows (first cell -> the others) of the document's table under ``header``."""
    text = DOC.read_text().split(header, 1)[1].split("\n\n", 1)[0]
    rows = re.findall(r"^\| (.+) \|$", text, re.M)
    return {row.split(" | ")[0]: row.split(" | ")[1:] for row in rows}


def action_quotes() -> list[str]:
    rows = []
    for preset in PRESETS:
        space = planning.ActionSpace(preset)
        cells = [
            presets.handle_offset_range(preset),
            presets.opening_limit_range(preset),
            (space.low[1], space.high[1]),
            (space.low[2], space.high[2]),
        ]
        text = " | ".join(
            " - ".join("0" if v == 0 else decimals(v) for v in cell) for cell in cells
        )
        rows.append(f"| {preset} | {text} |")
    (factor,) = re.findall(r"([\d.]+) \* offset_hi", inspect.getsource(actions))
    space = planning.ActionSpace("busybox")
    options = importlib.import_module("planning.rollout.__main__").RolloutOptions()
    return [
        *rows,
        f"to {float(factor):g} times the largest",
        f"(standard deviation about {math.degrees(1 / math.sqrt(space.kappa)):.0f} degrees)",
        f"({options.doors} doors x {options.actions} actions per preset, seed {options.seed};",
        f"(uniform with probability {space.uniform_weight:g}, else von Mises",
        "(cabinet and room: {})".format(
            " and ".join("0" if a == 0 else "pi" for a in presets.slider_axis_angles("cabinet"))
        ),
        f"layout `(psi, radius, goal, primitive)` for both primitives, `primitive`"
        f" {actions.PRIMITIVES.index('arc')} an arc and {actions.PRIMITIVES.index('line')} a line",
    ]


def planner_quotes() -> list[str]:
    rows = []
    for preset in PRESETS:
        limits = GripperLimits.for_preset(preset)
        jerk = f"{limits.max_jerk:.2f}".rstrip("0")
        rows.append(
            f"| {preset} | {presets.length_scale(preset):.3f} | {limits.max_speed:.3f} |"
            f" {limits.max_acceleration:.3f} | {jerk} | {limits.control_rate:g} |"
        )
    (rate,) = {GripperLimits.for_preset(p).control_rate for p in PRESETS}
    reach = {p: presets.slider_reach_range(p) for p in PRESETS}
    digits = {"busybox": 3, "cabinet": 2, "room": 2}
    ranges = ", ".join("{} {:.{d}f}–{:.{d}f} m".format(p, *reach[p], d=digits[p]) for p in PRESETS)
    seconds = [
        float(
            plan_profiles(np.array([reach[p][1]]), np.ones(1), GripperLimits.for_preset(p)).total[0]
        )
        for p in PRESETS
    ]
    largest = [f"{reach[p][1]:.{digits[p]}f}" for p in PRESETS]
    return [
        *rows,
        f"the rate is\n{rate:g} Hz for all",
        f"(`SliderPreset.reach`: {ranges};",
        f"(table above: the door's length scale `L`, {rate:g} Hz)",
        "The largest\nreach of each preset, {}, {} and {} m,".format(*largest)
        + " takes {:.1f}, {:.1f} and {:.1f} s".format(*seconds),
        "(0.25 and 0.45 m, 0.70 and 1.10 m)".replace(
            "0.25 and 0.45", "{:.2f} and {:.2f}".format(*reach["cabinet"])
        ).replace("0.70 and 1.10", "{:.2f} and {:.2f}".format(*reach["room"])),
        f"evaluated in chunks of {CHUNK}",
    ]


def contact_quotes() -> list[str]:
    model = ContactModel.for_preset("busybox")
    (fallback,) = re.findall(
        r"grasp_tolerance=([\d.]+) \* length_scale", inspect.getsource(ContactModel)
    )
    half_angle = math.degrees(math.acos(model.jam_cosine))
    tolerances = ", ".join(f"{p} {GRASP_TOLERANCE[p]:g} m" for p in PRESETS)
    scale = {p: GRASP_TOLERANCE[p] / presets.length_scale(p) for p in ("busybox", "room")}
    jam_share = 4 * (90 - half_angle) / 360  # directions within the cone, either way
    lines = doc_table("| primitive on | outcome shares | best reward / optimum |")
    limits = re.findall(r"/ ([\d.]+) %", lines["lines on sliders (their own)"][0])
    transcript = DOC.read_text().split("--preset busybox --seed 3\n", 1)[1]
    axis = float(re.search(r"axis ([\d.]+) rad", transcript).group(1))
    psi = float(re.search(r"random 0  line psi=([\d.]+)", transcript).group(1))
    return [
        f"| grasp tolerance | {tolerances} |",
        f"(a preset without an entry: {float(fallback):g} L)",
        f"| friction coefficient mu | {model.friction:g} (friction-cone half-angle"
        f" {half_angle:.1f} deg) |",
        f"{1000 * GRASP_TOLERANCE['busybox']:.0f} mm is about {scale['busybox']:.2f} L on BusyBox"
        f" doors, {1000 * GRASP_TOLERANCE['room']:.0f} mm is {scale['room']:.2f} L on room doors",
        f"Jams are rare with mu = {model.friction:g}",
        f"{model.jam_cosine:.3f} for mu = {model.friction:g}, the cone's half-angle"
        f" {half_angle:.1f} deg",
        f"jams when it runs more than {half_angle:.1f} deg off the track\neither way, about"
        f" {100 * jam_share:.0f} % of the circle's directions",
        "a limit ({} and {} %, above)".format(*limits),
        f"Random 0 runs {math.degrees(abs(psi - (axis + math.pi))):.0f} deg off the track",
    ]


def rollout_sample() -> tuple[int, int, int]:
    """Doors per preset, actions per door and seed of ``python -m planning.rollout``'s
    defaults, the sample the computed figures below are drawn from."""
    options = importlib.import_module("planning.rollout.__main__").RolloutOptions()
    return options.doors, options.actions, options.seed


def uniform_share(preset: str = "busybox") -> float:
    """The share of actions uniform over the arc bounds (``ActionSpace.low``, ``high``) that
    earn more than half of their door's optimal reward, as ``reward_ratios`` counts it."""
    n_doors, n_actions, seed = rollout_sample()
    rng = np.random.default_rng(seed)
    space = planning.ActionSpace(preset)
    ratios = []
    for _ in range(n_doors):
        params = doors.DoorParams.sample(rng, preset)
        uniform = rng.uniform(space.low, space.high, (n_actions, space.width))
        values = rewards(
            params,
            np.concatenate([optimal_action(params)[None], uniform]),
            preset=preset,
            kinematics=doors.kinematics_for(params),
        )
        ratios.append(values[1:] / values[0])
    return float(np.mean(np.concatenate(ratios) > 0.5))


def trajectory_samples(preset: str) -> np.ndarray:
    """Samples of each planned trajectory of the default sampler's actions (the count of
    ``sample_times``' row before its padding: ``ceil(duration x rate) + 1``)."""
    n_doors, n_actions, seed = rollout_sample()
    rng = np.random.default_rng(seed)
    counts = []
    for _ in range(n_doors):
        setup = Setup.build(doors.DoorParams.sample(rng, preset), preset)
        _, profiles = setup.plan(setup.space.sample(rng, n_actions))
        counts.append(np.ceil(profiles.total * setup.limits.control_rate - 1e-9) + 1)
    return np.concatenate(counts)


@cache
def sampling_quotes() -> tuple[str, ...]:
    n_doors, n_actions, seed = rollout_sample()
    samples = {preset: trajectory_samples(preset) for preset in PRESETS}
    typical = np.median(np.concatenate(list(samples.values())))
    medians = ", ".join(f"{np.median(samples[p]):.0f} on {p}" for p in PRESETS[:-1])
    return (
        f"only about {100 * uniform_share():.1f} % of\nrandom actions earn more than half the"
        f" optimum on BusyBox-scale doors ({n_doors} doors x {n_actions} actions, seed {seed})",
        f"a\ntypical trajectory has about {round(typical, -2):.0f} samples (median {medians}, "
        f"{np.median(samples[PRESETS[-1]]):.0f} on {PRESETS[-1]}; {n_doors} doors x {n_actions}"
        f" actions per preset, seed {seed})",
    )


def phrases() -> list[str]:
    return [
        *action_quotes(),
        *planner_quotes(),
        *contact_quotes(),
        *sampling_quotes(),
        *FACTS,
    ]


def test_every_number_of_planning_md_is_rendered_from_its_file():
    assert_rendered(DOC.read_text(), phrases())


MUTATIONS = [
    ("| busybox | 0.040 - 0.1425 |", "| busybox | 0.040 - 0.1525 |"),  # a bound
    (
        "| room | 0.870 | 0.870 | 4.350 | 43.5 | 100 |",
        "| room | 0.870 | 0.870 | 4.350 | 43.5 | 50 |",
    ),
    ("takes 1.7, 1.5 and 1.6 s", "takes 1.7, 1.5 and 1.9 s"),  # a planned duration
    ("(66.7 and 62.0 %, above)", "(66.7 and 62.5 %, above)"),  # a quoted repeat
    ("only about 0.8 % of", "only about 0.4 % of"),  # a computed share
    ("(median 232 on busybox", "(median 235 on busybox"),  # a computed count
    ("## Interfaces", "## Interfaces (2)"),  # a number no phrase holds
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_planning_md_fails(before, after):
    assert_change_fails(DOC.read_text(), before, after, phrases())
