"""Every number docs/learning.md states is rendered here from the file or the code it comes from:
a changed digit anywhere in the prose of a checked section fails (tests/_doc_numbers.py's rules).

The settings come from the code's defaults (``learning.config.ModelConfig`` and ``TrainConfig``,
``learning.registry``, the step-budget arithmetic of ``learning.training.budget`` on the default
store of ``doors.data.store.GenerateConfig``), the results from the committed result sets
(docs/results/...) and from the sets the document cites at commit c962afa
(``c962afa:docs/results/SET/FILE``, read with ``git show``; the 2026-12-18 reproduction's
ssnp / probe / oracle curves also from docs/results/geo/c962afa_curves.json).

Every section is checked, one at a time (:data:`SECTIONS`, by heading): a phrase must be in
its own section. :data:`FACTS` are the phrases whose numbers are the text's own; :data:`TRIED`
the exploratory rows of "What was tried" (their command is the table's introduction's), as the
document states them; :data:`ISSUE_27_TARGET` the geometry issue's target, the text's own, checked
against the front-ends' reports.
"""

from __future__ import annotations

import inspect
import json
import math
import re
from functools import cache
from statistics import mean, stdev

import numpy as np
import pytest
from _doc_numbers import ROOT, and_list, at_commit, load, paths, prose, span, unchecked

from bench.probe_encoders import Options, opening_limit_bound
from doors import PRESETS
from doors.data.store import GenerateConfig
from doors.mechanism import MECHANISMS
from learning import modules
from learning.adapt.config import AdaptConfig
from learning.config import DEFAULT_FINETUNE_EPOCHS, ModelConfig, TrainConfig
from learning.frontend.config import FrontEndConfig
from learning.frontend.model import CHANNELS, DILATED_LAYERS, HIDDEN, KeypointNet
from learning.registry import info
from learning.residual_gp import Kernel
from learning.training.budget import door_splits, resolved, steps_per_epoch
from planning.actions import PRIMITIVES, ActionSpace
from planning.contact import GRASP_TOLERANCE

DOC = ROOT / "docs" / "learning.md"
OLD = "c962afa"
"""The commit whose docs/results/ the document cites as ``c962afa:docs/results/...``."""
FRACTIONS = (0.1, 0.25, 0.5)
GEO_COLUMNS = ("handle_offset", "width", "hinge_side", "handle_height", "height", "opening_limit")
"""The front-end report's test errors that docs/learning.md's "What it reads" table shows."""


def cores() -> int:
    """The cores of the project's machine (docs/results/speed/projection_step_budget.json)."""
    return load("speed/projection_step_budget.json")["cores"]


@cache
def old(path: str) -> dict:
    """A result file of docs/results/ as committed at :data:`OLD`, parsed."""
    return json.loads(at_commit(OLD, f"docs/results/{path}"))


def old_run(path: str, name: str) -> dict:
    """The run ``name`` of an old summary.json's ``runs``."""
    (run,) = [r for r in old(path)["runs"] if r["name"] == name]
    return run


def old_curve(path: str, model: str, metric: str = "regret", labeled: float = 0.1) -> list:
    """An old summary.json's mean curve of ``model`` (10 images per door)."""
    (found,) = [
        c["mean"]
        for c in old(path)["curves"]
        if (c["model"], c["labeled"], c["metric"], c["images_per_door"])
        == (model, labeled, metric, 10)
    ]
    return found


def old_seconds(path: str, model: str, labeled: float = 0.1) -> float:
    (found,) = [
        t["train_seconds"]
        for t in old(path)["train_time"]
        if (t["model"], t["labeled"]) == (model, labeled)
    ]
    return found


def reproduction(model: str, labeled: float = 0.1) -> list:
    """The 2026-12-18 reproduction's mean regret curve (docs/results/geo/c962afa_curves.json)."""
    (found,) = [
        c["mean"]
        for c in load("geo/c962afa_curves.json")["curves"]
        if (c["model"], c["labeled"]) == (model, labeled)
    ]
    return found


def source_int(obj: object, pattern: str) -> list[int]:
    """The integers ``pattern``'s groups find in ``obj``'s source (a literal of the code)."""
    found = re.search(pattern, inspect.getsource(obj))
    assert found is not None, pattern
    return [int(g) for g in found.groups()]


def sci(value: float) -> str:
    """``3e-3``."""
    mantissa, exponent = f"{value:.0e}".split("e")
    return f"{mantissa}e-{int(exponent[1:])}"


FACTS = (
    "`--labeled F` in (0, 1]",  # the fraction's interval (TrainConfig checks it)
    "fraction outside (0, 1]",
    "exits with status 2",  # learning.train's one-line errors (tests/learning hold them)
    "uint8 (B, m, H, W, 3) (any m >= 1",  # an RGB view's three channels; one image at least
    "`ctx_actions` (B, k, 3) with k >= 0",  # an arc's (psi, radius, goal)
    "`query_actions` (B, q, 3)",
    "(from the prior when k = 0)",  # no context: a definition
    "regret, RMSE and 95 % confidence",  # learning.metrics.ci95's interval
    "N(0, I)",  # the standard normal prior
    "(Rybkin et al., 2021)",  # citations
    "(Kingma et al., 2016)",
    "scaled to [-1, 1]",  # the features' range (planning.ActionSpace.features)
    "With no interactions (x = 0)",  # a definition of x
    "{0, …, n−1} (size 0: the prior)",  # the subset sizes, as the text defines them
    "{0, …, n−1}",
    "{1, …, n}",
    "(phase 1)",  # the NS's two phases, numbered
    "(phase 2:",
    "0 exact, 1 no better than the mean",  # param_error's scale, as defined
    "(the prior's scale is 1)",  # N(0, I)
    "k = 0 … n−1",  # the context sizes, as defined
    "a field of the other kind as 0",  # doors.data.dataset.param_matrix's fill
    "`threads` 0 means torch's default",  # the field's meaning (TrainConfig.threads)
    "0 loads in the training process",  # the field's meaning (TrainConfig.workers)
    '"Attentive Neural Processes", 2019)',  # citations
    "(Moses et al., ICRA 2020)",
    "DOPE (Tremblay et al., 2018)",
    "(integral regression, Sun et al., ECCV 2018)",
    "the information bound of issue 27",  # an issue's number
)
"""Phrases whose numbers are the text's own (an interval, a shape, a definition, a citation) or
a behaviour another test holds."""


def intro_phrases() -> list[str]:
    return []


def how_to_run_phrases() -> list[str]:
    cores = load("speed/projection_step_budget.json")["cores"]
    return [
        f"best on {cores} cores",
        f"`predict_samples` ({ModelConfig().predict_samples}) draws",
    ]


def labeled_doors(labeled: float = 0.1) -> int:
    """The default store's labeled training doors at ``labeled`` (validation doors aside)."""
    return len(door_splits(TrainConfig(labeled=labeled), GenerateConfig().n).labeled)


