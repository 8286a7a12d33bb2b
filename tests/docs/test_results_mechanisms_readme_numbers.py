"""Every number docs/results/mechanisms/README.md states is rendered here from the file or the
code it comes from: a changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

The set's numbers come from its own files (mechanisms.json, the runs' summary.json and
metrics.json, the per-kind door/summary.json, the front-ends' report.json, cost/mechanisms.json),
the doors-only record (docs/results/summary.json, docs/results/renderers_varied/) and the code's
defaults (doors.data.store.GenerateConfig, learning.adapt.config.AdaptConfig,
learning.registry, bench.mechanisms.compare, learning.strategies.MOSES_REFERENCE). The tables and
the questions' intervals are tests/learning/test_mechanism_results.py's ``readme_quotes``.
"""

from __future__ import annotations

import inspect
import re

import pytest
from _doc_numbers import (
    RESULTS,
    and_list,
    assert_change_fails,
    assert_rendered,
    load,
    paths,
    sibling,
    signed,
    span,
)
from PIL import Image

from bench.mechanisms import compare
from doors.data.store import GenerateConfig
from learning.adapt.config import AdaptConfig
from learning.registry import info
from learning.report.statistics import t975
from learning.strategies import MOSES_REFERENCE

SET = RESULTS / "mechanisms"
DOC = SET / "README.md"
KNEE = 3
"""The x at which the README splits the SSNP's door curve ("falls by ... from x = 0 to 3 and by
... after"): the text's own choice of where the curve flattens."""

WORDS = ("no", "one", "two", "three")
"""How the README writes a count of seeds."""

FACTS = (
    "issue 38)",  # the issue the set answers
    "ICRA 2020",  # CPP's citation (Moses et al.)
    "Claim 1 per kind",  # the paper's claim's number
    "x = 0",  # the curves' first point: no context yet (the paper's x axis)
    "is not below 0)",  # the criterion of a question: the interval's upper end below 0
    "against the target's 4;",  # issue 38's target of the SSNP's median tries, as it states it
    "| ≥ 99 %, ≤ 4, ≥ 95 % |",  # issue 38's targets (solved, median tries, first primitive)
    "| ≥ 99 %, ≤ 2, ≥ 99 % |",
    "| ≥ 95 %, ≤ 3, ≥ 99 % |",
)
"""Phrases whose numbers are the text's own (a citation, a claim's number, the issue's targets)."""


def setup_phrases(m: dict) -> list[str]:
    """What ran: the machine, the store and the files."""
    summaries = [load(p) for p in paths("mechanisms/runs/*/summary.json")]
    stated = ("usable_cpus", "cpu", "python", "torch")
    (machine,) = {tuple(s["environment"][k] for k in stated) for s in summaries}
    cpus, cpu, python, torch = machine
    assert all("avx512f" in s["environment"]["cpu_flags"] for s in summaries)
    (train,) = {s["n_train_doors"] + s["n_val_doors"] for s in summaries}
    (actions,) = {s["n_actions"] for s in summaries}
    metrics = load("mechanisms/runs/ssnp_k0.1_s0_m10/metrics.json")
    n_test = metrics["n_test_doors"]
    (per_kind,) = {row["n_doors"] for d in m["deployments"] for row in d["by_kind"].values()}
    store = GenerateConfig(n=train, n_test=n_test, mechanisms=tuple(m["kinds"]))
    blocks = store.n_blocks("train") + store.n_blocks("test")
    colours = inspect.signature(Image.Image.quantize).parameters["colors"].default
    return [
        f'on this project\'s {cpus}-core CPU ({cpus} vCPUs "{cpu}" with AVX-512; Python {python},'
        f" torch {torch}",
        f"The store holds {train} training items",
        f"{train // len(m['kinds'])} of each) and {n_test} test items ({per_kind} of each)",
        f"every item's {actions} stored interactions",
        f"every one of the store's {blocks} blocks",
        f"reduced to {colours} colours",
    ]


