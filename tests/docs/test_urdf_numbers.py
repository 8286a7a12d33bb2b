"""Every number docs/urdf.md states is rendered here from the file or the code it comes from: a
changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

The presets' ranges come from ``doors.PRESETS`` and ``doors.SLIDER_PRESETS``, spelled as
doors/params.py and doors/slider.py spell them (their literals, read with ``ast``); the masses,
damping and friction the tables quote are the extremes of :data:`SAMPLES` draws per preset from
``default_rng(0)``, as the text says. The joints' limits and the digits written come from
``doors.urdf`` and ``doors.mjcf``, the fields' defaults from ``SliderParams``, the gripper's and
MuJoCo's constants from ``planning.grasp`` and ``planning.mujoco_grasp``. The cross-engine
checks' settings, and the agreement their docstrings record as measured, come from
tests/doors/test_cross_engine.py and tests/planning/test_executors.py; the library versions
from docs/benchmarks.json's machine record. What the engines' notes measure is measured here:
PyBullet's recomputed inertias and the error of MuJoCo's default digits over :data:`DRAWS`
mechanisms from ``default_rng(SEED)`` (the text's protocol), and the slider cross-check's worst
errors with test_cross_engine.py's own readers, sliders and seed (2 s of CPU). MuJoCo's
versions, which no record holds, and the PyBullet slide's times (``python -m
bench.slider_release``) sit in exploratory sentences that name their commands.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import json
import math
import re
import tempfile
import xml.etree.ElementTree as ET
from functools import cache
from pathlib import Path

import mujoco
import numpy as np
import pybullet
import pytest
from _doc_numbers import ROOT, assert_change_fails, assert_rendered, sibling

import doors
from doors import mjcf, slider, urdf
from planning import mujoco_grasp
from planning.grasp import GripperConstants

DOC = ROOT / "docs" / "urdf.md"
CROSS_ENGINE = ROOT / "tests" / "doors" / "test_cross_engine.py"
EXECUTORS = ROOT / "tests" / "planning" / "test_executors.py"
SAMPLES = 3000
"""Draws per preset whose extremes the presets tables quote (the text's own protocol)."""
FACTS = (
    "exits with status 2",  # doors.cli's one-line errors (tests/doors/test_cli.py holds them)
    "exit status 2)",
    "a limit outside (0, π]",  # DoorParams' validation, as the text states the interval
    "a fixed base reports mass 0",  # test_pybullet_reports_a_fixed_base_as_massless
    "the fixed base reports mass 0",
    "colours are RGB in [0, 1]",  # the definitions of the slider's fields
    "| in [0, 1] |",
    "(q = 0): 0 at the track's start (it moves only along `+axis`), 0.5 in the middle, 1 at its"
    " end",
    "| rad, in [0, 2π) |",
    "(0: to the robot's right, π/2: up, π: left)",
    "the grasp point at q = 0",
    "only when `axis_angle` is 0.",
    "`rest_fraction` at most 1; `axis_angle` below 2π;",  # the validation's intervals
    "colours three values in [0, 1].",
    "`axis_angle` uniform in [0, π)",  # the busybox preset's draw (rng.uniform(0, pi))
    # CPP's generator (robustrobotics/honda_cmm), as the text cites it
    "an angle uniform in [0, π), with limits ±travel/2",
    "damping and friction at 1 and its handle's mass at 0.1 kg",
    "a `friction_ratio` above 1 holds",  # friction above the whole weight: the argument's own
    "Index 4 of `getLinkState` is the URDF link frame's origin, the grasp point; index 0 is the"
    " centre of mass.",  # PyBullet's API
    "`handle` is link 0, the child of joint 0.",  # the slider's one joint
    "(q = `upper` + 0.1 m is accepted)",  # the probe the example makes
    "instead of 0 the motor",  # the example's force=0 above
    # MuJoCo's defaults for a joint's frictionloss
    "(`solref` (0.02 s, 1), `solimp` (0.9, 0.95, 0.001, 0.5, 2))",
)
"""Phrases whose numbers are the text's own, an engine's or CPP's, or a behaviour another test
holds."""
DRAWS, SEED = 20, 0
"""Doors of each preset, or ``cabinet`` sliders, from ``default_rng(SEED)`` whose loads the
engines' notes measure (the text's own protocol): PyBullet's recomputed inertias, MuJoCo's 6
digits."""
ROUNDING_ULPS = 4
"""How far "float64 rounding" reaches: a few ulps of the largest coordinate (one was measured)."""


def sci(x: float) -> str:
    """``1e-9``, ``1.2e-7``: as the text writes a small number."""
    mantissa, exponent = f"{x:.1e}".split("e")
    return f"{mantissa.removesuffix('.0')}e{int(exponent)}"


def sci_bound(x: float) -> str:
    """:func:`sci` rounded up: what ``≤`` may say of a measured worst case."""
    exponent = math.floor(math.log10(x))
    tenths = math.ceil(round(x / 10.0**exponent * 10, 9))
    if tenths >= 100:
        tenths, exponent = 10, exponent + 1
    return f"{tenths / 10:.1f}".removesuffix(".0") + f"e{exponent}"


def sig2(x: float) -> str:
    """Two significant digits, whole units from 100 (``0.052``, ``0.70``, ``13``, ``148``)."""
    if x == 0:
        return "0"
    if x >= 100:
        return f"{x:.0f}"
    return f"{x:.{max(0, 1 - math.floor(math.log10(x)))}f}"


def masses(values: list[float], unit: str = "") -> str:
    """A range of masses [kg], in grams where the least is below 100 g unless ``unit`` says."""
    unit = unit or ("g" if min(values) < 0.1 else "kg")
    scale = 1000 if unit == "g" else 1
    return f"{sig2(scale * min(values))}–{sig2(scale * max(values))} {unit}"


@cache
def literals(module: str, call: str) -> dict[str, dict[str, tuple[str, ...]]]:
    """Each preset's ranges as its module spells them: preset name -> field -> (low, high)."""
    source = (ROOT / module).read_text()
    found = {}
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == call:
            fields = {k.arg: k.value for k in node.keywords}
            found[fields["name"].value] = {
                name: tuple(ast.get_source_segment(source, e) for e in value.elts)
                for name, value in fields.items()
                if isinstance(value, ast.Tuple)
            }
    return found


def spelled(preset, module: str, call: str, field: str) -> str:
    """``low–high`` of a preset's range as the code spells it (checked against its value)."""
    low, high = literals(module, call)[preset.name][field]
    assert (float(low), float(high)) == getattr(preset, field)
    return f"{low}–{high}"


def door_range(preset: doors.params.Preset, field: str) -> str:
    return spelled(preset, "doors/params.py", "Preset", field)


def slider_range(preset: doors.slider.SliderPreset, field: str) -> str:
    return spelled(preset, "doors/slider.py", "SliderPreset", field)


def plain(bounds: tuple[float, float]) -> str:
    return "{:g}–{:g}".format(*bounds)


@cache
def sampled(kind: str, name: str) -> tuple:
    """:data:`SAMPLES` draws of a preset from ``default_rng(0)``."""
    rng = np.random.default_rng(0)
    record = doors.DoorParams if kind == "door" else doors.SliderParams
    return tuple(record.sample(rng, name) for _ in range(SAMPLES))


def door_quotes() -> list[str]:
    rows, offsets, margins, leaf_density, handle_density = [], [], [], [], []
    for name, p in doors.PRESETS.items():
        drawn = sampled("door", name)
        leaf = " × ".join(door_range(p, f) for f in ("width", "height", "thickness"))
        handle = ", ".join(
            door_range(p, f) for f in ("handle_length", "handle_radius", "handle_standoff")
        )
        limit = "{:.0f}–{:.0f}°".format(*map(math.degrees, p.opening_limit))
        rows.append(
            f"| {leaf} | {masses([d.door_mass for d in drawn], 'kg')} | {handle} |"
            f" {masses([d.handle_mass for d in drawn])} | {limit} | {plain(p.damping)} |"
            f" {plain(p.friction)} |"
        )
        offsets.append(
            "{:.0f}–{:.0f} % ({})".format(*(100 * v for v in p.handle_offset_fraction), name)
        )
        margins.append(door_range(p, "board_margin"))
        leaf_density.append(plain(p.density))
        handle_density.append(plain(p.handle_density))
    (heights,) = [door_range(p, "handle_height") for p in doors.PRESETS.values() if p.handle_height]
    return [
        *rows,
        f"the extremes of {SAMPLES} doors per preset",
        "The handle sits at {}, {} or {} of the width".format(*offsets),
        f"(room: its centre {heights} m above",
        "The board shows {}, {} or {} m around the leaf".format(*margins),
        "Densities: leaf and board {}, {}, {} kg/m³; handle {} (plastic), {} (aluminium to steel),"
        " {} kg/m³ (steel)".format(*leaf_density, *handle_density),
    ]


def slider_quotes() -> list[str]:
    presets = doors.SLIDER_PRESETS
    rows, margins, boards, density, knob, raised = [], [], [], [], [], {}
    for name, p in presets.items():
        drawn = sampled("slider", name)
        moving = [s.moving_mass for s in drawn]
        damping = f"{sig2(p.damping_rate[0] * min(moving))}–{sig2(max(s.damping for s in drawn))}"
        friction = [s.friction for s in drawn]
        if p.axis_angles is None:
            direction = "any: `axis_angle` uniform in [0, π)"
        else:
            angles = " or ".join("0" if a == 0 else {math.pi: "π"}[a] for a in p.axis_angles)
            direction = f"horizontal: `axis_angle` {angles}"
        carriage = " × ".join(
            slider_range(p, f) for f in ("carriage_length", "carriage_width", "carriage_thickness")
        )
        rows.append(
            f"| {slider_range(p, 'travel')} | "
            + ("the middle" if p.rest_fraction == 0.5 else "one end, closed")
            + f" (`rest_fraction` {p.rest_fraction:g}) | {direction} | {carriage} |"
            f" {slider_range(p, 'handle_radius')}, {slider_range(p, 'handle_standoff')} |"
            f" {masses(moving)} | {plain(p.damping_rate)} → {damping} |"
            f" {slider_range(p, 'friction_ratio')} → {sig2(min(friction))}–{sig2(max(friction))} |"
        )
        margins.append(slider_range(p, "board_margin"))
        boards.append(slider_range(p, "board_thickness"))
        density.append(plain(p.density))
        knob.append(plain(p.handle_density))
        raised[name] = sum(s.handle_standoff == 1.5 * s.carriage_thickness for s in drawn)
    busybox, cabinet, room = (presets[n] for n in ("busybox", "cabinet", "room"))
    assert busybox.axis_angles is None and raised["busybox"] == 0  # "never in busybox"
    assert cabinet.friction_ratio == room.friction_ratio
    (choices,) = {len(p.axis_angles) for p in (cabinet, room)}
    ((right, left),) = {p.axis_angles for p in (cabinet, room)}
    assert left == math.pi
    (standoff,) = re.findall(
        r"max\(uniform\(self\.handle_standoff\), ([\d.]+) \* thickness\)",
        inspect.getsource(slider.SliderPreset.sample),
    )
    k = GripperConstants()
    assert k.slide_fraction == 0.1  # "its grip a tenth of that stiffness"
    defaults = {f.name: f.default for f in dataclasses.fields(doors.SliderParams)}
    example = re.search(
        r'SliderParams\.sample\(np\.random\.default_rng\((\d+)\), preset="(\w+)"\)',
        DOC.read_text(),
    )
    assert example is not None
    tilted = doors.SliderParams.sample(
        np.random.default_rng(int(example.group(1))), example.group(2)
    )
    along = tilted.moving_mass * slider.GRAVITY * abs(math.sin(tilted.axis_angle))
    slope = math.degrees(min(tilted.axis_angle, math.pi - tilted.axis_angle))
    ratio = room.friction_ratio
    return [
        *rows,
        f"uniformly and `g = doors.slider.GRAVITY` = {slider.GRAVITY:g} m/s²",
        f"the extremes of {SAMPLES} sliders per preset",
        f"draws a travel uniform in {plain(tuple(2 * v for v in busybox.travel))} m",
        f"here at half that travel, {slider_range(busybox, 'travel')} m,",
        f"to the robot's right for `axis_angle` {right:g}, to its left for π (each with"
        f" probability 1/{choices})",
        f"(the track's middle {slider_range(room, 'track_height')} m above",
        f"a room one up to {sig2(max(s.moving_mass for s in sampled('slider', 'room')))} kg",
        f"a hand of {k.hand_mass_ratio:g} × `moving_mass`, its stiffness for"
        f" {k.hand_frequency:g} Hz",
        f"at least {busybox.friction_ratio[0] - 1:.1f} g, plus the damping",
        f"a `friction_ratio` of {slider_range(room, 'friction_ratio')} stops a released carriage"
        " at {:.1f}–{:.1f} m/s²".format(*(slider.GRAVITY * r for r in ratio)),
        "showing {} (busybox), {} (cabinet) or {} m (room)".format(*margins),
        "board thickness {}, {} or {} m".format(*boards),
        f"at least {standoff} × `carriage_thickness`, clear of the carriage's front at"
        f" {1 + slider.RAIL_FRACTION:g} ×",
        "{:.1f} % and {:.1f} % of the {}, never in".format(
            100 * raised["cabinet"] / SAMPLES, 100 * raised["room"] / SAMPLES, SAMPLES
        ),
        "Densities: board and carriage {}, {}, {} kg/m³; knob {} (plastic), {} (aluminium to"
        " steel), {} kg/m³ (steel)".format(*density, *knob),
        f"the board and the carriage (default {defaults['density']:g})",
        f"the knob (default {defaults['handle_density']:g})",
        f"viscous damping of the slide (default {defaults['damping']:g};",
        f"Coulomb friction of the slide (default {defaults['friction']:g};",
        f"`doors.slider.RAIL_FRACTION` = {slider.RAIL_FRACTION:g})",
        f"(busybox, seed {example.group(1)}, unless said)",
        f"on a track {slope:.0f}° from horizontal",
        f"although its {tilted.friction:.3f} N of friction is {tilted.friction / along:.1f} times"
        f" its {along:.3f} N weight along the track",
    ]


def body(source: str, name: str) -> str:
    """The source of the function ``name`` in ``source`` (up to the next top-level line)."""
    match = re.search(rf"^def {name}\(.*?(?=^\S|\Z)", source, re.M | re.S)
    assert match is not None, name
    return match.group()


def engine_quotes() -> list[str]:
    digits = re.search(r'f"\{float\(v\):\.(\d+)g\}"', inspect.getsource(urdf._vec))
    default = re.search(r"at MuJoCo's default \((\d+) digits\)", inspect.getsource(mjcf))
    cross = CROSS_ENGINE.read_text()
    executors = EXECUTORS.read_text()
    found = {
        key: re.search(pattern, text)
        for key, pattern, text in (
            ("doors", r"DOORS_PER_PRESET = (\d+)", cross),
            ("relative", r"RELATIVE = (\S+)", cross),
            ("metres", r"HANDLE_METRES = (\S+)", cross),
            ("angles", r"ANGLE_FRACTIONS = np\.linspace\(0\.0, 1\.0, (\d+)\)", cross),
            ("sliders", r"SLIDERS_PER_PRESET = (\d+)", cross),
            ("travel", r"TRAVEL_FRACTIONS = np\.linspace\(0\.0, 1\.0, (\d+)\)", cross),
            ("pinocchio", r"<= (\S+) for\s+Pinocchio", cross),
            ("mjcf", r"<= (\S+)\s+for the MJCF", cross),
            ("fused", r"<= (\S+) for MuJoCo's fused URDF import", cross),
            ("float32", r"PyBullet to (\S+) m at room scale", cross),
            (
                "rail",
                r"for seed in range\((\d+)\)\]\n.*\n.*\"RAIL_FRACTION\", ([\d.]+)\)",
                executors,
            ),
        )
    }
    assert digits and default and all(found.values()), found
    g = {key: m.group(1) for key, m in found.items()}
    assert int(g["angles"]) == 5  # "at five hinge angles"
    relative, metres = float(g["relative"]), float(g["metres"])
    travel = body(cross, "test_sliders_handle_agrees_in_every_engine_over_the_whole_travel")
    joint = body(cross, "test_the_sliders_joint_and_handle_mean_the_same_in_every_engine")
    (seed,) = re.findall(r"default_rng\((\d+)\)", travel)
    (joint_seed,) = re.findall(r"default_rng\((\d+)\)", joint)
    (joint_sliders,) = re.findall(r"for index in range\((\d+)\)", joint)
    rail_sliders, flush = found["rail"].groups()
    tests = re.findall(r"^def (test_\w+)", cross, re.M)
    assert all("slider" in t for t in tests[-2:]) and "slider" not in tests[-3]  # "last two"
    libraries = json.loads((ROOT / "docs" / "benchmarks.json").read_text())["machine"]["libraries"]
    versions = "Pinocchio {}, yourdfpy {}, PyBullet {}".format(
        *(libraries[k] for k in ("pin", "yourdfpy", "pybullet"))
    )
    full = mjcf.FULL_PRECISION
    solimp = mujoco_grasp.FRICTION_SOLIMP
    return [
        f"effort {urdf.HINGE_EFFORT:g} N·m, velocity {urdf.HINGE_VELOCITY:g} rad/s",
        f"effort {urdf.SLIDE_EFFORT:g} N, velocity {urdf.SLIDE_VELOCITY:g} m/s",
        f"(±{urdf.SLIDE_EFFORT:g} N, from the effort)",
        f"written with {digits.group(1)} significant digits",
        f"with {digits.group(1)} significant digits",
        f"the URDF's {digits.group(1)}-digit numbers",
        f"loads {g['doors']} sampled doors of each preset",
        f"against the URDF's numbers to {sci(relative)} relative",
        f"against Pinocchio's to {1e6 * metres:g} µm",
        f"with pip's {versions}",
        f"with {versions}",
        f"read, kept to ≤ {g['pinocchio']}",
        f"agree to ≤ {g['fused']} once rotated back",
        f"the same storage, ≤ {g['mjcf']}",
        f"rounded to float32: {g['float32']} m at room scale",
        f"MuJoCo writes {default.group(1)} significant digits by default"
        f" (1e-{default.group(1)} relative,",
        f"`door_mjcf` writes {full}, so",
        f"(with a warning, and {default.group(1)} digits, where",
        f"MuJoCo's {default.group(1)} default digits against `mechanism_mjcf`'s {full})",
        f"the travel of {rail_sliders} busybox sliders",
        f"(`RAIL_FRACTION` {float(flush):g};",
        f"faster than the sim's {1000 * GripperConstants().rest_speed:g} mm/s rest speed",
        f"of its {1000 * mujoco_grasp.TIME_STEP:g} ms steps, and {solimp[0]:g}–{solimp[1]:g} of",
        f"For {g['sliders']} sliders of each preset (seed {seed}) it computes the grasp point"
        f" at {g['travel']} points",
        f"holds each to Pinocchio's to {sci(metres)} m",
        f"For {joint_sliders} sliders of each preset (seed {joint_seed}) it holds",
        f"to {sci(relative)} relative, in Pinocchio",
    ]


def pybullet_ratios(client: int, folder: Path, kind: str, preset: str) -> list[dict]:
    """Per mechanism, link -> PyBullet's moments of inertia loaded without
    ``URDF_USE_INERTIA_FROM_FILE`` over the URDF's, for :data:`DRAWS` of ``preset``."""
    cross = sibling("doors", "test_cross_engine")
    record = doors.DoorParams if kind == "door" else doors.SliderParams
    rng, found = np.random.default_rng(SEED), []
    for index in range(DRAWS):
        text = doors.mechanism_urdf(record.sample(rng, preset))
        path = folder / f"{kind}_{preset}_{index}.urdf"  # a path of its own: PyBullet caches
        path.write_text(text)
        loaded = pybullet.loadURDF(str(path), useFixedBase=True, physicsClientId=client)
        stated = cross.urdf_bodies(ET.fromstring(text))
        ratios = {}
        for joint in range(pybullet.getNumJoints(loaded, physicsClientId=client)):
            link = pybullet.getJointInfo(loaded, joint, physicsClientId=client)[12].decode()
            moments = pybullet.getDynamicsInfo(loaded, joint, physicsClientId=client)[2]
            ratios[link] = np.array(moments) / np.diag(stated[link].inertia)
        pybullet.removeBody(loaded, physicsClientId=client)
        found.append(ratios)
    return found


def default_digits_error() -> float:
    """The largest distance [m] between the grasp points of the MJCF MuJoCo writes at its default
    digits and of ``door_mjcf``'s, at the cross-check's hinge angles, over :data:`DRAWS` room
    doors."""
    cross = sibling("doors", "test_cross_engine")
    rng, worst = np.random.default_rng(SEED), 0.0
    for _ in range(DRAWS):
        params = doors.DoorParams.sample(rng, "room")
        spec = mujoco.MjSpec.from_string(doors.door_urdf(params))
        spec.compiler.fusestatic = False  # as door_mjcf, but its digits left as MuJoCo has them
        spec.compile()
        default, full = spec.to_xml(), doors.door_mjcf(params)
        assert default != full
        low, high = (cross.mujoco_mjcf_view(t, params).handle for t in (default, full))
        worst = max(worst, float(np.max(np.abs(low - high))))
    return worst


def slider_errors(client: int, folder: Path) -> dict[tuple[str, str], float]:
    """(preset, engine) -> the largest distance [m] from Pinocchio's grasp point, as
    test_cross_engine.py's slider travel test computes them (its sliders, seed and points)."""
    cross = sibling("doors", "test_cross_engine")
    test = "test_sliders_handle_agrees_in_every_engine_over_the_whole_travel"
    (seed,) = re.findall(r"default_rng\((\d+)\)", body(CROSS_ENGINE.read_text(), test))
    worst: dict[tuple[str, str], float] = {}
    for preset in sorted(doors.SLIDER_PRESETS):
        rng = np.random.default_rng(int(seed))
        for index in range(cross.SLIDERS_PER_PRESET):
            params = doors.SliderParams.sample(rng, preset)
            path = folder / f"travel_{preset}_{index}.urdf"
            positions = cross.slider_handle_positions(params, client, path)
            reference = positions.pop("pinocchio")
            positions["closed form"] = (
                params.rest_point + cross.slider_travel(params)[:, None] * params.axis
            )
            ulp = np.spacing(np.max(np.abs(reference)))
            for engine, rows in positions.items():
                error = float(np.max(np.abs(rows - reference)))
                if engine in ("yourdfpy", "mujoco urdf", "mujoco mjcf"):  # "float64's rounding"
                    assert error <= ROUNDING_ULPS * ulp, (preset, index, engine, error)
                worst[preset, engine] = max(worst.get((preset, engine), 0.0), error)
    return worst


@cache
def measured() -> tuple[list[dict], list[dict], float, dict[tuple[str, str], float]]:
    """What the engines' notes measure, loading the mechanisms here (2 s of CPU)."""
    client = pybullet.connect(pybullet.DIRECT)
    try:
        with tempfile.TemporaryDirectory() as folder:
            door = [
                r for name in sorted(doors.PRESETS)
                for r in pybullet_ratios(client, Path(folder), "door", name)
            ]  # fmt: skip
            cabinet = pybullet_ratios(client, Path(folder), "slider", "cabinet")
            travel = slider_errors(client, Path(folder))
    finally:
        pybullet.disconnect(client)
    return door, cabinet, default_digits_error(), travel


def measured_quotes() -> list[str]:
    door, cabinet, digits_error, travel = measured()
    # "the leaf, one box, agrees" (to the URDF's 12 digits)
    assert all(np.allclose(r["door"], 1.0, rtol=0, atol=1e-9) for r in door)
    handle = np.array([r["handle"] for r in door])
    slider = np.array([r["handle"] for r in cabinet])
    default = re.search(r"at MuJoCo's default \((\d+) digits\)", inspect.getsource(mjcf))
    assert default is not None
    engines = {engine for _, engine in travel}
    assert engines == {"yourdfpy", "pybullet", "mujoco urdf", "mujoco mjcf", "closed form"}
    bullet = max(v for (_, e), v in travel.items() if e == "pybullet")
    closed = max(v for (_, e), v in travel.items() if e == "closed form")
    drawn = f"from `default_rng({SEED})`"
    return [
        f"{sig2(handle.min())}–{sig2(handle.max())}× the URDF's over {DRAWS} doors of each preset"
        f" {drawn}",
        f"({sig2(slider.min())}–{sig2(slider.max())}× the URDF's over {DRAWS} `cabinet` sliders"
        f" {drawn}",
        f"(1e-{default.group(1)} relative, up to {sig2(1e6 * digits_error)} µm of handle position"
        f" over {DRAWS} room doors {drawn})",
        f"up to {sci(travel['room', 'pybullet'])} m off at room scale",
        "(measured: to float64's rounding for yourdfpy and both MuJoCo models,"
        f" ≤ {sci_bound(bullet)} m for PyBullet, ≤ {sci_bound(closed)} m for the closed form",
    ]


def phrases() -> list[str]:
    return [*door_quotes(), *slider_quotes(), *engine_quotes(), *measured_quotes(), *FACTS]


def test_every_number_of_urdf_md_is_rendered_from_its_file():
    assert_rendered(DOC.read_text(), phrases())


MUTATIONS = [
    ("| 23–148 g |", "| 23–149 g |"),  # a sampled extreme
    ("4.9 % and 8.2 %", "4.9 % and 8.3 %"),
    ("| 99–126° |", "| 99–127° |"),  # a preset's range
    ("0.30–0.60 × 0.40–0.90", "0.3–0.6 × 0.40–0.90"),  # as the code spells it
    ("effort 100 N·m", "effort 50 N·m"),  # a setting of the code
    ("(default 1200)", "(default 1300)"),
    ("loads 100 sampled doors", "loads 300 sampled doors"),  # the cross-check's setting
    ("kept to ≤ 3e-16", "kept to ≤ 2e-16"),  # as its docstring records it
    ("on a track 43° from", "on a track 45° from"),  # the example slider
    ("0.85–4.1× the URDF's", "0.86–3.9× the URDF's"),  # PyBullet's recomputed inertias
    ("(1.1–1.9× the URDF's", "(1.1–2.0× the URDF's"),
    ("up to 5.2 µm of handle", "up to 2 µm of handle"),  # MuJoCo's default digits
    ("≤ 5.8e-8 m for PyBullet", "≤ 5.7e-8 m for PyBullet"),  # the slider cross-check's errors
    ("up to 5.7e-8 m off", "up to 6e-8 m off"),
    ("≤ 4.8e-12 m for the", "≤ 4.8e-11 m for the"),
    ("### Slider presets", "### Slider presets 2"),  # a number no phrase holds
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_urdf_md_fails(before, after):
    assert_change_fails(DOC.read_text(), before, after, phrases())
