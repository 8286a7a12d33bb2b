"""Every number docs/results.md states is rendered here from the file or the code it comes from:
a changed digit anywhere in the document fails.

The numbers are read off the prose (tests/_doc_numbers.py's rules), each table row and heading
ending a sentence (:func:`bounded`). Each must lie inside a phrase of :func:`phrases`, rendered
from a committed result file (docs/results/..., and the record before it as commit c962afa holds
it, which the document cites as c962afa:docs/results/...), from the code's defaults, or from
:data:`FACTS`; or inside a sentence that says it is exploratory and names its command.

Every section is checked, each by its function: the introduction and "Evaluation"
(:func:`evaluation_quotes`), "The paper's experiments" (:func:`experiments_quotes`), "Adaptive
deployment", "Running the whole thing", "The reproduction", "Deployment behind the residual GP",
"Doors and sliders together", "The geometry front-end and ssnp-geo" (:func:`geo_quotes`), "Tries
executed by a physics engine, images from another renderer" (:func:`engines_quotes`) and "The
varied look" (:func:`varied_quotes`).
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import math
import re
from functools import cache
from statistics import NormalDist, mean, median

import pytest
from _doc_numbers import (
    RESULTS,
    ROOT,
    and_list,
    assert_change_fails,
    assert_rendered,
    at_commit,
    bounded,
    load,
    paths,
    sibling,
    signed,
    span,
)

from bench.corruptions import LEVELS, SEVERITIES
from doors.data.store import GenerateConfig
from learning import experiments as ex
from learning import metrics
from learning.adapt.config import DEFAULTS as ADAPT
from learning.config import TrainConfig
from learning.evaluate import DEFAULT_MAX_CONTEXT
from learning.frontend.config import FrontEndConfig
from learning.metrics import CI_Z
from learning.registry import grid_models, info
from learning.report import paper_claims
from learning.strategies import MOSES_REFERENCE
from learning.training.budget import door_splits
from planning.regret import OPENED_REGRET

DOC = ROOT / "docs" / "results.md"


committed = sibling("learning", "test_committed_results")
record, curve, percent = committed.record, committed.curve, committed.percent


LEVEL = f"{100 * (2 * NormalDist().cdf(CI_Z) - 1):.0f} %"
"""``95 %``: the level of learning.metrics.CI_Z's half-widths (and of the claims' t intervals)."""

FACTS = (
    "Ctrl-C stops it with one line and exit status 130",  # learning.experiments.cli's statuses
    "(one line, exit status 2)",  # (tests/learning/test_experiments.py holds them)
    "stops the grid (exit status 1)",
    "(sample std, ddof = 1)",  # the definition of the half-width (learning.metrics.ci)
    "a perfect predictor scores 0",  # the regret's definition
    "every choice is optimal and the door's regret is 0",
    "reference line of Figure 4",  # the paper's figure numbers
    "dashed lines in every panel of Figure 4",
    "(the *main* runs: Figure 4 and",
    "the paper's Figure 4:",
    "RMSE version of Figure 4",
    "as CPP does in Moses et al. 2020",  # the citation
    'Interaction" (ICRA 2020)',
    "per step 1..",  # steps are counted from 1
    "**Perception is the limit at x = 0.**",  # x = 0: the images alone
    "**≥ 95 % of the doors solved",  # the targets of the issue "Deployment that opens every door"
    "**≥ 90 % solved in every handle-offset quintile",
    "**Median ≤ 3 interactions for the SSNP",
)
"""Phrases whose numbers are the text's own (a definition, a figure's number, a citation, the
issue's targets) or a behaviour another test holds."""

FRONTEND_KEYPOINT_RATIO = 1.5
"""Issue 41's target for the front-end on MuJoCo's renders: each keypoint's median error at most
this many times its error on the store's images (the text's own number, as the issue states it;
docs/results/renderers_varied/README.md)."""


def evaluation_quotes() -> list[str]:
    """## Evaluation: the evaluation's sizes and the example of the SSNP's seed-0 run."""
    store = GenerateConfig()
    m = load("runs/ssnp_k0.1_s0_m10/metrics.json")
    assert m["n_candidates"] == store.candidates and len(m["regret"]) == DEFAULT_MAX_CONTEXT + 1
    return [
        f"each x = 0..{DEFAULT_MAX_CONTEXT}",
        f"the door's {store.candidates} stored candidate actions",
        f"| {LEVEL} confidence half-width",
        f"ranks the {store.candidates} candidates",
        f"the SSNP at {percent(m['labeled'])} labeled, seed {m['seed']}, has regret"
        f" {m['regret'][10]:.3f} at x = {DEFAULT_MAX_CONTEXT} against its doors' best candidates"
        f" and {m['regret_optimum'][10]:.3f} against",
    ]


def experiments_quotes() -> list[str]:
    """## The paper's experiments: the grid's behaviour, the report, the claims table."""
    s = record()
    claim2 = re.findall(r"(\d+) %: ", s["claims"][1]["measured"])
    n = DEFAULT_MAX_CONTEXT
    plateau = paper_claims.PLATEAU_X
    numbers = [c["number"] for c in s["claims"]]
    return [
        f"Bands are {LEVEL} confidence half-widths",
        f"every run's numbers at x = 0 and x = {n}",
        f"judged on the {LEVEL} t interval",
        f"| # | claim (paper) | test: the {LEVEL} t interval",
        f"| {numbers[0]} | at x = 0 SSNP's regret is below NP's at every fraction | SSNP − NP"
        " regret at x = 0, below 0, every fraction |",
        f"| {numbers[1]} | SSNP stops improving after about {plateau} actions at"
        f" {' and '.join(k + ' %' for k in claim2)}, NP keeps improving | SSNP's regret drop from"
        f" x = {plateau} to x = {n} minus NP's, below 0, each fraction ≤ {claim2[-1]} % |",
        f"| {numbers[2]} | NS does not adapt | NS's regret drop from x = 0 to x = {n}, within"
        f" ±{paper_claims.NS_FLAT_TOLERANCE:g}, every fraction |",
        f"| {numbers[3]} | at x = 0 SSNP is comparable to NS | SSNP − NS regret at x = 0, below"
        f" +{paper_claims.COMPARABLE_TOLERANCE:g}, every fraction |",
        f"| {numbers[4]} | more images per door lower the RMSE, even with few labels | SSNP's"
        " x = 0 RMSE with",
        "(like with like), below 0, every fraction |",
        f"| {numbers[5]} | SSNP trains faster than NS pretraining + finetuning | SSNP − NS (both"
        " phases) training wall time, below 0, every fraction |",
        f"Claim {numbers[2]} holds by construction here",
        f"Claim {numbers[5]} depends on the epochs",
    ]


