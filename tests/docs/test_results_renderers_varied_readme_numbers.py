"""Every number docs/results/renderers_varied/README.md states is rendered here from the file or
the code it comes from: a changed digit anywhere in its prose fails (tests/_doc_numbers.py's
rules).

The front-ends' figures are the bench's ``renderers.json`` of each (this set's, its seed 1's and
its tries'; the fixed look's docs/results/renderers/, the randomised look's
docs/results/renderers_randomised/), their training the front-ends' ``config.json``,
``metrics.jsonl`` and ``report.json``; the deployments their ``adapt.json``, the evaluations the
runs' ``metrics_{pyrender,mujoco}.json``; the corruptions' parameters bench.corruptions', the
varied sensor's ranges doors.data.looks'. A front-end's ``config.json`` without ``channels``
predates 8622d62, which added the field: its width is that code's ``CHANNELS``. How far the
varied store as generated now is from data/doors_varied is an exploratory sentence that names its
command (``python -m bench.store_diff``).
"""

from __future__ import annotations

import inspect
import math
import re
import struct
from statistics import median

import pytest
from _doc_numbers import (
    RESULTS,
    assert_change_fails,
    assert_rendered,
    at_commit,
    load,
    paths,
    percent,
    span,
)

from bench.corruptions import LEVELS, SEVERITIES
from doors.data import looks
from learning.adapt.config import DEFAULTS as ADAPT
from learning.evaluate import DEFAULT_MAX_CONTEXT
from learning.frontend.config import FrontEndConfig
from learning.metrics import CI_Z

README = RESULTS / "renderers_varied" / "README.md"
SET = "renderers_varied"
TARGETS = {"mujoco offset": 0.35, "mujoco width": 0.40, "store offset": 0.28}
"""Issue 41's targets, as the issue states them (the text's own): MuJoCo's handle offset and
width, the store's handle offset [spread]."""
CORRUPTED = 0.40  # issue 41's target for every corruption at severity 2 [spread]
KEYPOINT_RATIO = 1.5  # issue 41's target: MuJoCo's keypoint error over the store's
SOLVED, MEDIAN = 0.99, 2  # issue 41's target for the deployment: solved share, median tries
FACTS = (
    "| regret at try 1 |",  # the column's definition: the first try's regret (regret[0])
    "issue 41)",  # the issue the set answers
    "before issue 41)",
)
"""Phrases whose numbers are the text's own (the issue it answers, a column's definition); its
targets, the text's own too, are the constants above, each checked against its figure."""
TRIES = (
    ("tries/frontend_varied16_s0", "renderers_partial.json"),
    ("tries/frontend_varied32_s0", "renderers.json"),
    ("frontend_varied32k8000_s0", "../renderers.json"),
)
"""The three tries at the varied look's front-end, in order, and their bench figures."""
SEED_1 = "frontend_varied32k8000_s1"
KEYPOINTS = ("hinge_top", "hinge_bottom", "free_top", "free_bottom", "handle")
XS = (0, 1, 3, 5, 10)
"""The x of the paper's SSNP's table."""
NAMES = {"gaussian_noise": "noise", "gaussian_blur": "blur", "brightness": "brightness"}
NAMES |= {"jpeg": "JPEG"}
"""The corruptions as the targets' list names them (contrast apart), in its order."""


def keypoints(figures: dict) -> list[float]:
    errors = figures["keypoint_median_px"]
    assert tuple(errors) == KEYPOINTS
    return list(errors.values())


def cells(figures: dict, digits: int = 2, bold: bool = False) -> str:
    """A front-end table's cells from the keypoints on."""
    mark = "**" if bold else ""
    geometry = figures["geometry_error_spread"]
    found = [
        ", ".join(f"{v:.{digits}f}" for v in keypoints(figures)),
        f"{geometry['handle_offset']:.3f}",
        f"{geometry['width']:.3f}",
    ]
    return " | ".join(f"{mark}{cell}{mark}" for cell in found) + " |"


def offset(figures: dict) -> float:
    return figures["geometry_error_spread"]["handle_offset"]


