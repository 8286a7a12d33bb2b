"""Every number docs/physics.md states is rendered here from the file or the code it comes from:
a changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

The engines' agreement comes from docs/results/executors/agreement*.json, the gripper's and the
contact model's constants from ``planning.grasp.GripperConstants``, ``planning.contact`` and
``planning.mujoco_grasp``, the presets' ranges from ``doors.PRESETS`` and
``doors.SLIDER_PRESETS``, the cross-check's setup from ``bench.physics``' defaults, the analytic
side of PyBullet's one slider miss from the slider record's tries (``bench.executors``). The
cross-check's own figures (``python -m bench.physics``, whose JSON is not committed) are
exploratory sentences that name their command (so is the miss's PyBullet trace,
``python -m bench.slider_miss``); where the text quotes one of them again, it is
rendered from the results table, so the two stay the same.
"""

from __future__ import annotations

import inspect
import json
import re
from fractions import Fraction
from math import acos, degrees, pi
from statistics import median

import numpy as np
import pytest
from _doc_numbers import RESULTS, ROOT, assert_change_fails, assert_rendered, span

import doors
import planning
from bench import executors, physics
from planning.contact import GRASP_TOLERANCE, ContactModel
from planning.grasp import GripperConstants
from planning.mujoco_grasp import TIME_STEP
from planning.planner import GripperLimits
from planning.rollout import rollout

DOC = ROOT / "docs" / "physics.md"
FACTS = (
    "the links' default air damping (0.04)",  # PyBullet's default linear/angular damping
    "the path's first point (to 1 µm)",  # planning.bullet's check of the loaded grasp point
    "`gripper` (T, 3)",  # a path of 3-D points
    "the analytic model at 1×)",  # it lets go at the tolerance itself
    "built so that 10–40 % of actions",  # the range tests/planning/test_rollout.py holds
    "to within 1 % in PyBullet",  # tests/bench/test_physics.py, rel=0.01
    "(Spearman above 0.7)",  # tests/planning/test_executors.py
    "of 10 busybox sliders",
    "after 1 s under gravity alone",
    "three busybox sliders (seeds 2, 3, 4) with 11 random tries",
    "within 5 % and to at least 90 % of the engine's best",
    "correlation of all 36 tries above 0.7",
    "(`solref` 20 ms, impedance 0.9–0.95)",  # MuJoCo's default constraint softness
    # the targets for the sliders, as the text states them
    "a Spearman correlation of at least 0.85 for each engine over at least 300 tries",
    "1. **Coasting",  # the text's own lists
    "2. **The grasp pushes.**",
    "3. **Jams.**",
    "(see 3)",
    "1. take the door's angular speed",
    "2. add the coasting angle",
    "without damping, 0 for",
    "3. leave the other outcomes",
    "1. **The carriage rides",
    "2. **Damping and friction",
    "3. **MuJoCo's slide friction",
)
"""Phrases whose numbers are the text's own, an engine's default, or a behaviour another test
holds."""
LOAD = 0.1
"""The load [N] on the handle the text takes as its example (its own number, as a FACT)."""
MISS = 26
"""The slider (0-based, of ``bench.executors.door_tries``' for the slider record) that
``python -m bench.slider_miss`` names as PyBullet's one miss; the text's analysis of its analytic
try is rendered here (``slider_quotes``), its PyBullet trace is exploratory."""


def results_table() -> dict[str, str]:
    """The cross-check's results table (exploratory): figure -> value, as printed."""
    rows = re.findall(r"^\| (.+?) \| (.+?) \|$", DOC.read_text().split("## Method")[0], re.M)
    return {label.strip("*"): value.strip("*") for label, value in rows}


ROW = "| {} | {} | {:.3f} | {:.0f} % of {} sliders | {:.0f} % | {:.2f} / {:.1f} | {:.3f} |"
"""A row of the sliders' agreement table."""


def agreement(name: str) -> dict[str, dict]:
    """A committed executors record: engine -> its result, and the command under "command"."""
    record = json.loads((RESULTS / "executors" / name).read_text())
    return {"command": record["command"], **{r["engine"]: r for r in record["results"]}}