def models_phrases() -> list[str]:
    mc, tc = ModelConfig(), TrainConfig()
    kernel, stride = source_int(
        modules.ImageEncoder, r"nn\.Conv2d\(c_in, c_out, (\d+), stride=(\d)"
    )
    n = GenerateConfig().n
    labeled = labeled_doors()
    ssnp, np_ = info("ssnp"), info("np")
    repeat = tc.run_labeled_repeat
    steps = steps_per_epoch(door_splits(tc, n), tc)
    extra = steps * tc.action_steps * tc.batch_size * ssnp.epochs
    paper = "paper_form/summary.json"
    final = "final_defaults/summary.json"
    return [
        f"from the store's {GenerateConfig().resolution}×{GenerateConfig().resolution} to"
        f" `image_size` = {mc.image_size}×{mc.image_size} inside",
        f"stride-{stride} {kernel}×{kernel} convolutions with"
        f" {', '.join(map(str, mc.channels))} channels",
        f"a linear layer to {mc.hidden})",
        f"(c: {mc.c_dim} dimensions)",
        f"(z: {mc.z_dim} dimensions)",
        f"floored at {mc.pixel_std_floor:g})",
        f"over c_a ({mc.ca_dim} dimensions)",
        f"on {labeled} labeled doors identifies",
        f"(`TrainConfig.action_steps`, default {tc.action_steps})",
        f"visits its {labeled} labeled training doors {labeled * np_.epochs:,} times in its"
        f" {np_.epochs} epochs",
        f"the SSNP's {ssnp.epochs} epochs (the default when this was measured;"
        f" {ssnp.budget_epochs} now) visit them {round(labeled * repeat * ssnp.epochs, -3):,}"
        " times",
        f"as few visits ({ssnp.epochs * repeat} epochs)",
        f"against {old_run(final, 'np_k0.1_s0_m10')['regret'][10]:.3f};",
        f"about {round(extra, -4):,} more visits ({steps} SSNP steps per epoch ×"
        f" {tc.action_steps} × {tc.batch_size} doors × {ssnp.epochs} epochs)",
        f"against {old_seconds(paper, 'ssnp'):.0f} s in the table below",
        f"so it gets {DEFAULT_FINETUNE_EPOCHS} epochs",
        f"on the labeled doors only ({info('oracle').epochs} epochs)",
        f"mean squared error, {info('probe').epochs} epochs)",
        f"(phase `finetune`, {DEFAULT_FINETUNE_EPOCHS} epochs on precomputed estimates)",
    ]


def repeat_constant() -> str:
    """The 0.5 of ``round(0.5 / labeled)`` in ``TrainConfig.run_labeled_repeat``."""
    found = re.search(r"round\(([\d.]+) / self\.labeled\)", inspect.getsource(TrainConfig))
    assert found is not None
    return found.group(1)


def losses_phrases() -> list[str]:
    half = repeat_constant()
    repeats = [TrainConfig(labeled=k).run_labeled_repeat for k in FRACTIONS]
    return [
        f"`labeled_repeat` = round({half} / fraction) times per SSNP epoch ({repeats[0]} at"
        f" {100 * FRACTIONS[0]:g} %, {repeats[1]} at {100 * FRACTIONS[1]:g} %, {repeats[2]} from"
        f" {100 * FRACTIONS[2]:g} %)",
        f"as often as at {100 * float(half):g} % labeled, instead of"
        f" {1 / TrainConfig().labeled:.0f}× less often",
    ]


def guards_phrases() -> list[str]:
    mc, tc = ModelConfig(), TrainConfig()
    seed = 0
    run = old_run("paper_form/summary.json", f"ssnp_k0.1_s{seed}_m10")["regret"]
    return [
        f"priors ≥ {mc.latent_std_floor:g}",
        f"the reward std ≥ {mc.reward_std_floor:g} training-reward stds"
        f" ({mc.reward_std_floor:g} × the std in metres)",
        f"the pixel std ≥ {mc.pixel_std_floor:g}.",
        f"rises linearly from 0 to 1 over the first {100 * tc.kl_anneal_fraction:g} % of the steps",
        f"`free_nats` = {mc.free_nats:g} nats",
        f"up to {mc.free_nats * mc.ca_dim:.1f} nats per door of c_a are free",
        f"has regret {run[0]:.3f} at x = 0 and {run[9]:.3f} at x = 9, as has seed {seed} of",
    ]


def data_phrases() -> list[str]:
    return [f"`val_fraction` = {100 * TrainConfig().val_fraction:g} % of the labeled"]


def stores_phrases() -> list[str]:
    mixed = load("mechanisms/runs/ssnp_k0.1_s0_m10/summary.json")
    return [
        f"{ActionSpace(primitives=PRIMITIVES).feature_dim} features, the last marking a line",
        f"({MECHANISMS.index('door')} door, {MECHANISMS.index('slider')} slider;",
        f"on a store of {mixed['n_train_doors'] + mixed['n_val_doors']} doors and sliders",
    ]


def benchmarks_md() -> list[str]:
    """docs/benchmarks.md's two-thread and one-thread images per second on a busy machine, and
    its load average."""
    text = " ".join((ROOT / "docs" / "benchmarks.md").read_text().split())
    found = re.search(
        r"load average of about (\d+), shows (\d+) images/s with 2 threads against ([\d,]+)"
        r" with one",
        text,
    )
    assert found is not None
    return list(found.groups())


def training_phrases() -> list[str]:
    tc = TrainConfig()
    load_average, two, one = benchmarks_md()
    ratio = int(one.replace(",", "")) / int(two)
    return [
        f"learning rate {sci(tc.lr)} decaying by a cosine to {sci(tc.lr * tc.min_lr_fraction)}",
        f"gradient-norm clip {tc.grad_clip:g}, batches of {tc.batch_size} doors",
        f"at {two} images per second with two threads against {one} with one, at a load"
        f" average of about {load_average} ({ratio:.0f}× slower)",
    ]


def budget_epochs() -> list[int]:
    """The SSNP's epochs under its default step budget on the default store, per fraction."""
    n = GenerateConfig().n
    return [
        resolved(cfg, door_splits(cfg, n), n).epochs
        for cfg in (TrainConfig(labeled=k) for k in FRACTIONS)
    ]


def defaults_phrases() -> list[str]:
    mc, tc = ModelConfig(), TrainConfig()
    store = GenerateConfig()
    ssnp, oracle, probe = info("ssnp"), info("oracle"), info("probe")
    n = store.n
    budget = ssnp.budget_epochs * steps_per_epoch(door_splits(tc, n), tc)
    epochs = budget_epochs()
    eight = [load(p)["epochs"] for p in paths("ssnp_8_epochs/runs/*/config.json")]
    ten = [load(p) for p in paths("ssnp_8_epochs/runs_10_epochs/*/config.json")]
    (eight,) = set(eight)
    ((ten_epochs, ten_labeled),) = {(c["epochs"], c["labeled"]) for c in ten}
    at_50 = [
        load(p)["regret"][10] for p in paths("ssnp_8_epochs/runs/ssnp_k0.5_s*_m10/metrics.json")
    ]
    projection = load("speed/projection_step_budget.json")
    per_epoch = math.ceil(labeled_doors() / tc.batch_size)
    cap = oracle.labeled_steps
    assert cap == probe.labeled_steps
    percents = [f"{100 * k:g}" for k in FRACTIONS]
    half = repeat_constant()
    return [
        f"| {mc.image_size}×{mc.image_size} (area-downsampled from"
        f" {store.resolution}×{store.resolution}) | {(store.resolution // mc.image_size) ** 2}×"
        " fewer pixels",
        f"| {', '.join(map(str, mc.channels))} | the training step reaches its throughput target"
        f" on {projection['cores']} cores",
        f"| {mc.hidden}, {mc.c_dim}, {mc.z_dim}, {mc.ca_dim} |",
        f"| {mc.free_nats:g} nats per dimension |",
        f"or {ssnp.epochs} fixed epochs under `--epoch-scale` and in the demo;"
        f" np {info('np').epochs}, ns {info('ns').epochs} + {DEFAULT_FINETUNE_EPOCHS} finetuning,"
        f" oracle {oracle.epochs}, probe {probe.epochs} + {DEFAULT_FINETUNE_EPOCHS} finetuning",
        f"the optimiser steps of {ssnp.budget_epochs} epochs at {100 * ssnp.budget_fraction:g} %"
        f" labeled on the run's store, at every fraction; {budget} on the default store, which"
        f" are {epochs[0]}, {epochs[1]} and {epochs[2]} epochs at {percents[0]}, {percents[1]}"
        f" and {percents[2]} %",
        f"{eight} epochs at every fraction were within the earlier record's bands at"
        f" {percents[0]} and {percents[1]} % but not at {percents[2]} % (x = 10:"
        f" {mean(at_50):.3f} against {reproduction('ssnp', 0.5)[10]:.3f}), and {ten_epochs} at"
        f" {100 * ten_labeled:g} % and {epochs[2]} at {percents[2]} % are",
        f"Before, {ssnp.epochs} epochs at every fraction",
        f"at {percents[0]} % and a fifth more at {percents[1]} % (the grid"
        f" {projection['makespan_minutes']:.0f} against"
        f" {projection['makespan_minutes_defaults']:.0f} projected minutes",
        f"at most {cap} (`labeled_steps`)",
        f"fit | their {percents[0]} % runs (the oracle {per_epoch * oracle.epochs} steps, the"
        f" probe's finetuning {per_epoch * DEFAULT_FINETUNE_EPOCHS}) are unchanged; at"
        f" {percents[1]} and {percents[2]} % their cost",
        f"| action-model steps per SSNP step | {tc.action_steps} |",
        f"| round({half} / fraction) |",
        f"| batch | {tc.batch_size} doors |",
        f"| {sci(tc.lr)}, cosine to {sci(tc.lr * tc.min_lr_fraction)} |",
        f"linear 0 → 1 over {100 * tc.kl_anneal_fraction:g} % of each phase",
        f"| validation | {100 * tc.val_fraction:g} % of the labeled doors |",
        f"| predictive draws | {ModelConfig().predict_samples} |",
    ]