def adapt_quotes() -> list[str]:
    """## Adaptive deployment: learning.adapt's defaults and Moses et al.'s figures."""
    k = ADAPT.kernel
    (ucb, random, few, many) = (median.removeprefix("≈ ") for _, median in MOSES_REFERENCE)
    labels = [re.search(r"(\S+) labeled", name) for name, _ in MOSES_REFERENCE[2:]]
    assert all(labels)
    return [
        f"(on the circle, {k.psi:g} rad), the radius ({1000 * k.radius:g} mm, half the grasp"
        f" tolerance) and the goal ({k.goal:g} rad), and the tries are observed with a noise of"
        f" {k.noise:g} times",
        f"each a mean over doors with its {LEVEL} half-width",
        f"first has regret < {OPENED_REGRET:g}",
        f"within `--cap` = {ADAPT.cap} attempts counting as {ADAPT.cap}",
        f"grow past the {GenerateConfig().actions} actions seen in training",
        f"interactions to regret < {OPENED_REGRET:g} (capped at {ADAPT.cap}): about {ucb} for"
        f" GP-UCB without a learned prior, {random} for random search, about {few} with their"
        f" learned prior trained on {labels[0].group(1)} labeled mechanisms, and about {many}"
        f" with {labels[1].group(1)}.",
    ]


def reproduce_log() -> tuple[str, list[int]]:
    """reproduce_times.log: its first line, and each step's seconds."""
    log = (RESULTS / "reproduce_times.log").read_text()
    return log.splitlines()[0], [int(t) for t in re.findall(r" (\d+) s status 0: ", log)]


def minutes(seconds: int) -> str:
    """``64 min 45 s``."""
    return "{} min {} s".format(*divmod(seconds, 60))


def before(path: str) -> str:
    """A file of the record before this one, as commit c962afa holds it."""
    return at_commit("c962afa", path)


def running_quotes() -> list[str]:
    """## Running the whole thing: the demo's and the reproduction's sizes and times."""
    flags = dict(re.findall(r"--([\w-]+) (\S+)", ex.DEMO_GENERATE))
    demo, paper = ex.DEMO, ex.PAPER
    models = grid_models()

    def planned(grid: ex.GridConfig) -> int:
        images = grid.images_per_door
        return len(ex.plan_grid(models, grid.fractions, grid.seeds, images, max(images),
                                grid.seeds[:1]))  # fmt: skip

    labeled = door_splits(dataclasses.replace(TrainConfig(), labeled=demo.fractions[0], seed=0),
                          int(flags["n"])).labeled  # fmt: skip
    first, seconds = reproduce_log()
    cpus = re.search(r"on (\d+) CPUs", first)
    old = re.search(r"\| all three \| (\d+ h \d+ min) \d+ s \|", before("docs/results/README.md"))
    assert cpus is not None and old is not None
    (steps,) = {info(m).labeled_steps for m in models if info(m).reference}
    fewer = and_list(f"{k}" for k in paper.images_per_door[:-1])
    return [
        f"{flags['n']} training and {flags['n-test']} test doors at {flags['resolution']} px",
        f"{len(models)} models × {len(demo.fractions)} fraction{'s' * (len(demo.fractions) > 1)}"
        f" ({', '.join(percent(k) for k in demo.fractions)}) × {len(demo.seeds)} seed",
        f"the SSNP also at {demo.images_per_door[0]} image per door ({planned(demo)} runs)",
        f"oracle and probe on {demo.adapt_doors} test doors",
        f"{len(models)} models × {len(paper.fractions)} fractions × {len(paper.seeds)} seeds at"
        f" {paper.images_per_door[-1]} images, the SSNP also at {fewer} images per door with seed"
        f" {paper.seeds[0]} ({planned(paper)} runs)",
        f"labeled-door phase capped at {steps} steps",
        f"oracle and probe on all {load('runs/ssnp_k0.1_s0_m10/metrics.json')['n_test_doors']}"
        " test doors",
        f"| {minutes(sum(seconds))}, measured whole on the {cpus.group(1)}-core CPU",
        f"; {old.group(1)} for the record of",
        f"at {percent(demo.fractions[0])} labeled only {len(labeled)} doors are labeled",
    ]


PART = re.compile(
    r"(\d+) %(?:, m = [^:]*)?: ([-+][\d.]+) \[([-+][\d.]+), ([-+][\d.]+)\] over (\d+) \w+"
    r" \(([^)]*)\)"
)


def parts(claim: dict) -> list[tuple[str, ...]]:
    """A claim's measured parts: (fraction in %, mean, low, high, units, verdict)."""
    return PART.findall(claim["measured"])


def ci(mean: str, low: str, high: str, digits: int = 3, unit: str = "") -> str:
    """``−0.025 [−0.050, −0.000]`` (or ``+14 s [+2, +26]``) from a measured part's strings."""
    a, b, c = (signed(float(v), digits) for v in (mean, low, high))
    return f"{a}{unit} [{b}, {c}]"


def old_record() -> dict:
    """c962afa:docs/results/summary.json, the record before this one."""
    return json.loads(before("docs/results/summary.json"))


def runs_of(s: dict, model: str, labeled: float | None = None, images: int = 10) -> list[dict]:
    return [
        r for r in s["runs"]
        if (r["model"], r["images_per_door"]) == (model, images)
        and labeled in (None, r["labeled"])
    ]  # fmt: skip