def setup_quotes() -> list[str]:
    options = inspect.signature(physics.cross_check).parameters
    pairs = physics.build_parser().get_default("pairs")
    rows = results_table()

    def table(label: str) -> str:
        (value,) = [v for k, v in rows.items() if k.endswith(label)]
        return value

    release = table("… PyBullet's reward taken when the gripper lets go (no coasting)")
    worst = table("optimal action in PyBullet / analytic, worst of the 300 doors")
    success = table("agreement on success (reward > ½ of the model's own optimum)")
    steps = re.search(r"at (\d+) steps", (ROOT / "docs" / "benchmarks.json").read_text())
    assert steps is not None
    rank = options["rank_doors"].default
    return [
        f'{pairs} random doors (`DoorParams.sample(rng, "busybox")`), each with one random action',
        f"seed {options['seed'].default}; plus {rank} further doors with"
        f" {options['rank_actions'].default} actions each",
        f"ranking: {rank} doors × {options['rank_actions'].default} actions",
        f"worst of the {pairs} doors",
        f"measures the same ratio per {steps.group(1)}-step trajectory",
        f"the rank correlation is {release}",
        f"(ratio {worst} on the worst of the {pairs} doors)",
        "That is {} of the {} mean difference".format(
            table("… of which the door coasting after the gripper let go"),
            table("mean (PyBullet − analytic) / optimum"),
        ),
        f"On the {rank} ranking doors",
        "(regret {} of the optimum, within-door Spearman {})".format(
            table("ranking: PyBullet regret of the action the analytic model picks / optimum"),
            table("median within-door Spearman"),
        ),
        f"agree on success for {float(success.removesuffix(' %')):.0f} % of the pairs",
    ]


def constants_quotes() -> list[str]:
    k = GripperConstants()
    tolerance = ContactModel.for_preset("busybox").grasp_tolerance
    assert tolerance == GRASP_TOLERANCE["busybox"]
    mm = f"{1000 * tolerance:g}"
    rng = np.random.default_rng(0)  # "at BusyBox scale": the median of the cross-check's doors
    stiffness = median(
        k.hand_stiffness(doors.DoorParams.sample(rng, "busybox")) for _ in range(300)
    )
    strength = k.grasp_strength(stiffness, tolerance)
    load = LOAD
    lag = GripperLimits().max_acceleration / (2 * np.pi * k.hand_frequency) ** 2
    step = Fraction(k.time_step).limit_denominator(10_000)
    friction = ContactModel.for_preset("busybox").friction
    door = doors.PRESETS["busybox"]
    sliders = doors.SLIDER_PRESETS
    friction_ratio = {name: span(p.friction_ratio, 1) for name, p in sliders.items()}
    assert friction_ratio["cabinet"] == friction_ratio["room"]
    (damping_rate,) = {"{:g}–{:g}".format(*p.damping_rate) for p in sliders.values()}
    return [
        f"Ruckig-timed at {GripperLimits().control_rate:g} Hz",
        f"`grasp_tolerance` ({mm} mm)",
        f"below 1e-3 rad/s, at most {k.settle_time:g} s",
        f"| `time_step` | {step} | s |",
        f"The hand's PD has `ω·dt = {2 * np.pi * k.hand_frequency * k.time_step:.2f}`",
        f"| `hand_mass_ratio` | {k.hand_mass_ratio:g} | – |",
        f"| `hand_frequency` | {k.hand_frequency:g} | Hz |",
        f"(~{stiffness / 1000:.0f} kN/m at BusyBox scale)",
        f"a {load:g} N load on the handle deflects the hand by ~{1e6 * load / stiffness:.0f} µm, a"
        f" {GripperLimits().max_acceleration:g} m/s² path acceleration lags by"
        f" ~{1000 * lag:.1f} mm",
        f"| `hand_damping_ratio` | {k.hand_damping_ratio:g} | – |",
        f"| `slide_fraction` | {k.slide_fraction:g} | – |",
        f"(~{strength:.0f} N at BusyBox scale, ~{round(strength / load, -1):.0f}× a {load:g} N"
        " load,",
        f"| grasp tolerance | {mm} | mm |",
        f"| `settle_time` | {k.settle_time:g} | s |",
        f"(coefficient {friction:g}) stops a door whose pull is more than"
        f" {degrees(acos(ContactModel.for_preset('busybox').jam_cosine)):.0f}° off",
        "(its ranges are {:g}–{:g} N·m·s/rad and {:g}–{:g} N·m)".format(
            *door.damping, *door.friction
        ),
        f"(busybox `friction_ratio` {friction_ratio['busybox']}, so a slider holds",
        f"cabinet and room {friction_ratio['room']}; `damping_rate` {damping_rate} for all)",
        f"faster than the {1000 * k.rest_speed:g} mm/s at which",
        f"read as 1e-3 m/s, at most {k.settle_time:g} s",
        f"released past the same tolerance; {1000 * TIME_STEP:g} ms steps)",
        f"inside the {mm} mm grasp tolerance",
    ]