def grasp_and_spread() -> tuple[float, float]:
    """The busybox grasp tolerance and the standard deviation of its doors' handle offset [mm]
    (``planning.contact.GRASP_TOLERANCE``, ``doors.PRESETS``' ranges, 5000 doors drawn)."""
    rng = np.random.default_rng(0)
    offsets = [PRESETS["busybox"].sample(rng).handle_offset for _ in range(5000)]
    return 1000 * GRASP_TOLERANCE["busybox"], 1000 * float(np.std(offsets))


def frontend_reads() -> list[float]:
    """The geometry front-ends' test-door handle-offset errors (docs/results/geo/)."""
    return [load(p)["test_error"]["handle_offset"] for p in paths("geo/frontend_s*/report.json")]


def perception_phrases() -> list[str]:
    probe = load("deployment/runs/probe_k0.1_s0/metrics.json")["param_error"]
    config = load("deployment/runs/probe_k0.1_s0/config.json")
    mc = ModelConfig()
    tolerance, spread = grasp_and_spread()
    limit = PRESETS["busybox"].opening_limit
    bound = opening_limit_bound(limit, GenerateConfig().images, trials=20_000)
    return [
        f"reads the handle offset to {span(frontend_reads(), 2)} of its spread where the probe"
        f" reads it to {probe['handle_offset']:.2f}.)",
        f"(the {tolerance:.0f} mm grasp tolerance against a spread of {spread:.0f} mm over busybox",
        "1 is no better than the mean",
        f"(the `{config['model_config']['encoder']}` encoder on {mc.image_size} px,"
        f" {config['epochs']} epochs, {100 * config['labeled']:g} % labeled, seed"
        f" {config['seed']};",
        f"handle offset {probe['handle_offset']:.3f}, width {probe['width']:.3f}, opening limit"
        f" {probe['opening_limit']:.3f}, hinge side {probe['hinge_side']:.3f}, handle height"
        f" {probe['handle_height']:.3f}.",
        f"all {Options().doors} training doors",
        f"CoordConv at {mc.image_size} px did not help",
        f"A door's {GenerateConfig().images} views",
        "uniform over {:.0f}–{:.0f}°".format(*map(math.degrees, limit)),
        f"the limit to {bound:.2f} of its spread at best",
    ]


def adapted(path: str, strategy: str = "ucb") -> dict:
    """A strategy's figures in a committed ``adapt.json`` (docs/results/...)."""
    return load(path)["strategies"][strategy]


def deployment_phrases() -> list[str]:
    tc, kernel, adapt = TrainConfig(), Kernel(), AdaptConfig()
    tolerance, _ = grasp_and_spread()
    alone = load("deployment/residual_none/ssnp_k0.1_s0_m10/adapt.json")
    ucb = alone["strategies"]["ucb"]
    strategies = ("thompson", "ucb", "greedy")
    alone_solved = [100 * alone["strategies"][s]["solved_fraction"] for s in strategies]
    alone_median = [alone["strategies"][s]["interactions_median"] for s in strategies]
    ssnp = [adapted(p) for p in paths("deployment/ssnp_k0.1_s*_m10/adapt.json")]
    np_ = adapted("deployment/np_k0.1_s0_m10/adapt.json")
    assert all(s["solved_fraction"] == 1 for s in [*ssnp, np_])
    medians = [f"{s['interactions_median']:g}" for s in ssnp]
    return [
        f"with UCB goes from regret {ucb['regret'][0]:.3f} at step 1 to {ucb['regret'][9]:.3f}"
        f" at step 10 and solves {100 * ucb['solved_fraction']:.0f} % of the"
        f" {alone['n_doors']} test doors within {alone['cap']} interactions",
        f"the SSNP at today's defaults ({100 * alone['labeled']:g} %, seed {alone['seed']}) with"
        " UCB",
        f"(chord length on the circle, scale {kernel.psi:g} rad), radius"
        f" ({1000 * kernel.radius:.0f} mm: half the {tolerance:.0f} mm grasp tolerance",
        f"goal ({kernel.goal:g} rad:",
        f"a noise std of {kernel.noise:g} × the model's std",
        f"UCB (β = {adapt.beta:g})",
        f"On the {alone['n_doors']} test doors",
        f"the SSNP at {100 * tc.labeled:g} % with UCB solves every door within {adapt.cap}"
        f" interactions over {len(ssnp)} seeds, medians"
        f" {and_list(medians)} (the model alone, seed"
        f" {alone['seed']}: {span(alone_solved, 0)} % solved, medians {span(alone_median, 0)} over"
        f" the strategies); the NP {100 * np_['solved_fraction']:.0f} %, median"
        f" {np_['interactions_median']:g}; the probe"
        f" {adapted('deployment/probe_k0.1_s0_m10/adapt.json')['interactions_median']:g}; the"
        f" oracle {adapted('deployment/oracle_k0.1_s0_m10/adapt.json')['interactions_median']:g}.",
    ]


def slash(values: list[float], digits: int = 3) -> str:
    """``0.062 / 0.093 / 0.059``."""
    return " / ".join(f"{v:.{digits}f}" for v in values)


def geo_run(model: str, labeled: float, seed: int) -> dict:
    return load(f"geo/runs/{model}_k{labeled:g}_s{seed}_m10/metrics.json")


def geo_regrets(model: str, labeled: float = 0.1) -> list[list[float]]:
    """Each seed's regret curve of a -geo model (docs/results/geo/runs/)."""
    found = paths(f"geo/runs/{model}_k{labeled:g}_s*_m10/metrics.json")
    return [load(p)["regret"] for p in found]


ISSUE_27_TARGET = 0.35
"""Issue 27's target for the front-end's handle offset and width [spread], as the issue states it
(the text's own): every seed's test error is checked to lie within it."""
GEO_COMMIT = "b895258"
"""The commit whose code trained docs/results/geo/'s front-ends (docs/results/geo/README.md)."""