def reproduction_quotes() -> list[str]:
    """## The reproduction: docs/results/ (summary.json, runs/, adapt/, reproduce_times.log),
    the record before it (c962afa) and the 5-seed set (seeds_5/)."""
    s, old = record(), old_record()
    fractions = committed.FRACTIONS
    pcts = [f"{100 * k:g}" for k in fractions]
    config = {k: load(f"runs/ssnp_k{k:g}_s0_m10/config.json") for k in fractions}
    seeds = sorted({r["seed"] for r in s["runs"]})
    n_test = load("runs/ssnp_k0.1_s0_m10/metrics.json")["n_test_doors"]
    store = GenerateConfig()
    quotes = [
        "the SSNP by its step budget: {} epochs at {} %)".format(
            and_list(config[k]["epochs"] for k in fractions), and_list(pcts)
        ),
        f"best of {store.candidates} candidates, means over {len(seeds)} seeds (a random"
        f" candidate: {s['random_regret']:.3f})",
        "| model | labeled | seeds | x = 0 | x = 1 | x = 2 | x = 4 | x = 10 |"  # table_row's x
        f" {LEVEL} half-width x = 0 | RMSE x = 0 [m] | RMSE x = 10 [m] | training [s] |",
    ]
    # Against the record before: which means lie outside its band.
    old_epochs = json.loads(before("docs/results/runs/ssnp_k0.1_s0_m10/config.json"))["epochs"]
    quotes.append(f"the SSNP at {old_epochs} epochs everywhere")
    outside = {}
    for model in grid_models():
        for k in fractions:
            for x in (0, 10):
                new, was = curve(s, model, k)["mean"][x], curve(old, model, k)
                if abs(new - was["mean"][x]) > was["ci"][x]:
                    outside.setdefault(model, []).append((k, x, new, was["mean"][x], was["ci"][x]))
    assert set(outside) == {"ns", "oracle"}
    assert all(curve(s, "np", k)["mean"] == curve(old, "np", k)["mean"] for k in fractions)
    ns = outside["ns"]
    assert {x for _, x, *_ in ns} == {0, 10} and len({k for k, *_ in ns}) == 2
    ns0 = [o for o in ns if o[1] == 0]
    ((k_or, x_or, new_or, was_or, ci_or),) = outside["oracle"]
    quotes += [
        f"Every x = 0 and x = 10 mean of the SSNP, the NP and the probe lies inside that record's"
        f" {LEVEL} band",
        "The NS lies outside at {} (x = 0: {:.3f} against {:.3f} ± {:.3f}, and {:.3f} against"
        " {:.3f} ± {:.3f}), better".format(
            and_list(percent(o[0]) for o in ns0), *ns0[0][2:], *ns0[1][2:]
        ),
        f"the oracle at {percent(k_or)} at x = {x_or} ({new_or:.3f} against {was_or:.3f} ±"
        f" {ci_or:.3f}), worse by {abs(new_or - was_or) - ci_or:.4f} beyond the band",
    ]
    verdicts = [
        (c["verdict"], o["verdict"]) for c, o in zip(s["claims"], old["claims"], strict=True)
    ]
    same = [c["number"] for c, (v, w) in zip(s["claims"], verdicts, strict=True) if v == w]
    (now_holds,) = [c["number"] for c, (v, w) in zip(s["claims"], verdicts, strict=True) if v != w]
    assert s["claims"][now_holds - 1]["verdict"] == "holds"
    six = s["claims"][5]
    open6 = [p[0] for p in parts(six) if p[5].startswith("not resolved")]
    quotes += [
        f"The verdicts of claims {and_list(same[:-1])} are the same; claim {now_holds} now holds",
        f"claim {six['number']} still {six['verdict']} overall, but at"
        f" {and_list(k + ' %' for k in open6)} it is no longer resolved",
    ]
    # Against the paper's claims: each claim's heading and what the prose adds to it.
    quotes.append(f"each interval is the {LEVEL} t interval of the mean paired difference, over"
                  f" the {len(seeds)} seeds, or over the {n_test} test doors")  # fmt: skip
    for c in s["claims"]:
        verdict = c["verdict"][0].upper() + c["verdict"][1:]
        quotes.append(f"**{c['number']}. {c['statement']}** {verdict}")
    ablation = {(r["seed"], r["images_per_door"]) for r in s["runs"] if r["images_per_door"] < 10}
    (ab_seed,) = {seed for seed, _ in ablation}
    quotes += [
        f"SSNP's drop from x = {paper_claims.PLATEAU_X} to {DEFAULT_MAX_CONTEXT} minus NP's",
        f"(A fraction holds when the interval lies below +{paper_claims.COMPARABLE_TOLERANCE:g}.)",
        f"the ablation ran at seed {ab_seed}, so {s['main_images_per_door']} images are compared"
        f" with {min(m for _, m in ablation)} at seed {ab_seed}",
    ]
    # At 5 seeds.
    five = load("seeds_5/summary.json")
    added = sorted({r["seed"] for r in five["runs"]} - set(seeds))
    one_image = sorted({r["seed"] for r in five["runs"] if r["images_per_door"] == 1})
    c2, c4, c5, c6 = (five["claims"][n - 1] for n in (2, 4, 5, 6))
    fails2 = [p for p in parts(c2) if p[5] == "fails"]
    open2 = [p[0] for p in parts(c2) if p[5].startswith("not resolved")]
    assert c4["verdict"] == "holds" and c5["verdict"] == "holds"
    fails6 = [p for p in parts(c6) if p[5] == "fails"]
    open6 = [p[0] for p in parts(c6) if p[5].startswith("not resolved")]
    quotes += [
        f"with seeds {and_list(added)} added, the 1-image ablation at seeds"
        f" {one_image[0]}–{one_image[-1]}",
        f"claim {c2['number']} **fails** at {and_list(p[0] for p in fails2)} % (the SSNP's drop"
        f" from x = {paper_claims.PLATEAU_X} to {DEFAULT_MAX_CONTEXT} minus the NP's,"
        f" {ci(*fails2[0][1:4])}: it keeps improving more than the NP, not less) and is not"
        f" resolved at {and_list(open2)} %",
        f"claim {c4['number']} **holds** at every fraction (SSNP − NS"
        f" {', '.join(ci(*p[1:4]) for p in parts(c4))})",
        f"claim {c5['number']} holds over {parts(c5)[0][4]} seeds",
        f"claim {c6['number']} fails at {and_list(p[0] for p in fails6)} %"
        f" ({ci(*fails6[0][1:4], digits=0, unit=' s')}) and is not resolved at {and_list(open6)} %",
        f"stay at its {len(seeds)} seeds",
        f"**At {len({r['seed'] for r in five['runs']})} seeds**",
        f"**Claim {six['number']}, why it does not hold.**",
    ]
    rmse_at = re.search(r"RMSE at x = (\d+) \[m\]", s["claims"][4]["criterion"])
    assert rmse_at is not None
    quotes.append(f"RMSE at x = {rmse_at.group(1)} in m,")
    quotes += claim6_quotes(s, config) + beyond_quotes(s)
    return quotes


def claim6_quotes(s: dict, config: dict) -> list[str]:
    """Claim 6, why it does not hold: the SSNP's schedule and the NS's phases."""
    repeat = re.search(r"round\((\d\.\d+) / self\.labeled\)", inspect.getsource(TrainConfig))
    assert repeat is not None
    profile = {
        (r["model"], r["threads"]): r["ms"]["total"] for r in load("speed/profile.json")["results"]
    }
    finetune = [
        mean(load(p)["finetune_seconds"] for p in paths(f"runs/ns_k{k:g}_s*_m10/summary.json"))
        for k in committed.FRACTIONS
    ]
    ssnp, ns = (committed.train_time(s, m, 0.1)["train_seconds"] for m in ("ssnp", "ns"))
    ns_epochs = load("runs/ns_k0.1_s0_m10/config.json")["epochs"]
    eight = load("ssnp_8_epochs/runs/ssnp_k0.5_s0_m10/config.json")["epochs"]
    eight_x10 = mean(
        load(p)["regret"][10] for p in paths("ssnp_8_epochs/runs/ssnp_k0.5_s*_m10/metrics.json")
    )
    (was,) = [c for c in load("geo/c962afa_curves.json")["curves"]
              if (c["model"], c["labeled"]) == ("ssnp", 0.5)]  # fmt: skip
    assert abs(eight_x10 - was["mean"][10]) > was["ci"][10]
    return [
        f"visited round({repeat.group(1)} / fraction) times an epoch and every step is followed by"
        f" {TrainConfig().action_steps} action-model steps",
        f"(docs/benchmarks.md: {profile['ssnp', 1]:.0f} against {profile['ns', 1]:.0f} ms a step)",
        "computed once ({} s here)".format(and_list(f"{v:.0f}" for v in finetune)),
        f"brought the SSNP to {ssnp:.0f} s at {percent(0.1)} against the NS's {ns:.0f} s"
        f" ({ns_epochs} pretraining epochs",
        "At {} it trains {} epochs".format(
            " and ".join(percent(k) for k in committed.FRACTIONS[1:]),
            " and ".join(str(config[k]["epochs"]) for k in committed.FRACTIONS[1:]),
        ),
        f"({eight} epochs at {percent(0.5)} fell outside the earlier record's band at x ="
        f" {DEFAULT_MAX_CONTEXT}:",
    ]