def slider_quotes() -> list[str]:
    """The analytic side of PyBullet's one miss (slider :data:`MISS` of the slider record's
    tries): its analytic best line, where the analytic carriage stops, the hand's stiffness and
    the grasp's strength on that slider."""
    record = agreement("agreement_slider.json")["command"]
    options = {
        k: int(re.search(rf"--{k} (\d+)", record).group(1)) for k in ("doors", "actions", "seed")
    }
    params, actions = executors.door_tries(
        options["doors"], options["actions"], options["seed"], "slider"
    )[MISS]
    values = planning.rewards(params, actions, preset="busybox")
    best = actions[int(np.argmax(values))]
    off = degrees(abs((best[0] - params.axis_angle + pi) % (2 * pi) - pi))
    analytic = rollout(params, best, preset="busybox")
    assert analytic.outcome == "limit" and analytic.event_point is not None
    knob = analytic.handle[np.searchsorted(analytic.times, analytic.event_time)]
    gap = float(np.linalg.norm(analytic.event_point - knob))
    k = GripperConstants()
    stiffness = k.hand_stiffness(params)
    tolerance = ContactModel.for_preset("busybox").grasp_tolerance
    return [
        f"is slider {MISS} (0-based",
        f"runs {off:.1f} deg off the track and\n{1000 * best[2]:.1f} mm long, past the slider's"
        f" reach of {1000 * params.reach:.1f} mm",
        f"knob {1000 * gap:.1f} mm beside the gripper",
        f"with the full reach, {1000 * values.max():.1f} mm",
        f"hand's stiffness ({stiffness:.0f} N/m) puts about {stiffness * gap:.1f} N on the"
        f" {1000 * gap:.0f} mm across the track, far above the grasp's\nforce limit of"
        f" {k.grasp_strength(stiffness, tolerance):.2f} N",
    ]


def engine_quotes() -> list[str]:
    door = agreement("agreement.json")
    slider = agreement("agreement_slider.json")
    actions = re.search(r"--actions (\d+)", door["command"])
    slider_actions = re.search(r"--actions (\d+)", slider["command"])
    assert actions is not None and slider_actions is not None
    near = f"{100 * executors.NEAR_BEST:.0f} %"
    within = f"{100 * (1 - executors.NEAR_BEST):.0f} %"
    pb, mj = door["pybullet"], door["mujoco"]
    assert pb["same_best_share"] == mj["same_best_share"] == 1  # "on every door"
    assert all(slider[e]["optimum_near_best_share"] == 1 for e in ("pybullet", "mujoco"))
    rows = [
        ROW.format(
            engine,
            r["tries"],
            r["spearman"],
            100 * r["same_best_share"],
            r["doors"],
            100 * r["optimum_near_best_share"],
            1000 * r["mean_abs_difference"],
            1000 * r["max_abs_difference"],
            r["seconds_per_try"],
        )
        for engine, r in ((e, slider[e]) for e in ("pybullet", "mujoco"))
    ]
    return [
        f"On {pb['tries']} tries ({pb['doors']} BusyBox doors, {actions.group(1)} random actions",
        f"is {pb['spearman']:.3f} for PyBullet and {mj['spearman']:.3f} for MuJoCo",
        f"is within {within} of its own best",
        f"(mean absolute difference {1000 * mj['mean_abs_difference']:.1f} mm against PyBullet's"
        f" {1000 * pb['mean_abs_difference']:.1f} mm)",
        f"{slider['pybullet']['doors']} BusyBox sliders sampled from seed 0, each with"
        f" {slider_actions.group(1)} random lines",
        f"its optimal action, {slider['pybullet']['tries']} tries",
        "| same best try | optimum within 10 % of best |".replace("10 %", within),
        *rows,
        f"best try is at least {near} of the engine's own best on that slider",
        f'"Optimum within {within} of best"',
        f"is at least {near} of the engine's own best.",
        f"and the optimum within {within} of each engine's best on every slider",
        f"(PyBullet {pb['spearman']:.3f}, MuJoCo {mj['spearman']:.3f} over the same {pb['tries']}"
        " tries)",
        f'below the {near} of "same best try"; the optimum itself is within {within} of'
        " PyBullet's best",
    ]


def phrases() -> list[str]:
    return [
        *setup_quotes(),
        *constants_quotes(),
        *slider_quotes(),
        *engine_quotes(),
        *FACTS,
    ]


def test_every_number_of_physics_md_is_rendered_from_its_file():
    assert_rendered(DOC.read_text(), phrases())


MUTATIONS = [
    ("is 0.914 for PyBullet", "is 0.924 for PyBullet"),  # a committed result
    ("| mujoco | 360 | 0.976 |", "| mujoco | 360 | 0.977 |"),
    ("| `hand_frequency` | 10 | Hz |", "| `hand_frequency` | 12 | Hz |"),  # a setting
    ("| grasp tolerance | 12 | mm |", "| grasp tolerance | 9.1 | mm |"),
    ("correlation is 0.987, and", "correlation is 0.978, and"),  # a quoted repeat
    ("stiffness (269 N/m)", "stiffness (296 N/m)"),  # the miss's analytic side
    ("force limit of 0.32 N", "force limit of 0.23 N"),
    ("## Limitations of the reference", "## Limitations of the reference, 2"),  # no phrase
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_physics_md_fails(before, after):
    assert_change_fails(DOC.read_text(), before, after, phrases())