def geo_frontend_channels() -> int:
    """The keypoint net's width of docs/results/geo/'s front-ends (on the fixed look's store,
    data/doors): their config.json's ``channels``, or, where it predates the field, the fixed
    ``CHANNELS`` of the code that trained them (:data:`GEO_COMMIT`)."""
    configs = [load(p) for p in paths("geo/frontend_s*/config.json")]
    assert {c["data"] for c in configs} == {"data/doors"}
    (width,) = {c.get("channels") for c in configs}
    if width is None:
        code = at_commit(GEO_COMMIT, "learning/frontend/model.py")
        found = re.search(r"^CHANNELS = (\d+)$", code, re.M)
        assert found is not None
        width = int(found.group(1))
    return width


def frontends() -> list[dict]:
    return [load(p) for p in paths("geo/frontend_s*/report.json")]


def last_keypoint_l1(seed: int) -> float:
    lines = (ROOT / f"docs/results/geo/frontend_s{seed}/metrics.jsonl").read_text().splitlines()
    return [r for r in map(json.loads, lines) if r["stage"] == "keypoints"][-1]["keypoint_l1"]


def geo_what_it_is() -> list[str]:
    store, fe = GenerateConfig(), FrontEndConfig()
    kernel, stride = source_int(KeypointNet, r"nn\.Conv2d\(5, channels, (\d+), stride=(\d+)")
    (dilated,) = source_int(KeypointNet, r"nn\.Conv2d\(channels, channels, (\d+), padding=d")
    dilations = [2**i for i in range(DILATED_LAYERS)]
    (committed,) = {c["config"]["keypoint_doors"] for c in frontends()}
    varied = " ".join((ROOT / "docs/results/renderers_varied/README.md").read_text().split())
    seconds = re.search(r"32 channels, 8000 doors; (\d+) s", varied)
    assert seconds is not None and fe.channels == CHANNELS == 32
    mujoco = load("renderers/renderers.json")["mujoco"]["keypoint_median_px"].values()
    mc = ModelConfig()
    bound = opening_limit_bound(PRESETS["busybox"].opening_limit, store.images, trials=20_000)
    return [
        f"a view at {store.resolution} px (the store's own resolution",
        f"of issue 27 put {store.resolution} px ahead",
        f"the results of 2026-12-21 below were trained at {geo_frontend_channels()} on the fixed"
        " look",
        f"ahead of {mc.image_size} px) with CoordConv channels, a {kernel}×{kernel}"
        f" stride-{stride} convolution to a {store.resolution // stride}×"
        f"{store.resolution // stride} map of `--channels` channels (default {CHANNELS};",
        f"`--dilated-layers` (default {DILATED_LAYERS}) {dilated}×{dilated} convolutions dilated"
        f" {and_list(dilations)}",
        f"plus {fe.visibility_weight:g} × the visibility cross-entropy; {fe.keypoint_epochs}"
        f" epochs over the {fe.keypoint_doors * store.images:,} views of all {store.n} training"
        f" doors (Adam {sci(fe.lr)}, cosine to `--min-lr-fraction`"
        f" {100 * fe.min_lr_fraction:g} %, {fe.batch_views} views per step; {committed} doors"
        " before issue 41)",
        f"About {int(seconds.group(1)) / 60:.0f} min on the {cores()}-core CPU at {CHANNELS}"
        " channels",
        f"(both `--hidden` {HIDDEN} wide)",
        f"on every training door ({fe.head_epochs} epochs)",
        f"which {store.images} uniform views cannot tell ({bound:.2f} at best",
        f"nothing in a {store.resolution} px view resolves them",
        f"images {math.floor(min(mujoco))}–{math.ceil(max(mujoco))} px off",
    ]


def geo_reads() -> list[str]:
    reports = frontends()
    probe = load("deployment/runs/probe_k0.1_s0/metrics.json")["param_error"]
    bound = opening_limit_bound(
        PRESETS["busybox"].opening_limit, GenerateConfig().images, trials=20_000
    )
    rows = []
    for seed, r in enumerate(reports):
        assert r["config"]["seed"] == seed
        test, keypoints = r["test_error"], r["keypoints"]["per_keypoint"]
        cells = [f"{test[k]:.3f}" for k in GEO_COLUMNS] + [
            f"{r['train_error']['handle_offset']:.3f}"
        ]
        cells += [f"{keypoints[k]['median_px']:.2f}" for k in ("handle", "free_top")]
        rows.append(f"| {seed} | " + " | ".join(cells) + " |")

    def medians(*names: str) -> list[float]:
        return [r["keypoints"]["per_keypoint"][n]["median_px"] for r in reports for n in names]

    def bands(*bands_: int) -> list[float]:
        return [
            r["keypoints"]["per_keypoint"][n]["median_px_by_band"][b]
            for r in reports
            for n in ("hinge_top", "hinge_bottom")
            for b in bands_
        ]

    (edges,) = {tuple(r["keypoints"]["bands_deg"]) for r in reports}
    gap = [r["test_error"]["handle_offset"] - r["train_error"]["handle_offset"] for r in reports]
    l1 = [last_keypoint_l1(s) for s in range(len(reports))]
    offsets = [r["test_error"]["handle_offset"] for r in reports]
    assert all(
        r["test_error"][k] < ISSUE_27_TARGET for r in reports for k in ("handle_offset", "width")
    )
    return [
        f"({len(reports)} seeds; each seed's",
        "Every seed reads the handle offset and the width within the issue's"
        f" {ISSUE_27_TARGET:g} of their spread",
        f"keypoints placed to one pixel of a {GenerateConfig().resolution} px view.",
        "| seed | handle offset | width | hinge side | handle height | height | opening limit |"
        " handle offset, training doors | handle keypoint, median [px at"
        f" {GenerateConfig().resolution} px] |",
        *rows,
        f"(the probe's reader: {probe['handle_offset']:.2f} and {probe['width']:.2f},",
        f"test views: {span(medians('hinge_top', 'hinge_bottom'), 1)} px for the hinge,"
        f" {span(medians('handle'), 1)} px for the handle), the free edge to"
        f" {span(medians('free_top', 'free_bottom'), 1)} px",
        f"from {span(bands(0, 1), 1)} px below {edges[2]}° to {span(bands(4), 1)} px beyond"
        f" {edges[4]}°",
        f"Seed 1's keypoint net converged less within its"
        f" {reports[1]['config']['keypoint_epochs']} epochs",
        f"the {reports[0]['n_test_doors']} test doors, errors of each parameter",
        f"over its last epoch: {l1[1]:.2f} px against {l1[0]:.2f} and {l1[2]:.2f},",
        f"handle offset to {offsets[1]:.2f}. The training and test errors differ by"
        f" {span(gap, 2)}:",
        "The opening limit stays at about"
        f" {mean(r['test_error']['opening_limit'] for r in reports):.1f}:",
        f"views is {bound:.2f}).",
    ]