def ratios(images: dict) -> list[float]:
    """MuJoCo's keypoint errors over the store's."""
    return [
        m / s for m, s in zip(keypoints(images["mujoco"]), keypoints(images["store"]), strict=True)
    ]


def width(config: dict) -> int:
    """The keypoint net's channels: the config's, or the code's before 8622d62 added the field."""
    if "channels" in config:
        return config["channels"]
    found = re.search(
        r"^CHANNELS = (\d+)$", at_commit("8622d62^", "learning/frontend/model.py"), re.M
    )
    assert found is not None
    return int(found.group(1))


def final_l1(folder: str) -> float:
    """The training L1 [px] of a front-end's last keypoint epoch (its ``metrics.jsonl``)."""
    text = (RESULTS / folder / "metrics.jsonl").read_text()
    return [float(v) for v in re.findall(r'"keypoint_l1": ([\d.]+)', text)][-1]


def deployment_row(label: str, path: str) -> str:
    a = load(path)
    assert (a["executor"], a["renderer"], a["failed_doors"]) == ("pybullet", "mujoco", [])
    s = a["strategies"]["ucb"]
    tries = f"{s['interactions_median']:g} [{s['interactions_q25']:g}, {s['interactions_q75']:g}]"
    solved = percent(s["solved_fraction"])
    return f"| {label} | MuJoCo's renders | {tries} | {solved} | {s['regret'][0]:.3f} |"


def palette(png: str) -> int:
    """The colours of a palette PNG (its PLTE chunk's entries)."""
    data = (RESULTS / SET / png).read_bytes()
    assert data[25] == 3  # colour type 3: indexed
    at = data.index(b"PLTE")
    return struct.unpack(">I", data[at - 4 : at])[0] // 3


def sensor(field: str) -> float:
    """The varied sensor's most of ``field`` (``doors.data.looks._sensor``'s uniform draw)."""
    found = re.search(
        rf"{field}=float\(rng\.uniform\(0\.0, ([\d.]+)\)\)", inspect.getsource(looks._sensor)
    )
    assert found is not None
    return float(found.group(1))