def table_phrases(m: dict) -> list[str]:
    """The three tables and their headings."""
    x = m["x"]
    (per_kind,) = {row["n_doors"] for d in m["deployments"] for row in d["by_kind"].values()}
    (seed,) = {load(d["file"].removeprefix("docs/results/"))["seed"] for d in m["deployments"]}
    level = re.search(r"two-sided (\d+) % quantile", t975.__doc__ or "")
    assert level is not None
    phrases = [
        f"All at {100 * m['fraction']:g} % labeled, {m['images_per_door']} images per door,"
        f" {per_kind} test items of each kind",
        f"the report's paired {level.group(1)} % t intervals",
        f"| model | door x=0 | door x={x} | slider x=0 | slider x={x} | doors-only record x=0"
        f" | record x={x} |",
        f"| difference minus its margin [{level.group(1)} % CI] |",
        f"UCB behind the residual GP, {AdaptConfig().candidates} fresh candidates per step,"
        f" the seed-{seed} run",
    ]
    for name, row in m["models"].items():
        cells = [*row["door"], *row["slider"], *row["record"]]
        phrases.append(f"| {name} | " + " | ".join(f"{v:.3f}" for v in cells) + " |")
    (seeds,) = {len(row["seeds"]) for row in m["models"].values()}
    phrases.append(f"at today's defaults over {seeds} seeds)")
    for q in m["questions"]:
        mean_, low, high = q["interval"]
        phrases.append(
            f"| {q['kind']} | {q['question']} | {mean_:+.3f} [{low:+.3f}, {high:+.3f}] over"
            f" {q['n']} {q['units']} | {q['verdict']} |"
        )
    return phrases + sibling("learning", "test_mechanism_results").readme_quotes(m)


def findings_phrases(m: dict) -> list[str]:
    """The list of what holds and what does not."""
    rows, x = m["models"], m["x"]
    deployed = {(d["model"], d["executor"]): d["by_kind"] for d in m["deployments"]}
    ssnp, np_ = deployed["ssnp", "analytic"], deployed["np", "analytic"]
    record = load("summary.json")
    (record_ssnp,) = [a for a in record["adapt"] if a["model"] == "ssnp"]
    margin = inspect.signature(compare).parameters["oracle_margin"].default
    door_geo = next(q for q in m["questions"] if q["kind"] == "door" and "oracle" in q["question"])
    mean_, low, high = door_geo["interval"]
    fronts = [load(p) for p in paths("mechanisms/frontend_s*/report.json")]
    (trained,) = {f["n_train_doors"] for f in fronts}
    errors = [f["test_error"] for f in fronts]
    doors_only = [
        load(p)["images"]["store"]["geometry_error_spread"]["handle_offset"]
        for p in paths("renderers_varied/*renderers.json")
        + paths("renderers_varied/*/renderers.json")
    ]
    cost = rows["ssnp"]["door_minus_record"]
    at_0 = [cost[s][0] for s in sorted(cost)]
    at_x = [cost[s][1] for s in sorted(cost)]
    within = sum(abs(d) <= margin for d in at_0)
    door_curve = next(
        c["mean"]
        for c in load("mechanisms/door/summary.json")["curves"]
        if (c["model"], c["metric"]) == ("ssnp", "regret")
    )
    summary = load("mechanisms/runs/ssnp_k0.1_s0_m10/summary.json")
    labeled_doors = (summary["n_train_doors"] + summary["n_val_doors"]) // len(m["kinds"])
    budget = load("mechanisms/runs/ssnp_k0.1_s0_m10/metrics.json")["by_kind"]
    geo_cost = [d[0] for d in rows["ssnp-geo"]["door_minus_record"].values()]
    train = load("mechanisms/cost/mechanisms.json")
    ratios = [r["train_seconds"] / r["baseline_train_seconds"] for r in train["models"].values()]
    ratio = train["train_time"]["ratio"]
    cost_runs = load("mechanisms/cost/mixed/ssnp_k0.1_s0_m10/config.json")
    return [
        "on every slider ({:.0f} %)".format(100 * np_["slider"]["first_primitive_match"]),
        "needs a median of {:g} tries on sliders and {:g} on doors".format(
            np_["slider"]["median_tries"], np_["door"]["median_tries"]
        ),
        "(median {:g} tries".format(ssnp["door"]["median_tries"]),
        "the SSNP's median was {:g} (".format(
            record_ssnp["strategies"]["ucb"]["interactions_median"]
        ),
        f"at most the oracle + {margin:g}: holds on sliders",
        "(its door regret {:.3f} against the oracle's {:.3f}".format(
            rows["ssnp-geo"]["door"][0], rows["oracle"]["door"][0]
        ),
        f"{signed(mean_)} [{signed(low)}, {signed(high)}] over {door_geo['n']} seeds",
        f"at its default cap of {info('oracle').labeled_steps} steps on the labeled",
        "reads a slider's parameters badly ({:.3f})".format(rows["oracle"]["slider"][0]),
        "({:.3f}) would not hold".format(rows["ssnp-geo"]["slider"][0]),
        f"trained on {trained // 2} doors and {trained // 2} sliders of the varied look",
        "handle offset to {} of its spread on its own test split".format(
            span((e["handle_offset"] for e in errors), 2)
        ),
        f"trained on {trained} doors: {span(doors_only, 2)} on the doors-only store's test doors",
        "a slider's kind to {} and its track's direction to {}".format(
            span((e["kind"] for e in errors), 3),
            span([e[k] for e in errors for k in ("axis_cos2", "axis_sin2")], 3),
        ),
        f"{', '.join(map(signed, at_0))} at x = 0, within {margin:g} for"
        f" {WORDS[within]} seed{'s' * (within != 1)} of {WORDS[len(at_0)]};"
        f" {', '.join(map(signed, at_x))} at x = {x}",
        f"falls by {door_curve[0] - door_curve[KNEE]:.3f} from x = 0 to {KNEE} and by"
        f" {door_curve[KNEE] - door_curve[x]:.3f} after",
        f"keeps falling to x = {x}",
        f"({labeled_doors}, {round(labeled_doors * m['fraction'])} of them labeled at"
        f" {100 * m['fraction']:g} %)",
        f"so {summary['n_actions']} interactions tell a door's reward about as much as"
        f" {summary['n_actions'] // 2} of the record's",
        f"({summary['epochs']} epochs at {100 * summary['labeled']:g} %)",
        "against {:.3f} / {:.3f} and {:.3f} at the budget".format(
            budget["door"]["regret"][0], budget["door"]["regret"][x], budget["slider"]["regret"][0]
        ),
        f"door regret at x = 0 is {span(geo_cost, 3)} above",
        "({:.3f} at x = 0, {:.3f} at x = {})".format(*rows["ssnp"]["slider"], x),
        "reaches {:.3f}: at its step budget".format(rows["ns"]["slider"][0]),
        "in a median of {:g} tries".format(ssnp["slider"]["median_tries"]),
        f"**Cost: holds, {ratio:.2f}×.**",
        f"({m['train_time']['ratio']:.2f}× the record's",
        f"seed-{cost_runs['seed']} runs at {100 * cost_runs['labeled']:g} % on the doors-only",
        "trained {:.0f} s against {:.0f} s, **{:.2f}×** (per model {}×)".format(
            train["train_time"]["mixed_seconds"],
            train["train_time"]["baseline_seconds"],
            ratio,
            span(ratios, 2),
        ),
        f"twice the SSNP's steps at {100 * m['fraction']:g} %",
        f"(the doors' x = {x} gap)",
    ]