def geo_models() -> list[str]:
    xs = (0, 1, 2, 3, 5, 10)
    ssnp_geo = geo_regrets("ssnp-geo")
    probe_geo, ns_geo = geo_regrets("probe-geo"), geo_regrets("ns-geo")
    assert all(len(set(r)) == 1 for r in ns_geo)  # never adapts

    def means(curves: list[list[float]]) -> list[float]:
        return [mean(c[x] for c in curves) for x in xs]

    def row(label: str, values: list[float], bold: bool = False) -> str:
        cells = [f"{v:.3f}" for v in values]
        if bold:
            cells[0] = f"**{cells[0]}**"
        return f"| {label} | {len(ssnp_geo)} | " + " | ".join(cells) + " |"

    per_seed = " | ".join(slash([c[x] for c in ssnp_geo]) for x in xs)
    repro = {m: [reproduction(m)[x] for x in xs] for m in ("ssnp", "probe", "oracle")}
    oracle_runs = [old_run("summary.json", f"oracle_k0.1_s{s}_m10")["regret"][0] for s in range(3)]
    diffs = [g[0] - o for g, o in zip(ssnp_geo, oracle_runs, strict=True)]
    half = 4.303 * stdev(diffs) / math.sqrt(len(diffs))  # t(0.975, 2 degrees of freedom)
    assert mean(diffs) > 0 and mean(diffs) - half < 0 < mean(diffs) + half
    ci = [geo_run("ssnp-geo", 0.1, s)["regret_ci"][0] for s in range(3)]
    rmse = [1000 * geo_run("ssnp-geo", 0.1, s)["rmse"][0] for s in range(3)]
    ssnp_rmse = 1000 * load("geo/runs/ssnp_k0.1_s0_m10/metrics.json")["rmse"][0]
    (epochs,) = {load(p)["epochs"] for p in paths("geo/runs/ssnp-geo_k0.1_s*_m10/config.json")}
    geo0, oracle0, ssnp0 = means(ssnp_geo)[0], repro["oracle"][0], repro["ssnp"][0]
    offsets = [r["test_error"]["handle_offset"] for r in frontends()]
    return [
        f"| `ssnp-geo`, seed 0 / 1 / 2 | {len(ssnp_geo)} | {per_seed} |",
        row("`ssnp-geo`, mean", means(ssnp_geo), bold=True),
        row(f"`probe-geo`, mean ({slash([c[0] for c in probe_geo])} at x = 0)", means(probe_geo)),
        row(f"`ns-geo`, mean ({slash([c[0] for c in ns_geo])} at every x)", means(ns_geo)),
        row("`ssnp` (the paper's; reproduction, mean)", repro["ssnp"]),
        row("`probe` (reproduction, mean)", repro["probe"]),
        row("`oracle` (reproduction, mean)", repro["oracle"]),
        f"({geo0:.3f} against {oracle0:.3f} at x = 0: paired by seed, the 95 % t interval of the"
        " difference holds 0,",
        f"**The models on it, at {100 * TrainConfig().labeled:g} % labeled** (regret on the"
        f" {geo_run('ssnp-geo', 0.1, 0)['n_test_doors']} test doors",
        "| model | seeds | " + " | ".join(f"x = {x}" for x in xs) + " |",
        "is nearly as good at x = 0",
        f"the 95 % half-widths of single runs at x = 0 are {span(ci, 3)})",
        f"about {ssnp0 / geo0:.1f} times better than the paper's `ssnp` at the same {epochs}"
        f" epochs ({ssnp0:.3f})",
        f"({geo0:.3f} to {means(ssnp_geo)[-1]:.3f} by x = 10)",
        f"Its reward RMSE at x = 0 is {span(rmse, 1)} mm against the `ssnp`'s {ssnp_rmse:.1f} mm"
        " (seed 0)",
        f"seed 1, whose front-end reads the handle offset to {offsets[1]:.2f} instead of"
        f" {mean([offsets[0], offsets[2]]):.2f}, is the worst of the three"
        f" ({ssnp_geo[1][0]:.3f})",
        f"(3 seeds since: {slash([c[0] for c in ns_geo])}, mean {mean(c[0] for c in ns_geo):.3f},",
        f"at {100 * TrainConfig().labeled:g} % labeled the SSNP's advantage",
    ]


def geo_deployed() -> list[str]:
    runs = [load(p) for p in paths("geo/adapt/ssnp-geo_k0.1_s*_m10/adapt.json")]
    (setting,) = {(a["n_candidates"], a["threshold"], a["cap"], a["n_doors"]) for a in runs}
    candidates, threshold, cap, n_doors = setting
    adapt = AdaptConfig()
    assert (candidates, threshold, cap) == (adapt.candidates, adapt.threshold, adapt.cap)
    solved = [
        s["solved_fraction"] for a in runs for k, s in a["strategies"].items() if k != "random"
    ]
    assert set(solved) == {1}

    def each(strategy: str, key: str) -> str:
        return " / ".join(f"{a['strategies'][strategy][key]:g}" for a in runs)

    quartiles = ", ".join(
        f"{a['strategies']['ucb']['interactions_q25']:g}–{a['strategies']['ucb']['interactions_q75']:g}"
        for a in runs
    )
    (random,) = {
        (
            a["strategies"]["random"]["interactions_median"],
            a["strategies"]["random"]["solved_fraction"],
        )
        for a in runs
    }
    ssnp = old("adapt/ssnp_k0.1_s0_m10/adapt.json")
    oracle = old("adapt/oracle_k0.1_s0_m10/adapt.json")
    first = slash([a["strategies"]["ucb"]["regret"][0] for a in runs])
    return [
        f"behind the residual GP, {candidates} candidates a step, success at regret <"
        f" {threshold:g}, capped at {cap} tries; the {n_doors} test doors;",
        f"`ssnp-geo` at {100 * runs[0]['labeled']:g} % labeled opens every test door, with UCB in"
        f" a median of **{each('ucb', 'interactions_median')}** tries over the three seeds"
        f" (q25–q75: {quartiles}), greedy {each('greedy', 'interactions_median')}, Thompson"
        f" sampling {each('thompson', 'interactions_median')}; random search needs"
        f" {random[0]:g} and solves {100 * random[1]:.1f} %.",
        f"behind the same GP needs {ssnp['strategies']['ucb']['interactions_median']:g}"
        f" (c962afa:docs/results/adapt/, seed {ssnp['seed']}) and the oracle"
        f" {oracle['strategies']['ucb']['interactions_median']:g}.",
        f"with UCB: {first} (the `ssnp`'s: {ssnp['strategies']['ucb']['regret'][0]:.3f}).",
    ]


def geo_fractions() -> list[str]:
    curves = {k: geo_regrets("ssnp-geo", k) for k in (0.25, 0.5)}
    at = {k: [mean(c[x] for c in v) for x in (0, 10)] for k, v in curves.items()}
    seeds = {k: slash([c[0] for c in v]) for k, v in curves.items()}
    ssnp = {k: reproduction("ssnp", k) for k in (0.25, 0.5)}
    return [
        f"({len(curves[0.25])} seeds each,",
        f"`ssnp-geo` {at[0.25][0]:.3f} and {at[0.5][0]:.3f} at x = 0 (means; seeds {seeds[0.25]}"
        f" and {seeds[0.5]}), {at[0.25][1]:.3f} and {at[0.5][1]:.3f} at x = 10, against the"
        f" reproduction's `ssnp` {ssnp[0.25][0]:.3f} and {ssnp[0.5][0]:.3f} at x = 0,"
        f" {ssnp[0.25][10]:.3f} and {ssnp[0.5][10]:.3f} at x = 10",
        "**At 25 % and 50 % labeled**",
    ]


def geo_readout() -> list[str]:
    readout = load("geo/readout_ssnp_k0.1_s0.json")
    error = readout["test_error"]
    run = re.search(r"_k([\d.]+)_s(\d+)_", readout["run"])
    assert run is not None
    now = load("geo/runs/ssnp_k0.1_s0_m10/summary.json")
    before = old("runs/ssnp_k0.1_s0_m10/summary.json")
    assert now["best_val_rmse"] == before["best_val_rmse"]
    probe = load("deployment/runs/probe_k0.1_s0/metrics.json")["param_error"]
    return [
        f"({100 * float(run.group(1)):g} % labeled, seed {run.group(2)}) reads",
        f"the handle offset to {error['handle_offset']:.3f} of its spread, the width to"
        f" {error['width']:.3f}, the hinge side to {error['hinge_side']:.3f}, the handle height to"
        f" {error['handle_height']:.3f} and the height to {error['height']:.3f}.",
        f"the probe reads the handle offset to {probe['handle_offset']:.2f}, the front-end to"
        f" {span(frontend_reads(), 2)}.",
        f"best validation RMSE {now['best_val_rmse']!r} in both `summary.json` files, regret"
        f" {load('geo/runs/ssnp_k0.1_s0_m10/metrics.json')['regret'][0]:.3f} at x = 0.)",
    ]