def beyond_quotes(s: dict) -> list[str]:
    """Beyond the claims: the SSNP against the NP at every x, perception, deployment, budget."""
    fractions = committed.FRACTIONS
    quotes = []
    between, outside = [], {}
    for k in fractions:
        a, b = curve(s, "ssnp", k), curve(s, "np", k)
        d = [u - v for u, v in zip(a["mean"], b["mean"], strict=True)]
        between.append(
            f"{100 * k:g} % {signed(d[0])}{' at x = 0' if k == fractions[0] else ''}, then between"
            f" {signed(min(d[1:]))} and {signed(max(d[1:]))}"
        )
        outside[k] = [x for x in range(len(d)) if abs(d[x]) > a["ci"][x] + b["ci"][x]]
    quotes.append("; ".join(between))
    last = fractions[-1]
    d = [
        u - v
        for u, v in zip(curve(s, "ssnp", last)["mean"], curve(s, "np", last)["mean"], strict=True)
    ]
    level = [x for x in range(len(d)) if x not in outside[last]]
    level_from = min(x for x in level if all(y in level for y in range(x, len(d))))
    below = min(x for x in range(len(d)) if all(v > 0 for v in d[x:]))
    (labeled,) = {
        load(p)["n_labeled_doors"] for p in paths(f"runs/np_k{last:g}_s*_m10/summary.json")
    }
    assert outside[fractions[0]] == list(range(len(d))) and outside[fractions[1]] == outside[last]
    quotes += [
        f"At {percent(last)} the NP, with {labeled} labeled training doors, is level at x ="
        f" {level[0]} and from x = {level_from}, where its mean falls below the SSNP's, by at most"
        f" {max(d[below:]):.3f}",
        f"the sum of the two {LEVEL} half-widths at every x at {percent(fractions[0])}, and at x ="
        f" {and_list(outside[fractions[1]])} at {percent(fractions[1])} and at {percent(last)}",
    ]
    # Perception.
    probe = [curve(s, "probe", k)["mean"][0] for k in fractions]
    oracle = [curve(s, "oracle", k)["mean"][0] for k in fractions]
    errors = [load(p)["param_error"] for p in paths("runs/probe_k0.1_s*_m10/metrics.json")]
    reads = {name: mean(e[name] for e in errors)
             for name in ("hinge_side", "handle_offset", "opening_limit")}  # fmt: skip
    front = [load(p)["test_error"]["handle_offset"] for p in paths("geo/frontend_s*/report.json")]
    quotes += [
        "reaches {} from the same images ({} %) and the oracle {}".format(
            and_list(f"{v:.3f}" for v in probe),
            " / ".join(f"{100 * k:g}" for k in fractions),
            and_list(f"{v:.3f}" for v in oracle),
        ),
        f"the probe reads the hinge side to {reads['hinge_side']:.2f} of its spread, the handle"
        f" offset to {reads['handle_offset']:.2f} and the opening limit not at all"
        f" ({reads['opening_limit']:.2f};",
        f"reads the handle offset to {span(front, 2)} with simulator supervision",
    ]
    # Deployment.
    adapt = {a["model"]: a for a in s["adapt"]}
    ssnp = load("adapt/ssnp_k0.1_s0_m10/adapt.json")
    order = ("ssnp", "np", "probe", "oracle")
    names = {"ssnp": "the SSNP", "np": "the NP", "probe": "the probe", "oracle": "the oracle"}

    def median(model: str, strategy: str = "ucb") -> str:
        return f"{adapt[model]['strategies'][strategy]['interactions_median']:g}"

    def quartiles(model: str) -> str:
        u = adapt[model]["strategies"]["ucb"]
        return f"[{u['interactions_q25']:g}, {u['interactions_q75']:g}]"

    solved = {
        a["strategies"][g]["solved_fraction"]
        for a in adapt.values()
        for g in ("greedy", "ucb", "thompson")
    }
    random = adapt["ssnp"]["strategies"]["random"]
    u = adapt["ssnp"]["strategies"]["ucb"]
    was = json.loads(before("docs/results/adapt/ssnp_k0.1_s0_m10/adapt.json"))["strategies"]["ucb"]
    seeds3 = [load(p)["strategies"]["ucb"]["interactions_median"]
              for p in paths("deployment/ssnp_k0.1_s*_m10/adapt.json")]  # fmt: skip
    quotes += [
        f"**Deployment** ({percent(ssnp['labeled'])}, seed {ssnp['seed']}, all {ssnp['n_doors']}"
        " test doors, behind the residual GP",
        f"executed regret < {ssnp['threshold']:g} and the share solved within {ssnp['cap']}",
        f"the SSNP {median('ssnp')} interactions [quartiles {quartiles('ssnp')[1:-1]}], "
        + ", ".join(f"{names[m]} {median(m)} {quartiles(m)}" for m in order[1:])
        + f", every one solving {100 * min(solved):.0f} % of the doors (greedy: "
        + ", ".join(median(m, "greedy") for m in order)
        + "; Thompson: "
        + ", ".join(median(m, "thompson") for m in order)
        + f", also {100 * min(solved):.0f} %)",
        f"falls from {u['regret'][0]:.3f} at the first try to {u['regret'][-1]:.3f} at the tenth",
        f"Random search: median {random['interactions_median']:g} [{random['interactions_q25']:g},"
        f" {random['interactions_q75']:g}], {percent(random['solved_fraction'])} solved",
        f"gave the SSNP {was['interactions_median']:g} [{was['interactions_q25']:g},"
        f" {was['interactions_q75']:g}] with UCB, and {len(seeds3)} seeds of",
        f"SSNP gave {and_list(f'{v:g}' for v in seeds3)} (docs/results/deployment/)",
    ]
    assert len(u["regret"]) == 10 and min(solved) == 1
    # Budget.
    first, seconds = reproduce_log()
    cpus = re.search(r"on (\d+) CPUs", first)
    assert cpus is not None
    main = {m: sum(r["train_seconds"] for r in runs_of(s, m)) for m in grid_models()}
    ablation = [r for r in s["runs"] if r["images_per_door"] < s["main_images_per_door"]]
    hours = sum(r["train_seconds"] + r["eval_seconds"] for r in s["runs"]) / 3600
    quotes += [
        f"took {minutes(sum(seconds))} on the {cpus.group(1)}-core CPU",
        f"{seconds[1]} s generating the store, {round(seconds[2] / 60)} min the grid",
        f"The grid's {len(s['runs'])} runs add up to {hours:.2f} h of one-thread",
        f"the SSNP's {len(runs_of(s, 'ssnp'))} main runs trained {main['ssnp']:.0f} s, its"
        f" {len(ablation)} ablation runs {sum(r['train_seconds'] for r in ablation):.0f} s, the"
        f" NS's {main['ns']:.0f} s (counting each shared pretraining three times), the probe's"
        f" {main['probe']:.0f} s, the NP's {main['np']:.0f} s and the oracle's"
        f" {main['oracle']:.0f} s",
    ]
    return quotes