def cpp_phrases() -> list[str]:
    """CPP's published medians, as learning.strategies holds them (random search aside)."""
    (ucb, _random, *learned) = MOSES_REFERENCE
    return [f"| {ucb[0]} | {ucb[1]} |", *(f"| its {name} | {median} |" for name, median in learned)]


def phrases() -> list[str]:
    m = load("mechanisms/mechanisms.json")
    assert and_list(m["kinds"]) == "door and slider"
    return [
        *setup_phrases(m),
        *table_phrases(m),
        *findings_phrases(m),
        *cpp_phrases(),
        f"x = {m['x']}",
        *FACTS,
    ]


def test_every_number_of_the_mechanisms_readme_is_rendered_from_its_file():
    assert_rendered(DOC.read_text(), phrases())


MUTATIONS = [
    ("| ssnp | 0.338 |", "| ssnp | 0.339 |"),  # a result (the regret table)
    ("−0.028 [−0.085,", "−0.027 [−0.085,"),  # an interval in the prose
    ("trained 705 s against 720 s", "trained 715 s against 720 s"),  # the cost measurement
    ("offset to 0.48–0.50", "offset to 0.48–0.51"),  # a front-end's report
    ("100 fresh candidates", "200 fresh candidates"),  # a setting (AdaptConfig)
    ("cap of 7000 steps", "cap of 6000 steps"),  # a setting (learning.registry)
    ("| ≈ 2–3 |", "| ≈ 2.5 |"),  # CPP's published medians
    ("## What ran", "## What ran 2"),  # a number no phrase holds
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_the_mechanisms_readme_fails(before, after):
    assert_change_fails(DOC.read_text(), before, after, phrases())