def geo_cost() -> list[str]:
    store = GenerateConfig()
    (committed,) = {c["config"]["keypoint_doors"] for c in frontends()}
    (epochs,) = {c["config"]["keypoint_epochs"] for c in frontends()}
    (n_train,) = {c["n_train_doors"] for c in frontends()}
    train = [load(f"geo/runs/ssnp-geo_k0.1_s{s}_m10/summary.json")["train_seconds"] for s in (1, 2)]
    ssnp = load("geo/runs/ssnp_k0.1_s0_m10/summary.json")["train_seconds"]
    before = old("runs/ssnp_k0.1_s0_m10/summary.json")["train_seconds"]
    adapt = [load(p)["seconds"] for p in paths("geo/adapt/ssnp-geo_k0.1_s*_m10/adapt.json")]
    (n_doors,) = {load(p)["n_doors"] for p in paths("geo/adapt/ssnp-geo_k0.1_s*_m10/adapt.json")}
    return [
        f"the keypoint stage's {epochs} epochs over {committed * store.images:,} views, then one"
        f" pass over the {n_train * store.images:,} training views and the head.",
        f"`ssnp-geo` seeds 1 and 2, {train[0]:.0f} and {train[1]:.0f} s; the paper's `ssnp`, seed"
        f" 0, {ssnp:.0f} s (the identical computation took {before:.0f} s in the reproduction",
        f"`learning.adapt` on {n_doors} doors took {adapt[0]:.0f} s (seed 0, two threads) and"
        f" {adapt[1]:.0f} / {adapt[2]:.0f} s (seeds 1 and 2, one thread each, two at a time)",
        f"against {old('adapt/ssnp_k0.1_s0_m10/adapt.json')['seconds']:.0f} s for the"
        " reproduction's `ssnp`",
        f"every door's ten {store.resolution} px views.",
    ]


def geo_phrases() -> list[str]:
    return [
        *geo_what_it_is(),
        *geo_reads(),
        *geo_models(),
        *geo_deployed(),
        *geo_fractions(),
        *geo_readout(),
        *geo_cost(),
    ]


TRIED = {
    "sees_context": ("`--posterior-sees-context true` (q(c_a \\| A, R, c))",
                     "0.350", "0.344", "0.344", "0.328", "0.325", "0.0222 → 0.0204", "517"),
    "dropout": ("… and `--context-dropout 0.3`",
                "0.379", "0.324", "0.329", "0.327", "0.331", "0.0220 → 0.0196", "535"),
    "prior_only": ("`--context-prior true --subset-decoding true`",
                   "0.418", "0.385", "0.380", "0.371", "0.383", "0.0234 → 0.0209", "538"),
    "action_steps": ("`--action-steps 3`",
                     "0.340", "0.223", "0.184", "0.153", "0.123", "0.0212 → 0.0116", "530"),
    "weight_3": ("… `--reward-weight 3` (the reward loss 3× the image loss), seed 0",
                 "0.300", "0.223", "0.176", "0.140", "0.105", "0.0199 → 0.0097", "550"),
    "weight_10": ("… `--reward-weight 10`, seed 0",
                  "0.307", "0.223", "0.183", "0.144", "0.096", "0.0202 → 0.0104", "560"),
    "c_64": ("… `--c-dim 64` (an image code twice as large), seed 0",
             "0.325", "0.214", "0.170", "0.132", "0.094", "0.0202 → 0.0098", "582"),
    "epochs_24": ("… `--epochs 24` (twice as long; best validation epoch 10), seed 0",
                  "0.326", "0.237", "0.181", "0.144", "0.123", "0.0207 → 0.0111", "1301"),
    "np_60": ("NP, {np_epochs} epochs (as many labeled-door visits as the SSNP's {epochs} epochs)",
              "0.726", "0.453", "0.458", "0.478", "0.489", "0.0386 → 0.0235", "16"),
    "oracle_n01": ("oracle (true parameters), N(0, I) prior",
                   "0.066", "0.066", "", "", "0.066", "0.0071 → 0.0068", "36"),
}  # fmt: skip
"""The rows of "What was tried" that name no committed file: exploratory runs, each
``python -m learning.train --threads 1 --out runs/exp/NAME`` with the row's flags, then
``python -m learning.evaluate --run RUN --data data/doors`` (the table's introduction says so);
their cells as the document states them (variant, regret at x = 0, 1, 2, 4, 10, RMSE, seconds)."""
TRIED_SECONDS = {"subset_on_seed_0": "561", "oracle_then": "69"}
"""The exploratory training times of two rows whose other numbers are a committed file's."""
XS = (0, 1, 2, 4, 10)
"""The interactions of the "What was tried" table's regret columns."""


def tried(key: str, x: int) -> str:
    """An exploratory row's regret at ``x`` (:data:`TRIED`)."""
    return TRIED[key][1 + XS.index(x)]


def tried_row(key: str) -> str:
    ssnp = info("ssnp")
    cells = list(TRIED[key])
    visits = ssnp.epochs * TrainConfig().run_labeled_repeat
    cells[0] = cells[0].format(np_epochs=visits, epochs=ssnp.epochs)
    return "| " + " | ".join(cells) + " |"


def record_row(
    variant: str, regret: list, rmse: list, seconds: float, bold: bool = False, xs: tuple = XS
) -> str:
    """A row of the "What was tried" table from a committed file's curves."""
    cells = [f"{regret[x]:.3f}" if x in xs else "" for x in XS]
    if bold:
        cells = [f"**{c}**" for c in cells]
    return (
        f"| {variant} | " + " | ".join(cells) + f" | {rmse[0]:.4f} → {rmse[10]:.4f} | {seconds:.0f}"
    )


def old_seeds(path: str, model: str) -> int:
    """The seeds of an old summary.json's runs of ``model`` at 10 % labeled."""
    return len({r["seed"] for r in old(path)["runs"] if (r["model"], r["labeled"]) == (model, 0.1)})