def gp_quotes() -> list[str]:
    """## Deployment behind the residual GP: docs/results/deployment/ and the deployments before
    the GP (c962afa:docs/results/subset_decoding_off/)."""
    runs = {
        name: load(f"deployment/{name}/adapt.json")
        for name in ("ssnp_k0.1_s0_m10", "ssnp_k0.1_s1_m10", "ssnp_k0.1_s2_m10",
                     "np_k0.1_s0_m10", "probe_k0.1_s0_m10", "oracle_k0.1_s0_m10")
    }  # fmt: skip
    ssnp = [runs[f"ssnp_k0.1_s{s}_m10"] for s in range(3)]
    alone = load("deployment/residual_none/ssnp_k0.1_s0_m10/adapt.json")
    more = [load(p) for p in paths("deployment/candidates_1000/*/adapt.json")]
    (n_doors,) = {r["n_doors"] for r in [*runs.values(), alone, *more]}
    assert {r["residual"] for r in runs.values()} == {"gp"} and alone["residual"] == "none"
    (labeled,) = {r["labeled"] for r in runs.values()}
    seeds = [r["seed"] for r in ssnp]
    strategies = ("ucb", "greedy", "thompson")

    def med(r: dict, g: str) -> str:
        return f"{r['strategies'][g]['interactions_median']:g}"

    def quart(r: dict, g: str = "ucb") -> str:
        u = r["strategies"][g]
        return f"[{u['interactions_q25']:g}, {u['interactions_q75']:g}]"

    def solved(r: dict, g: str) -> str:
        return f"{100 * r['strategies'][g]['solved_fraction']:.0f} %"

    rows = [
        "| SSNP, seeds {} | {}, {} each | ".format(
            " / ".join(map(str, seeds)), " / ".join(med(r, "ucb") for r in ssnp),
            solved(ssnp[0], "ucb"),
        )
        + " | ".join(f"{' / '.join(med(r, g) for r in ssnp)}, {solved(ssnp[0], g)}"
                     for g in strategies[1:])
        + f" | seed {alone['seed']}: {med(alone, 'ucb')} {quart(alone)}, {solved(alone, 'ucb')} |"
    ]  # fmt: skip
    for name, label in (("np", "NP"), ("probe", "probe"), ("oracle", "oracle")):
        r = runs[f"{name}_k0.1_s0_m10"]
        rows.append(
            f"| {label}, seed {r['seed']} | {med(r, 'ucb')} {quart(r)}, {solved(r, 'ucb')} | "
            f"{med(r, 'greedy')}, {solved(r, 'greedy')} | {med(r, 'thompson')},"
            f" {solved(r, 'thompson')} | |"
        )
    random = ssnp[0]["strategies"]["random"]
    rows.append(
        f"| random search | {med(ssnp[0], 'random')} {quart(ssnp[0], 'random')},"
        f" {percent(random['solved_fraction'])} | | | |"
    )
    every = {r["strategies"][g]["solved_fraction"] for r in runs.values() for g in strategies}
    assert every == {1.0}
    breakdowns = [metrics.breakdown(r) for r in runs.values()]
    assert all(
        set(v) == {1.0} for b in breakdowns for g in strategies
        for v in (b["by_quintile"][g], b["by_side"][g].values())
    )  # fmt: skip
    lone = metrics.breakdown(alone)["by_quintile"]
    lowest, highest = ([100 * lone[g][i] for g in strategies] for i in (0, -1))
    earlier = [
        json.loads(before(f"docs/results/subset_decoding_off/ssnp_nosd{s}/adapt/adapt.json"))
        for s in ("", "_s1", "_s2")
    ]
    thompson = [100 * r["strategies"]["thompson"]["solved_fraction"] for r in earlier]
    third = [
        sum(ok and i <= 3 for i, ok in zip(u["interactions"], u["solved"], strict=True))
        / len(u["solved"])
        for u in (r["strategies"]["ucb"] for r in ssnp)
    ]
    met = [
        s
        for s, r in zip(seeds, ssnp, strict=True)
        if r["strategies"]["ucb"]["interactions_median"] <= 3
    ]
    missed = [s for s in seeds if s not in met]
    ucb = [r["strategies"]["ucb"] for r in ssnp]
    ratio = [u["regret"][-1] / u["regret"][0] for u in ucb]
    (steps,) = {len(u["regret"]) for u in ucb}
    alone_ucb = alone["strategies"]["ucb"]
    alone_solved = [100 * alone["strategies"][g]["solved_fraction"] for g in strategies]
    more_ucb = [r["strategies"]["ucb"] for r in more]
    (n_more,) = {r["n_candidates"] for r in more}
    tries = [u["interactions_median"] - 1 for u in ucb]
    return [
        *rows,
        f"residual GP (2026-12-18, {percent(labeled)} labeled)",  # the date is not prose
        f"on the {n_doors} test doors: the SSNP at {len(ssnp)} seeds, the NP, the probe and the"
        f" oracle at seed 0, and the SSNP of seed {alone['seed']} deployed alone",
        f"executed regret < {ssnp[0]['threshold']:g} [quartiles], share solved within"
        f" {ssnp[0]['cap']}:",
        f"within {ssnp[0]['cap']} interactions: met**, {100 * min(every):.0f} % for every model",
        f"(before: the SSNP with Thompson sampling {span(thompson, 0)} %)",
        f"met**, {100 * min(every):.0f} % in each quintile",
        f"(the model alone: {span(lowest, 0)} % in the lowest quintile, {span(highest, 0)} % in the"
        " highest)",
        "met on seeds {} ({}), not on seed {} ({})**".format(
            and_list(met),
            ", ".join(med(ssnp[s], "ucb") for s in met),
            and_list(missed),
            ", ".join(med(ssnp[s], "ucb") for s in missed),
        ),
        f"at the default {ADAPT.candidates} candidates per step; {and_list(map(percent, third))}"
        " of the doors are solved by the third try",
        f"Choosing among {n_more} random candidates per step",
        "gives {} over the {} seeds, {} % solved".format(
            and_list(f"{u['interactions_median']:g}" for u in more_ucb),
            len(more),
            f"{100 * min(u['solved_fraction'] for u in more_ucb):.0f}",
        ),
        f"**Mean executed regret at step {steps} at most half that at step 1: met**, SSNP UCB "
        + ", ".join(f"{u['regret'][0]:.3f} → {u['regret'][-1]:.3f}" for u in ucb)
        + f" ({span(ratio, 2)} of step 1)",
        f"(seed {alone['seed']} UCB {alone_ucb['regret'][0]:.3f} → {alone_ucb['regret'][-1]:.3f})",
        f"(all {100 * min(every):.0f} % against {100 * random['solved_fraction']:.0f} %; alone,"
        f" the SSNP solved {span(alone_solved, 0)} %, fewer than random)",
        f"has regret {span([u['regret'][0] for u in ucb], 2)} at step 1",
        f"the GP then needs {span(tries, 0)} more tries",
    ]