def frontend_quotes() -> list[str]:
    """The front-ends: the table, the tries' training, seed 1 and the targets."""
    fixed, randomised = (
        load("renderers/renderers.json"),
        load("renderers_randomised/renderers.json"),
    )
    fixed_config = load("geo/frontend_s0/config.json")  # the fixed look's front-end, renderers/'s
    assert math.isclose(
        load("geo/frontend_s0/report.json")["test_error"]["handle_offset"],
        offset(fixed["pyrender"]),
        abs_tol=1e-6,
    )
    rand_config = load("renderers_randomised/frontend_rand_s0/config.json")
    configs = [load(f"{SET}/{folder}/config.json") for folder, _ in TRIES]
    figures = [load(f"{SET}/{folder}/{file}")["images"] for folder, file in TRIES]
    own = [
        load(f"{SET}/{folder}/report.json")["test_error"]["handle_offset"] for folder, _ in TRIES
    ]
    s1_config = load(f"{SET}/{SEED_1}/config.json")
    s1 = load(f"{SET}/{SEED_1}/renderers.json")["images"]
    defaults = FrontEndConfig()
    code = f"`FrontEndConfig.channels = {defaults.channels}` and `keypoint_doors ="
    assert f"{code} {defaults.keypoint_doors}` are the defaults" in README.read_text()  # not prose
    for config in (configs[-1], s1_config):  # try 3 and seed 1: the defaults now
        assert (config["channels"], config["keypoint_doors"]) == (
            defaults.channels,
            defaults.keypoint_doors,
        )
        assert config["data"] == defaults.data
    (epochs,) = {c["keypoint_epochs"] for c in configs}
    assert {c["data"] for c in configs} == {defaults.data}
    widths = [width(c) for c in configs]
    doors = [c["keypoint_doors"] for c in configs]
    assert widths[1] == 2 * widths[0] and doors[1] == 2 * doors[0]  # "twice the width ..."
    assert width(fixed_config) == width(rand_config) == widths[0]
    l1 = [final_l1(f"{SET}/{folder}") for folder, _ in TRIES]
    rows = [
        f"| fixed look (docs/results/renderers/, for reference) | {width(fixed_config)} channels,"
        f" {fixed_config['keypoint_doors']} doors | the store's | {cells(fixed['pyrender'])}",
        f"| fixed look | | MuJoCo's | {cells(fixed['mujoco'], 1)}",
        f"| randomised look (renderers_randomised/) | {width(rand_config)} channels,"
        f" {rand_config['keypoint_doors']} doors | MuJoCo's | {cells(randomised['mujoco'])}",
    ]
    for i, ((folder, _), images) in enumerate(zip(TRIES[:-1], figures[:-1], strict=True), 1):
        rows += [
            f"| varied, try {i} (`{folder}`) | {widths[i - 1]} channels, {doors[i - 1]} doors |"
            f" the store's | {cells(images['store'])}",
            f"| varied, try {i} | | MuJoCo's | {cells(images['mujoco'])}",
        ]
    n = len(TRIES)
    rows += [
        f"| **varied, try {n} (`{TRIES[-1][0]}`, the defaults now)** | **{widths[-1]} channels,"
        f" {doors[-1]} doors** | **the store's** | {cells(figures[-1]['store'], bold=True)}",
        f"| **varied, try {n}** | | **MuJoCo's** | {cells(figures[-1]['mujoco'], bold=True)}",
        f"| the same defaults, seed {s1_config['seed']} (`{SEED_1}`) | {s1_config['channels']}"
        f" channels, {s1_config['keypoint_doors']} doors | the store's | {cells(s1['store'])}",
        f"| the same, seed {s1_config['seed']} | | MuJoCo's | {cells(s1['mujoco'])}",
    ]
    # Seed 1 against seed 0: its geometry figures' distance, and the same side of every target.
    s0 = figures[-1]
    moved = [
        abs(s1[i]["geometry_error_spread"][g] - s0[i]["geometry_error_spread"][g])
        for i in ("store", "mujoco")
        for g in ("handle_offset", "width")
    ]
    middle = SEVERITIES[len(SEVERITIES) // 2]
    for images in (s0, s1):
        geometry = images["mujoco"]["geometry_error_spread"]
        assert geometry["handle_offset"] < TARGETS["mujoco offset"]
        assert geometry["width"] < TARGETS["mujoco width"]
        assert offset(images["store"]) < TARGETS["store offset"]
        beyond = [k for k, r in zip(KEYPOINTS, ratios(images), strict=True) if r > KEYPOINT_RATIO]
        assert beyond == ["free_top", "handle"]
        assert all(
            (offset(images[f"{c} {middle}"]) < CORRUPTED) == (c != "contrast") for c in LEVELS
        )
    s1_held = [offset(s1[f"{c} {middle}"]) for c in NAMES]
    # The targets, seed 0.
    mujoco, store = keypoints(s0["mujoco"]), keypoints(s0["store"])
    ratio = [f"{r:.2f}" for r in ratios(s0)]
    ratio = [f"**{r}**" if float(r) > KEYPOINT_RATIO else r for r in ratio]
    top, handle = (store[KEYPOINTS.index(k)] for k in ("free_top", "handle"))
    contrast = LEVELS["contrast"]
    noise = LEVELS["gaussian_noise"]
    held = ", ".join(f"{offset(s0[f'{c} {middle}']):.3f} ({name})" for c, name in NAMES.items())
    return [
        f"test views {math.floor(min(keypoints(fixed['mujoco'])))}–"
        f"{math.ceil(max(keypoints(fixed['mujoco'])))} px off when trained on the fixed look, and"
        f" {span(keypoints(randomised['mujoco']), 1)} px off (handle offset"
        f" {offset(randomised['mujoco']):.2f} of its spread)",
        f"measured on the **default store's** {load(f'{SET}/renderers.json')['doors']} test doors",
        f"(seed {s1_config['seed']}'s config, metrics, report and bench figures)",
        f"each corruption at severity {middle})",
        f"reduced to {colours()} colours",
        f"{('One', 'Two', 'Three', 'Four')[len(TRIES) - 1]} tries, all on `data/doors_varied`"
        f" and {epochs} keypoint epochs",
        *rows,
        "Try 1 underfitted the varied look:",  # the tries' numbers: their order in TRIES
        "Twice the width (try 2) and twice the keypoint doors",
        f"its keypoint net, {widths[0]} channels wide as for the fixed look, ended at a training"
        f" L1 of {l1[0]:.1f} px (the fixed look's: {final_l1('geo/frontend_s0'):.1f} px) and read"
        f" its own varied test split's handle offset to {own[0]:.2f}.",
        f"brought the training L1 to {l1[1]:.1f} px; all {doors[2]} doors (try {n}) to"
        f" {l1[2]:.1f} px, its own split's handle offset to"
        f" {own[2]:.2f},",
        f"Seed {s1_config['seed']} of the defaults, trained after the measurement of seed"
        f" {configs[-1]['seed']}",
        f"lands within {span(moved, 2)} of seed {configs[-1]['seed']}",
        f"MuJoCo's handle offset {offset(s1['mujoco']):.3f} and width"
        f" {s1['mujoco']['geometry_error_spread']['width']:.3f}, the store's handle offset"
        f" {offset(s1['store']):.3f}, the keypoint ratios"
        f" {', '.join(f'{r:.2f}' for r in ratios(s1))} (the free edge's top and the handle again"
        f" beyond {KEYPOINT_RATIO:g}×), every corruption at severity {middle} within"
        f" {CORRUPTED:.2f} ({span(s1_held, 3)}) but contrast"
        f" ({offset(s1[f'contrast {middle}']):.3f}).",
        f"The rest of this folder is seed {configs[-1]['seed']}.",
        f"Against the targets (seed {configs[-1]['seed']};",
        f"**MuJoCo's handle offset {offset(s0['mujoco']):.3f}** (target"
        f" {TARGETS['mujoco offset']:.2f}) and **width"
        f" {s0['mujoco']['geometry_error_spread']['width']:.3f}** (target"
        f" {TARGETS['mujoco width']:.2f}): met;",
        f"the median over the five keypoints is {median(mujoco):.2f} px against the store's"
        f" {median(store):.2f} px ({median(mujoco) / median(store):.2f}×), and per keypoint the"
        f" ratios are {', '.join(ratio)}: the free edge's top and the handle, which the store's"
        f" images give to {top:.2f} and {handle:.2f} px, are beyond {KEYPOINT_RATIO:g}×;",
        f"**the store's handle offset {offset(s0['store']):.3f}** (target"
        f" {TARGETS['store offset']:.2f}): met (the fixed-look front-end:"
        f" {offset(fixed['pyrender']):.3f});",
        f"**the corruptions at severity {middle}**: handle offset {held}, within {CORRUPTED:.2f},"
        f" and **{offset(s0[f'contrast {middle}']):.3f} under contrast** (factor"
        f" {contrast[middle - 1]:g}), which is not; at severity {SEVERITIES[0]} (factor"
        f" {contrast[0]:g}) contrast reads {offset(s0[f'contrast {SEVERITIES[0]}']):.3f}, at"
        f" severity {SEVERITIES[-1]} ({contrast[-1]:g}) the views are nearly uniform grey and"
        f" nothing reads ({offset(s0[f'contrast {SEVERITIES[-1]}']):.2f}).",
        f"(noise up to {100 * sensor('noise'):g} %, blur σ up to {sensor('blur'):g} px)",
        f"the noise's severity {SEVERITIES[-1]} ({100 * noise[-1]:g} %) is far beyond it and reads"
        f" {offset(s0[f'gaussian_noise {SEVERITIES[-1]}']):.3f}.",
    ]


def colours() -> int:
    (colours,) = {palette("contact_sheet.png"), palette("varied_store.png")}
    return colours


def deployment_quotes() -> list[str]:
    """``ssnp-geo`` deployed on MuJoCo's renders, and evaluated."""
    here = f"{SET}/ssnp-geo_k0.1_s0_m10/pybullet_mujoco_renders/adapt.json"
    a = load(here)
    run = f"{SET}/runs/varied_ssnp-geo_k0.1_s0_m10"
    config, summary = load(f"{run}/config.json"), load(f"{run}/summary.json")
    assert (a["model"], a["labeled"], a["seed"]) == (
        config["model"],
        config["labeled"],
        config["seed"],
    )
    assert (a["n_candidates"], a["cap"], a["threshold"], a["beta"], a["residual"]) == (
        ADAPT.candidates,
        ADAPT.cap,
        ADAPT.threshold,
        ADAPT.beta,
        ADAPT.residual,
    )
    assert list(a["strategies"]) == ["ucb"] and "pybullet" in a["optimum"]["source"]
    s = a["strategies"]["ucb"]
    assert s["solved_fraction"] >= SOLVED and s["interactions_median"] <= MEDIAN
    store, mujoco = (load(f"{run}/metrics_{r}.json") for r in ("pyrender", "mujoco"))
    (n_candidates,) = {store["n_candidates"], mujoco["n_candidates"]}
    geo = load("geo/runs/ssnp-geo_k0.1_s0_m10/metrics.json")
    last = DEFAULT_MAX_CONTEXT
    return [
        f"`ssnp-geo` at {100 * config['labeled']:g} % labeled, seed {config['seed']}, trained on",
        f"defaults ({summary['train_seconds']:.0f} s),",
        f"(UCB behind the residual GP, {a['n_candidates']} candidates a step, success at regret <"
        f" {a['threshold']:g} against the best of a PyBullet sweep, cap {a['cap']}) on the"
        f" {a['n_doors']} test doors",
        deployment_row(
            "the fixed look (docs/results/engines/)",
            "engines/ssnp-geo_k0.1_s0_m10/pybullet_mujoco_renders/adapt.json",
        ),
        deployment_row(
            "randomised looks (docs/results/engines/)",
            "engines/ssnp-geo_randomised_k0.1_s0_m10/pybullet_mujoco_renders/adapt.json",
        ),
        deployment_row(
            "the varied look, try 2's front-end (`tries/frontend_varied32_s0/`)",
            f"{SET}/tries/frontend_varied32_s0/ssnp-geo_k0.1_s0_m10/pybullet_mujoco_renders/adapt.json",
        ),
        f"| **the varied look, the defaults' front-end** | **MuJoCo's renders** |"
        f" **{s['interactions_median']:g} [{s['interactions_q25']:g}, {s['interactions_q75']:g}]**"
        f" | **{percent(s['solved_fraction'])}** | **{s['regret'][0]:.3f}** |",
        f"regret against the best of {n_candidates} candidates,",
        f"Target (≥ {100 * SOLVED:g} % solved, median ≤ {MEDIAN}): met.",
        f"its regret at x = 0 is {store['regret'][0]:.3f} on the store's images and"
        f" {mujoco['regret'][0]:.3f} on MuJoCo's renders ({store['regret'][last]:.3f} and"
        f" {mujoco['regret'][last]:.3f} at x = {last}); the fixed-look `ssnp-geo` of"
        f" docs/results/geo/ scores {geo['regret'][0]:.3f} on the store's.",
    ]


def ssnp_quotes() -> list[str]:
    """The paper's SSNP trained on either look, shown either renderer."""
    m = {
        (look, r): load(f"{SET}/runs/{look}_ssnp_k0.1_s0_m10/metrics_{r}.json")
        for look in ("fixed", "varied")
        for r in ("pyrender", "mujoco")
    }
    config = load(f"{SET}/runs/varied_ssnp_k0.1_s0_m10/config.json")
    shown = {"pyrender": "the store's", "mujoco": "MuJoCo's renders"}
    rows = []
    for (look, r), metrics in m.items():
        regret = [f"{metrics['regret'][x]:.3f}" for x in XS]
        if (look, r) == ("varied", "mujoco"):
            regret[0] = f"**{regret[0]}**"
        rows.append(
            f"| the {look} look | {shown[r]} | {' | '.join(regret)} |"
            f" {1000 * metrics['rmse'][0]:.1f} |"
        )
    (random,) = {metrics["random_regret"] for metrics in m.values()}
    regret = {key: metrics["regret"] for key, metrics in m.items()}
    cost = regret["varied", "pyrender"][0] - regret["fixed", "pyrender"][0]
    gap = regret["fixed", "mujoco"][0] - regret["varied", "mujoco"][0]
    ci = [metrics["regret_ci"][0] for metrics in m.values()]
    assert cost < max(ci) < gap
    last = XS[-1]
    level = f"{round(100 * math.erf(CI_Z / math.sqrt(2)))} %"
    return [
        f"{100 * config['labeled']:g} % labeled, seed {config['seed']}, its defaults)",
        "| SSNP trained on | images shown | regret x = 0 | "
        + " | ".join(f"x = {x}" for x in XS[1:])
        + " | RMSE x = 0 [mm] |",
        *rows,
        f"A random candidate's regret is {random:.3f}.",
        f"({regret['fixed', 'mujoco'][0]:.3f} at x = 0, and its interactions barely help:"
        f" {regret['fixed', 'mujoco'][last]:.3f} at x = {last}, where they take it to"
        f" {regret['fixed', 'pyrender'][last]:.3f} on its own images; its reward RMSE grows to"
        f" {1000 * m['fixed', 'mujoco']['rmse'][0]:.0f} mm)",
        f"({regret['varied', 'mujoco'][0]:.3f} and {regret['varied', 'pyrender'][0]:.3f} at x = 0;"
        f" {regret['varied', 'mujoco'][last]:.3f} and {regret['varied', 'pyrender'][last]:.3f} at"
        f" x = {last}), at a cost of {cost:.3f} at x = 0 on the fixed look",
        f"the {level} half-widths over the test doors are {span(ci, 3)} at x = 0 (`regret_ci`),"
        f" so the {cost:.3f} is within one run's noise, the {gap:.3f} between the two models",
    ]


def phrases() -> list[str]:
    cpus = {load(p)["environment"]["usable_cpus"] for p in paths(f"{SET}/runs/*/summary.json")}
    (cpus,) = cpus
    seeds = {load(p)["seed"] for p in paths(f"{SET}/runs/*/config.json")}
    (seed,) = seeds
    geo = [load(p)["test_error"]["handle_offset"] for p in paths("geo/frontend_s*/report.json")]
    return [
        f"All on the {cpus}-core CPU of this project, seed {seed},",
        *frontend_quotes(),
        *deployment_quotes(),
        *ssnp_quotes(),
        f"the front-end's seed spread on the fixed look was {span(geo, 2)} for the handle offset",
        *FACTS,
    ]


def test_every_number_of_the_renderers_varied_readme_is_rendered_from_its_file():
    assert_rendered(README.read_text(), phrases())


MUTATIONS = [
    ("**0.93, 0.99, 1.47, 1.03, 0.79**", "**0.93, 0.99, 1.48, 1.03, 0.79**"),  # a result
    ("| 0.693 | 0.654 |", "| 0.693 | 0.655 |"),
    ("ratios are 1.34, 1.25,", "ratios are 1.33, 1.25,"),
    ("(0.246–0.297)", "(0.246–0.298)"),
    ("defaults (262 s)", "defaults (267 s)"),
    ("| 69.5 [13.75, 100] |", "| 69.5 [13.75, 99] |"),
    ("(factor 0.2)", "(factor 0.3)"),  # a setting of the code
    ("(target 0.35)", "(target 0.36)"),  # a target
    ("noise up to 6 %", "noise up to 8 %"),
    ("16 channels wide", "32 channels wide"),
    ("8 keypoint epochs", "6 keypoint epochs"),
    ("## The front-end", "## The front-end (3)"),  # a number no phrase holds
    ("(an exploratory measurement", "(a measurement"),  # bench.store_diff's figures, unmarked
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_the_renderers_varied_readme_fails(before, after):
    assert_change_fails(README.read_text(), before, after, phrases())