def tried_phrases() -> list[str]:
    store, tc = GenerateConfig(), TrainConfig()
    ssnp = info("ssnp")
    paper, on, final = (
        f"{s}/summary.json" for s in ("paper_form", "subset_decoding_on", "final_defaults")
    )
    np_epochs = old("final_defaults/runs/np_k0.1_s0_m10/config.json")["epochs"]
    assert np_epochs == info("np").epochs
    n = {path: old_seeds(path, "ssnp") for path in (paper, on, final, "summary.json")}
    n_np = {path: old_seeds(path, "np") for path in (on, final)}
    random = old("final_defaults/runs/ssnp_k0.1_s0_m10/metrics.json")["random_regret"]
    assert all(abs(load(p)["random_regret"] - random) < 5e-4 for p in paths("runs/*/metrics.json"))
    on_seed0 = old_run(on, "ssnp_k0.1_s0_m10")
    oracle_then = old_run(on, "oracle_k0.1_s0_m10")
    final_seed0 = old_run(final, "ssnp_k0.1_s0_m10")
    np_seed0 = old_run(final, "np_k0.1_s0_m10")
    repro = old("runs/ssnp_k0.1_s0_m10/metrics.json")
    repro_seconds = old("runs/ssnp_k0.1_s0_m10/summary.json")["train_seconds"]
    repro_mean = old_curve("summary.json", "ssnp")
    assert [round(v, 12) for v in repro_mean] == [round(v, 12) for v in reproduction("ssnp")]
    rows = [
        record_row(
            f"the paper's form, before, mean of {n[paper]} seeds"
            " (c962afa:docs/results/paper_form/report.md"
            " and summary.json)",
            old_curve(paper, "ssnp"),
            old_curve(paper, "ssnp", "rmse"),
            old_seconds(paper, "ssnp"),
            xs=(0, 1, 10),
        ),
        record_row(
            "`--action-steps 3 --context-prior true --subset-decoding true` (the default while"
            " the subset-decoding-on grid ran; its seed-0 run `ssnp_k0.1_s0_m10` in"
            " c962afa:docs/results/subset_decoding_on/summary.json has the same regrets and RMSE,"
            f" trained in {on_seed0['train_seconds']:.0f} s)",
            on_seed0["regret"],
            on_seed0["rmse"],
            float(TRIED_SECONDS["subset_on_seed_0"]),
        ),
        record_row(
            f"the same, mean of {n[on]} seeds (the subset-decoding-on grid:"
            " c962afa:docs/results/subset_decoding_on/report.md and summary.json)",
            old_curve(on, "ssnp"),
            old_curve(on, "ssnp", "rmse"),
            old_seconds(on, "ssnp"),
        ),
        record_row(
            "`--action-steps 3 --context-prior true` (the defaults since), trained 2026-12-15,"
            f" mean of {n[final]} seeds (c962afa:docs/results/final_defaults/README.md and"
            " summary.json)",
            old_curve(final, "ssnp"),
            old_curve(final, "ssnp", "rmse"),
            old_seconds(final, "ssnp"),
        )
        + " (beside two other runs) |",
        record_row(
            "the same, seed 0 (c962afa:docs/results/final_defaults/runs/ssnp_k0.1_s0_m10/"
            "metrics.json, summary.json)",
            final_seed0["regret"],
            final_seed0["rmse"],
            final_seed0["train_seconds"],
        ),
        "| **the same defaults retrained by the reproduction of 2026-12-18, mean of"
        f" {n['summary.json']} seeds"
        " (c962afa:docs/results/runs/ssnp_k0.1_s*_m10/metrics.json)**: what today's code gives"
        + record_row(
            "",
            repro_mean,
            old_curve("summary.json", "ssnp", "rmse"),
            old_seconds("summary.json", "ssnp"),
            bold=True,
        ).removeprefix("| "),
        record_row(
            "the same, seed 0 (c962afa:docs/results/runs/ssnp_k0.1_s0_m10/)",
            repro["regret"],
            repro["rmse"],
            repro_seconds,
        ),
        record_row(
            f"NP, {np_epochs} epochs, without subset decoding (its default now), mean of"
            f" {n_np[final]} seeds"
            " (c962afa:docs/results/final_defaults/README.md and summary.json)",
            old_curve(final, "np"),
            old_curve(final, "np", "rmse"),
            old_seconds(final, "np"),
        ),
        record_row(
            f"NP, {np_epochs} epochs, with subset decoding, mean of {n_np[on]} seeds"
            " (c962afa:docs/results/subset_decoding_on/report.md and summary.json)",
            old_curve(on, "np"),
            old_curve(on, "np", "rmse"),
            old_seconds(on, "np"),
        ),
        record_row(
            f"NP, {np_epochs} epochs (its default now), seed 0"
            " (c962afa:docs/results/final_defaults/runs/np_k0.1_s0_m10/metrics.json,"
            " summary.json)",
            np_seed0["regret"],
            np_seed0["rmse"],
            np_seed0["train_seconds"],
        ),
        record_row(
            "oracle with the context prior and subset decoding (its default then; its seed-0 run"
            " `oracle_k0.1_s0_m10` in c962afa:docs/results/subset_decoding_on/summary.json has"
            f" the same regrets and RMSE, trained in {oracle_then['train_seconds']:.0f} s)",
            oracle_then["regret"],
            oracle_then["rmse"],
            float(TRIED_SECONDS["oracle_then"]),
            xs=(0, 1, 10),
        ),
        *(tried_row(key) for key in TRIED),
    ]
    return [
        f"on the default dataset ({store.n} + {store.n_test}"
        f" doors), {100 * tc.labeled:g} % labeled, seed {tc.seed} and the {ssnp.epochs} epochs",
        f"on the {store.n_test} test doors (regret against the best of {store.candidates}"
        f" candidates; a random candidate scores {random:.3f}",
        f"two runs at a time shared the {cores()}-core machine",
        "| variant (flags on top of the paper's form) | regret x=0 | "
        + " | ".join(f"x={x}" for x in XS[1:])
        + " | RMSE x=0 → 10 [m] | train [s] |",
        *rows,
        *tried_bullets(),
    ]


def old_adapt(path: str, strategy: str) -> dict:
    return old(f"{path}/adapt.json")["strategies"][strategy]