def mechanisms_quotes() -> list[str]:
    """## Doors and sliders together: docs/results/mechanisms/runs/."""
    summary = load("mechanisms/runs/ssnp_k0.1_s0_m10/summary.json")
    m = load("mechanisms/runs/ssnp_k0.1_s0_m10/metrics.json")
    seeds = paths("mechanisms/runs/ssnp_k0.1_s*_m10/metrics.json")
    return [
        f"{summary['n_train_doors'] + summary['n_val_doors']} training items and"
        f" {m['n_test_doors']} test items, half of each kind), at {percent(m['labeled'])} labeled"
        f" over {len(seeds)} seeds",
    ]


def geo_quotes() -> list[str]:
    """## The geometry front-end and ssnp-geo: docs/results/geo/ (each seed's front-end, runs
    and deployment; c962afa_curves.json, the paper's models of the record before) and the
    paper-setting probe of docs/results/deployment/runs/."""
    fractions = committed.FRACTIONS
    fronts = [load(p)["test_error"] for p in paths("geo/frontend_s*/report.json")]
    n_seeds = len(fronts)
    seeds = range(n_seeds)
    probe = load("deployment/runs/probe_k0.1_s0/metrics.json")
    old = {(c["model"], c["labeled"]): c for c in load("geo/c962afa_curves.json")["curves"]}
    assert {c["n_seeds"] for c in old.values()} == {n_seeds}
    n = DEFAULT_MAX_CONTEXT

    def regrets(model: str, k: float) -> list[list[float]]:
        found = [load(p)["regret"] for p in paths(f"geo/runs/{model}_k{k:g}_s*_m10/metrics.json")]
        assert all(len(r) == n + 1 for r in found)
        return found

    def seed_means(runs: list[list[float]]) -> list[float]:
        return [mean(r[x] for r in runs) for x in range(n + 1)]

    def slashed(values) -> str:
        return " / ".join(f"{v:.3f}" for v in values)

    geo = {k: regrets("ssnp-geo", k) for k in fractions}
    assert all(len(geo[k]) == n_seeds for k in fractions)
    means = {k: seed_means(geo[k]) for k in fractions}
    ssnp, oracle = old["ssnp", fractions[0]]["mean"], old["oracle", fractions[0]]["mean"]
    first = means[fractions[0]]
    assert all(g < s for g, s in zip(first, ssnp, strict=True))
    gap = min(
        s - g for k in fractions for g, s in zip(means[k], old["ssnp", k]["mean"], strict=True)
    )
    assert gap > 0
    adapt = [load(p) for p in paths("geo/adapt/ssnp-geo_k0.1_s*_m10/adapt.json")]
    (n_doors,) = {a["n_doors"] for a in adapt}
    assert {a["strategies"]["ucb"]["solved_fraction"] for a in adapt} == {1.0}
    rows = [
        f"| {percent(k)} | {slashed(r[0] for r in geo[k])} ({means[k][0]:.3f}) |"
        f" {slashed(r[n] for r in geo[k])} ({means[k][n]:.3f}) |"
        f" {old['ssnp', k]['mean'][0]:.3f} / {old['ssnp', k]['mean'][n]:.3f} |"
        for k in fractions
    ]
    # The worst seed: the same at every fraction and the worst front-end.
    (worst,) = {max(seeds, key=lambda s: geo[k][s][0]) for k in fractions}
    assert worst == max(seeds, key=lambda s: fronts[s]["handle_offset"])
    (others,) = {f"{fronts[s]['handle_offset']:.2f}" for s in seeds if s != worst}
    # The NS on the front-end: the same at every x.
    ns = regrets("ns-geo", fractions[0])
    assert all(max(r) - min(r) < 5e-4 for r in ns)
    ns_mean = seed_means(ns)
    (ns_quarter,) = regrets("ns-geo", fractions[1])
    probe_geo = seed_means(regrets("probe-geo", fractions[0]))
    (probe_quarter,) = regrets("probe-geo", fractions[1])
    (quarter_seed,) = {
        load(p)["seed"]
        for model in ("ns-geo", "probe-geo")
        for p in paths(f"geo/runs/{model}_k{fractions[1]:g}_s*_m10/metrics.json")
    }
    readout = load("geo/readout_ssnp_k0.1_s0.json")["test_error"]["handle_offset"]
    return [
        f"({n_seeds} seeds unless said;",
        "reads the handle offset to {} of its spread on the test doors and the width to {}".format(
            slashed(f["handle_offset"] for f in fronts), slashed(f["width"] for f in fronts)
        ),
        f"where the paper-setting probe (seed {probe['seed']}) reads"
        f" {probe['param_error']['handle_offset']:.2f} and {probe['param_error']['width']:.2f}.",
        f"regret from images alone (x = 0) is {first[0]:.3f} on average"
        f" ({slashed(r[0] for r in geo[fractions[0]])},",
        f"against {ssnp[0]:.3f} for the paper's `ssnp` and {oracle[0]:.3f} for the oracle; it is"
        f" below the `ssnp` at every x ({first[n]:.3f} against {ssnp[n]:.3f} at x = {n})",
        f"it solves all {n_doors} test doors, UCB median "
        + " / ".join(f"{a['strategies']['ucb']['interactions_median']:g}" for a in adapt),
        f"At every fraction and every x the {n_seeds}-seed mean of",
        f"by {gap:.3f} or more:",
        f"| labeled | `ssnp-geo` x = 0, seeds {' / '.join(map(str, seeds))} (mean) | x = {n}"
        f" (mean) | paper's `ssnp` x = 0 / x = {n} ({n_seeds}-seed mean) |",
        *rows,
        f"Seed {worst} is the worst at every fraction, as its front-end is (handle offset"
        f" {fronts[worst]['handle_offset']:.3f} of its spread against {others})",
        f"at {percent(fractions[0])} reads {slashed(r[0] for r in ns)} at x = 0 (mean"
        f" {ns_mean[0]:.3f}) and, like the NS, does not adapt (the same at x = {n})",
        f"beats it by {ns_mean[0] - first[0]:.3f} at x = 0 and {ns_mean[n] - first[n]:.3f} at"
        f" x = {n}. At {percent(fractions[1])} only seed {quarter_seed} ran ({ns_quarter[0]:.3f}).",
        f"reads {probe_geo[0]:.3f} at {percent(fractions[0])} (mean of {n_seeds} seeds) and"
        f" {probe_quarter[0]:.3f} at {percent(fractions[1])} (seed {quarter_seed})",
        f"reads the handle offset to only {readout:.3f} of",
    ]