def tried_bullets() -> list[str]:
    tc, mc, ssnp, np_ = TrainConfig(), ModelConfig(), info("ssnp"), info("np")
    labeled = labeled_doors()
    repeat = tc.run_labeled_repeat
    on, final = "subset_decoding_on/summary.json", "final_defaults/summary.json"
    np_seed0 = old_run(final, "np_k0.1_s0_m10")["regret"][10]
    on_seed0 = old_run(on, "ssnp_k0.1_s0_m10")["regret"][0]
    final_seeds = [old_run(final, f"ssnp_k0.1_s{s}_m10")["regret"][0] for s in range(3)]
    sd = {
        "with": [
            "subset_decoding_on/adapt/ssnp_k0.1_s0_m10",
            "subset_decoding_off/ssnp_sd_grid_s1/adapt",
            "subset_decoding_off/ssnp_sd_grid_s2/adapt",
        ],
        "without": [f"subset_decoding_off/ssnp_nosd{s}/adapt" for s in ("", "_s1", "_s2")],
    }
    thompson = {k: [old_adapt(p, "thompson") for p in v] for k, v in sd.items()}
    medians = {k: and_list(f"{s['interactions_median']:g}" for s in v) for k, v in thompson.items()}
    solved = {k: span([100 * s["solved_fraction"] for s in v], 0) for k, v in thompson.items()}
    np_with = old_adapt("subset_decoding_on/adapt/np_k0.1_s0_m10", "ucb")
    np_without = old_adapt("subset_decoding_off/np_nosd/adapt", "ucb")
    (n_doors,) = {old(f"{p}/adapt.json")["n_doors"] for v in sd.values() for p in v}
    bench = " ".join((ROOT / "docs" / "benchmarks.md").read_text().split())
    demo = re.search(
        r"regret ([\d.]+) \(NP [^)]*\); with subset decoding on it was ([\d.]+)", bench
    )
    assert demo is not None
    weights = [tried(k, 0) for k in ("weight_3", "weight_10")]
    reward_weights = [
        re.findall(r"--reward-weight (\d+)", TRIED[k][0])[0] for k in ("weight_3", "weight_10")
    ]
    late = [float(tried(k, 10)) for k in ("weight_3", "weight_10", "c_64", "epochs_24")]
    probe = load("deployment/runs/probe_k0.1_s0/metrics.json")
    error = probe["param_error"]
    tolerance, spread = grasp_and_spread()
    oracle = old_run(on, "oracle_k0.1_s0_m10")["regret"][0]
    return [
        f"The NP gets {labeled * np_.epochs:,} labeled-door visits in its {np_.epochs} epochs;"
        f" cut to the SSNP's {round(labeled * repeat * ssnp.epochs, -3):,} it stops adapting"
        f" (x = 10: {tried('np_60', 10)}).",
        f"(x = 10: {tried('action_steps', 10)} against the NP's {np_seed0:.3f}) for little more"
        f" training time ({TRIED['action_steps'][-1]} s against"
        f" {old_seconds('paper_form/summary.json', 'ssnp'):.0f} s).",
        f"(x = 0: {tried('action_steps', 0)} → {on_seed0:.3f}, with subset decoding;"
        f" {final_seeds[0]:.3f} without)",
        f"made things worse ({tried('prior_only', 0)}):",
        "x = 0..1 regret",  # the interactions, as the text counts them
        f"made it worse from x = 2 on (x = 10: {old_curve(on, 'ssnp')[10]:.3f} against"
        f" {old_curve(final, 'ssnp')[10]:.3f}, {len(final_seeds)} seeds each:",
        f"gives {reproduction('ssnp')[10]:.3f} with it off, still below"
        f" {old_curve(on, 'ssnp')[10]:.3f} but by less,",
        f"(10 %, {n_doors} doors, without the residual GP,",
        f"needed medians of {medians['with']} interactions over {len(sd['with'])} seeds with it,"
        f" {medians['without']} without, solving about the same share of the doors"
        f" ({solved['with']} % against {solved['without']} %); the NP with UCB (seed 0)"
        f" {np_with['interactions_median']:g} and {100 * np_with['solved_fraction']:.0f} % with"
        f" it, {np_without['interactions_median']:g} and"
        f" {100 * np_without['solved_fraction']:.0f} % without",
        "for seed 0 with it, in",
        "for seeds 1 and 2 with it,",
        "made the SSNP's x = 0 regret worse",
        '("Learning: the SSNP of issue 11")',
        f"records {demo.group(2)} with subset decoding on and {demo.group(1)} with it off.",
        f"(2026-12-16, seed 0 against the default's {final_seeds[0]:.3f}):",
        "longer training: no better at x = 0**",
        "**Perception is what limits x = 0.**",
        "the reward loss at {}× or {}× the image loss".format(*reward_weights),
        f"gave {weights[0]} and {weights[1]}, c of 64 instead of {mc.c_dim} dimensions"
        f" {tried('c_64', 0)}, and 24 epochs instead of {ssnp.epochs} {tried('epochs_24', 0)}",
        f"Seed-to-seed spread at x = 0 is about"
        f" ±{(max(final_seeds) - min(final_seeds)) / 2:.2f} ({len(final_seeds)} seeds of the"
        f" default: {', '.join(f'{v:.3f}' for v in final_seeds)},",
        f"the adaptation (x = 10) stayed at {span(late, 3)}.",
        f"reads the test doors' hinge side to {error['hinge_side']:.3f} of its spread but the"
        f" handle offset only to {error['handle_offset']:.3f} and the opening limit not at all"
        f" ({error['opening_limit']:.3f}), and its x = 0 regret is"
        f" {probe['regret'][0]:.3f}",
        f"against {oracle:.3f} for the oracle",
        "(seed 0 of the subset-decoding-on grid,",
        f"the grasp tolerance ({tolerance:.0f} mm, `planning/contact.py`, against a spread of"
        f" {spread:.0f} mm:",
    ]


TRIED_HEADING = "## What was tried to make the SSNP read the door and learn from its interactions"
GEO = "## The geometry front-end (`learning.frontend`) and the models built on it"
DEPLOYMENT = "## Deployment: learning from its own tries (`learning.residual_gp`)"
PERCEPTION = "## Perception: how well the images place the handle (`bench.probe_encoders`)"
SECTIONS = {
    "# Learning: the SSNP, its baselines, training and prediction": intro_phrases,
    "## How to run": how_to_run_phrases,
    "## The models": models_phrases,
    "## Losses": losses_phrases,
    "### Guards against the known failure modes": guards_phrases,
    "## Data: labeled doors, validation doors, unlabeled rewards": data_phrases,
    '## Stores of doors and sliders (issue "Learning across mechanisms")': stores_phrases,
    "## Training": training_phrases,
    "## Defaults": defaults_phrases,
    TRIED_HEADING: tried_phrases,
    DEPLOYMENT: deployment_phrases,
    PERCEPTION: perception_phrases,
    GEO: geo_phrases,
}
"""The checked sections, by heading, and the phrases each states."""


def sections(text: str) -> dict[str, str]:
    """The document's sections (a heading down to the next heading), by heading."""
    parts = [p for p in re.split(r"(?m)^(?=#{1,3} )", text) if p]
    return {p.splitlines()[0]: p for p in parts}


def test_every_section_of_learning_md_is_checked():
    assert list(sections(DOC.read_text())) == list(SECTIONS)


@cache
def rendered() -> dict[str, list[str]]:
    """Each checked section's phrases, rendered once."""
    return {heading: phrases() for heading, phrases in SECTIONS.items()}


def check(text: str) -> tuple[list[str], list[str]]:
    """What :func:`unchecked` reports of the checked sections of ``text``."""
    found = sections(text)
    missing, loose = [], []
    for heading, phrases in rendered().items():
        body = found.get(heading, "")
        facts = [f for f in FACTS if prose(f) in prose(body)]
        lacking, unheld = unchecked(body, [*phrases, *facts])
        missing += [f"{heading}: {p}" for p in lacking]
        loose += [f"{heading}: {n}" for n in unheld]
    return missing, loose


def test_every_number_of_learning_md_is_rendered_from_its_file():
    text = prose(DOC.read_text())
    absent = [f for f in FACTS if prose(f) not in text]
    assert not absent, f"FACTS phrases docs/learning.md no longer states: {absent}"
    missing, loose = check(DOC.read_text())
    assert not missing, f"docs/learning.md does not state these as their files give them: {missing}"
    assert not loose, f"docs/learning.md states numbers no test renders: {loose}"


MUTATIONS = [
    ("has regret 0.335 at", "has regret 0.355 at"),  # a c962afa result
    ("(x = 10: 0.132 against", "(x = 10: 0.123 against"),  # a committed result
    ("the grid 96 against", "the grid 95 against"),  # a committed projection
    ("`free_nats` = 0.1 nats", "`free_nats` = 0.2 nats"),  # a setting
    ("| 128, 32, 16, 32 |", "| 128, 32, 16, 64 |"),
    ("2704 on the default store", "2705 on the default store"),  # the step budget
    ("Per door, in nats", "Per door 7, in nats"),  # a number no phrase holds
    ("| 0.301 | 0.222 | 0.168 |", "| 0.301 | 0.222 | 0.186 |"),  # a c962afa table row
    ("| 0.418 | 0.385 |", "| 0.418 | 0.358 |"),  # an exploratory row, as stated
    ("| 1 | 0.312 | 0.298 |", "| 1 | 0.312 | 0.289 |"),  # a front-end's reading
    ("medians of 8, 11 and 6", "medians of 8, 12 and 6"),  # a c962afa deployment
    ("seeds 1 and 2, 1125 and 1110 s", "seeds 1 and 2, 1125 and 1100 s"),  # a recorded time
    ("`--dilated-layers` (default 4)", "`--dilated-layers` (default 5)"),  # a front-end setting
    ("**Simulator supervision.**", "**Simulator supervision 3.**"),  # a loose number
    ("within the issue's 0.35", "within the issue's 0.25"),  # issue 27's target, checked
    ("trained at 16 on the fixed", "trained at 32 on the fixed"),  # the code that trained them
    ("issue 27 put 64 px", "issue 27 put 128 px"),  # the store's resolution
    ("an exploratory wall clock", "a wall clock"),  # the front-ends' times, unmarked: loose
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_learning_md_fails(before, after):
    text = DOC.read_text()
    assert before in text
    assert check(text.replace(before, after, 1)) != ([], [])