def whole_span(values) -> str:
    """``15–23``: the whole numbers the values lie between."""
    values = list(values)
    return f"{math.floor(min(values))}–{math.ceil(max(values))}"


def looks() -> tuple[dict, dict]:
    """The fixed-look and the randomised-look front-ends' bench figures (bench.renderers)."""
    return load("renderers/renderers.json"), load("renderers_randomised/renderers.json")


def engines_quotes() -> list[str]:
    """## Tries executed by a physics engine: docs/results/engines/ (each deployment's
    adapt.json), docs/results/executors/agreement.json, the renderers' figures
    (docs/results/renderers/, renderers_randomised/) and the analytic deployments of the NP
    before (c962afa:docs/results/adapt/np_k0.1_s0_m10/adapt.json)."""

    def ucb(folder: str, strategy: str = "ucb") -> dict:
        return load(f"engines/{folder}/adapt.json")["strategies"][strategy]

    def med(u: dict) -> str:
        return f"{u['interactions_median']:g}"

    runs = {p.removesuffix("/adapt.json"): load(p) for p in paths("engines/*/*/adapt.json")}
    assert all(not r["failed_doors"] for r in runs.values())
    (labeled,) = {r["labeled"] for r in runs.values()}
    (seed,) = {r["seed"] for r in runs.values()}
    (n50,) = {r["n_doors"] for name, r in runs.items() if name.endswith("mujoco_50")}
    geo_pb, ssnp_pb = ucb("ssnp-geo_k0.1_s0_m10/pybullet"), ucb("ssnp_k0.1_s0_m10/pybullet")
    random_pb = ucb("ssnp-geo_k0.1_s0_m10/pybullet", "random")
    geo_mj = ucb("ssnp-geo_k0.1_s0_m10/mujoco_50")
    shown = ucb("ssnp-geo_k0.1_s0_m10/pybullet_mujoco_renders")
    remedy = ucb("ssnp-geo_randomised_k0.1_s0_m10/pybullet_mujoco_renders")
    np_pb, np_mj = ucb("np_k0.1_s0_m10/pybullet"), ucb("np_k0.1_s0_m10/mujoco_50")
    ssnp_mj = ucb("ssnp_k0.1_s0_m10/mujoco_50")
    n_doors = runs["engines/ssnp-geo_k0.1_s0_m10/pybullet"]["n_doors"]
    assert geo_pb["solved_fraction"] == geo_mj["solved_fraction"] == 1
    assert shown["solved_fraction"] < random_pb["solved_fraction"]
    np_before = json.loads(before("docs/results/adapt/np_k0.1_s0_m10/adapt.json"))
    np_an = np_before["strategies"]["ucb"]
    assert np_before["n_doors"] == n_doors
    np_an50 = np_an["interactions"][:n50]
    agreement = {r["engine"]: r for r in load("executors/agreement.json")["results"]}
    fixed, randomised = looks()
    fixed_look = load("engines/ssnp-geo_randomised_k0.1_s0_m10/run/metrics_fixed_look.json")
    was = load("geo/runs/ssnp-geo_k0.1_s0_m10/metrics.json")
    seen = max(fixed["pyrender"]["keypoint_median_px"].values())
    return [
        f"`ssnp-geo` ({percent(labeled)}, seed {seed}) still solves all {n_doors} test doors in a"
        f" median of {med(geo_pb)} try with UCB, the paper's `ssnp` in {med(ssnp_pb)}, and random"
        f" search {percent(random_pb['solved_fraction'])} (median {med(random_pb)}); with MuJoCo"
        f" executing (first {n50} doors) `ssnp-geo` solves all of them, median {med(geo_mj)}:",
        f"(Spearman {agreement['pybullet']['spearman']:.3f} over {agreement['pybullet']['tries']}"
        f" tries for PyBullet, {agreement['mujoco']['spearman']:.3f} for MuJoCo:",
        f"solves only {percent(shown['solved_fraction'])} (median {med(shown)}), worse than random"
        f" search: its front-end's keypoints are"
        f" {whole_span(fixed['mujoco']['keypoint_median_px'].values())} px off on them (under"
        f" {math.ceil(10 * seen) / 10:.1f} px on the store's images;",
        f"reads MuJoCo's renders to {span(randomised['mujoco']['keypoint_median_px'].values(), 1)}"
        " px",
        f"solves {percent(remedy['solved_fraction'])} of the doors shown them, median"
        f" {med(remedy)}, at the price of {fixed_look['regret'][0]:.3f} against"
        f" {was['regret'][0]:.3f} at x = 0 on the fixed look.",
        f"median {med(np_an)} → {med(np_pb)} tries and {100 * np_an['solved_fraction']:g} →"
        f" {percent(np_pb['solved_fraction'])} solved with PyBullet,"
        f" {median(np_an50):g} → {med(np_mj)} and {percent(np_mj['solved_fraction'])} with MuJoCo"
        f" (first {n50} doors); the paper's `ssnp` with MuJoCo {med(ssnp_mj)},"
        f" {percent(ssnp_mj['solved_fraction'])}.",
    ]


def varied_quotes() -> list[str]:
    """## The varied look: docs/results/renderers_varied/ (the front-ends' bench figures, the
    deployment, the paper's SSNP's runs), the fixed and randomised looks' figures, and the
    corruptions' levels (bench.corruptions)."""
    config = load("renderers_varied/frontend_varied32k8000_s0/config.json")
    defaults = FrontEndConfig()
    assert (config["channels"], config["keypoint_doors"]) == (
        defaults.channels,
        defaults.keypoint_doors,
    )
    assert config["keypoint_doors"] == GenerateConfig().n
    figures = load("renderers_varied/renderers.json")["images"]
    second = load("renderers_varied/frontend_varied32k8000_s1/renderers.json")["images"]
    fixed, randomised = looks()

    def offset(images: dict) -> float:
        return images["geometry_error_spread"]["handle_offset"]

    middle = SEVERITIES[len(SEVERITIES) // 2]
    held = [offset(figures[f"{name} {middle}"])
            for name in ("gaussian_noise", "gaussian_blur", "brightness", "jpeg")]  # fmt: skip
    contrast = LEVELS["contrast"][SEVERITIES.index(middle)]
    deployed = load("renderers_varied/ssnp-geo_k0.1_s0_m10/pybullet_mujoco_renders/adapt.json")
    assert (deployed["executor"], deployed["renderer"], deployed["failed_doors"]) == (
        "pybullet",
        "mujoco",
        [],
    )
    u = deployed["strategies"]["ucb"]
    assert u["solved_fraction"] == 1
    engines = {
        look: load(f"engines/{folder}/pybullet_mujoco_renders/adapt.json")["strategies"]["ucb"]
        for look, folder in (
            ("fixed", "ssnp-geo_k0.1_s0_m10"),
            ("randomised", "ssnp-geo_randomised_k0.1_s0_m10"),
        )
    }

    def regret(run: str, images: str) -> dict:
        return load(f"renderers_varied/runs/{run}_k0.1_s0_m10/metrics_{images}.json")

    varied = {i: regret("varied_ssnp", i) for i in ("pyrender", "mujoco")}
    blind = {i: regret("fixed_ssnp", i) for i in ("pyrender", "mujoco")}
    (random,) = {m["random_regret"] for m in (*varied.values(), *blind.values())}
    (labeled,) = {m["labeled"] for m in (*varied.values(), *blind.values())}
    errors = {i: figures[i]["keypoint_median_px"] for i in ("store", "mujoco")}
    ratio = {k: errors["mujoco"][k] / errors["store"][k] for k in errors["store"]}
    beyond = sorted(k for k, r in ratio.items() if r > FRONTEND_KEYPOINT_RATIO)
    assert beyond == ["free_top", "handle"]
    return [
        f"as wide ({config['channels']} channels) on all {config['keypoint_doors']} training doors",
        f"reads MuJoCo's renders of the default store's test views to"
        f" {span(errors['mujoco'].values(), 1)} px (randomised look:"
        f" {span(randomised['mujoco']['keypoint_median_px'].values(), 1)}; fixed look:"
        f" {whole_span(fixed['mujoco']['keypoint_median_px'].values())}) and the handle offset to"
        f" {offset(figures['mujoco']):.3f} of its spread ({offset(randomised['mujoco']):.3f};"
        f" {offset(fixed['mujoco']):.3f}), against {offset(figures['store']):.3f} on the store's"
        f" own images (fixed-look front-end: {offset(fixed['pyrender']):.3f}); a second seed of"
        f" the same defaults reads {offset(second['mujoco']):.3f} and"
        f" {offset(second['store']):.3f}.",
        f"it reads the handle offset to {span(held, 2)}; under a contrast of {contrast:g} to"
        f" {offset(figures[f'contrast {middle}']):.2f}.",
        f"solves all {deployed['n_doors']} test doors, median {u['interactions_median']:g} tries"
        f" [{u['interactions_q25']:g}, {u['interactions_q75']:g}] (randomised look:"
        f" {percent(engines['randomised']['solved_fraction'])}, median"
        f" {engines['randomised']['interactions_median']:g}; fixed look:"
        f" {percent(engines['fixed']['solved_fraction'])}).",
        f"no labels but its {percent(labeled)}, scores a regret of"
        f" {varied['mujoco']['regret'][0]:.3f} at x = 0 on MuJoCo's renders and"
        f" {varied['pyrender']['regret'][0]:.3f} on the store's, where the fixed-look `ssnp`"
        f" scores {blind['mujoco']['regret'][0]:.3f} (a random candidate {random:.3f}) and"
        f" {blind['pyrender']['regret'][0]:.3f}",
        f"keypoints {ratio['handle']:.2f}× and {ratio['free_top']:.2f}× their in-domain error on"
        f" MuJoCo's renders against {FRONTEND_KEYPOINT_RATIO:g}×",
    ]


@cache
def phrases() -> tuple[str, ...]:
    """Every number-bearing phrase of the sections checked, rendered from its file."""
    return (
        *evaluation_quotes(),
        *experiments_quotes(),
        *adapt_quotes(),
        *running_quotes(),
        *committed.results_quotes(record()),
        *reproduction_quotes(),
        *gp_quotes(),
        *mechanisms_quotes(),
        *geo_quotes(),
        *engines_quotes(),
        *varied_quotes(),
        *FACTS,
    )


def checked(text: str) -> str:
    """The document, each table row and heading ending a sentence."""
    return bounded(text)


def test_every_number_of_results_md_is_rendered_from_its_file():
    assert_rendered(checked(DOC.read_text()), phrases())


MUTATIONS = [
    ("has regret 0.108 at x = 10", "has regret 0.118 at x = 10"),  # a run's metrics.json
    ("| ssnp | 10 % | 3 | 0.316 |", "| ssnp | 10 % | 3 | 0.317 |"),  # the reproduction's table
    ("−0.025 [−0.050, −0.000]", "−0.025 [−0.060, −0.000]"),  # seeds_5's claims
    ("0.348 ± 0.004", "0.348 ± 0.005"),  # the record before (c962afa)
    ("the probe's 984 s", "the probe's 985 s"),  # the runs' train_seconds
    ("3 / 3 / 4, 100 % each", "3 / 3 / 3, 100 % each"),  # docs/results/deployment/
    ("took 64 min 45 s on", "took 64 min 46 s on"),  # reproduce_times.log
    ("radius (6 mm,", "radius (7 mm,"),  # a setting (learning.residual_gp.Kernel)
    ("capped at 7000 steps", "capped at 6000 steps"),  # a setting (learning.registry)
    ("within ±0.01, every", "within ±0.02, every"),  # a setting (learning.report.paper_claims)
    ("about 67 for GP-UCB", "about 68 for GP-UCB"),  # learning.strategies.MOSES_REFERENCE
    ("8000 training items", "9000 training items"),  # docs/results/mechanisms/
    ("### The claims table", "### The 6 claims table"),  # a number no phrase holds
    # the row after the demo's exploratory one: each row ends a sentence (bounded)
    ("64 min 45 s, measured whole", "64 min 45 s, measured 7 times whole"),
    ("0.243 / 0.312 / 0.241 of its spread", "0.243 / 0.313 / 0.241 of its spread"),  # geo/
    ("| 25 % | 0.053 / 0.090 / 0.057 (0.067) |", "| 25 % | 0.053 / 0.090 / 0.057 (0.068) |"),
    ("by 0.040 or more", "by 0.050 or more"),  # geo/c962afa_curves.json against geo/runs/
    ("against 0.24)", "against 0.25)"),  # the other seeds' front-ends
    ("UCB median 1 / 2 / 1", "UCB median 1 / 1 / 1"),  # geo/adapt/
    ("median 4 → 9 tries", "median 5 → 9 tries"),  # c962afa:docs/results/adapt/np_k0.1_s0_m10/
    ("over 300 tries for PyBullet", "over 310 tries for PyBullet"),  # executors/agreement.json
    ("(a random candidate 0.712)", "(a random candidate 0.711)"),  # renderers_varied/runs/
    ("1.69× and 1.71×", "1.68× and 1.71×"),  # renderers_varied/renderers.json's ratio
    ("(32 channels)", "(16 channels)"),  # a setting (learning.frontend.config.FrontEndConfig)
    ("\n0.2 to 0.67.", "\n0.3 to 0.67."),  # a setting (bench.corruptions.LEVELS)
    ("against 1.5×", "against 1.4×"),  # issue 41's target (FRONTEND_KEYPOINT_RATIO)
    ("## The varied look:", "## The varied look 2:"),  # a number no phrase holds
]


@pytest.mark.parametrize(("before_", "after"), MUTATIONS)
def test_a_changed_number_of_results_md_fails(before_, after):
    assert_change_fails(DOC.read_text(), before_, after, phrases(), checked)
