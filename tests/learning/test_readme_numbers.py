"""Every number README.md states is rendered here from the file or the code it comes from: a
changed digit anywhere in its prose fails.

The numbers are read off the prose (code blocks, inline code, link targets and dates aside).
Each must lie inside a quote of :func:`quotes`: a phrase rendered from a committed result file
(docs/results/...), from the code's defaults, or from the package's metadata, and found in the
README as rendered; or inside a sentence that says it is exploratory and names its command
(tests/_doc_numbers.py's rules).
:data:`FACTS` are the few phrases whose numbers are facts of the text itself (an interval's
ends, a version range), listed so that nothing else passes unchecked.
"""

from __future__ import annotations

import json
import math
import re
from statistics import mean

import pytest
import tomllib
from _doc_numbers import (
    RESULTS,
    ROOT,
    and_list,
    assert_change_fails,
    assert_rendered,
    load,
    paths,
    span,
)
from test_committed_results import curve, deployed, readme_quotes, record

import doors
from doors.data.store import GenerateConfig
from planning.regret import OPENED_REGRET, TRY_CAP

README = ROOT / "README.md"
FACTS = (
    "in (0, π] (lower is 0, closed)",
    "RGB in [0, 1]",
    "outside (0, π]",
    "Ruckig (1-DoF",
    "gymnasium 1.x",
    "exits with status 2",  # doors.cli's one-line errors (tests/doors/test_cli.py holds them)
    "one-line error with exit status 2",
    "Judged by the 95 % t interval",  # the claims' criterion (learning.report.paper_claims)
    "comparable to the NS at x = 0)",  # the paper's claim 4, as it states it
)
"""Phrases whose numbers are the text's own (an interval, a version range, a DoF count) or a
behaviour another test holds."""


def settings_quotes() -> list[str]:
    """The settings the README states, from the code and the package's metadata."""
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    python = pyproject["project"]["requires-python"].removeprefix(">=")
    (ray,) = pyproject["project"]["optional-dependencies"]["ray"]
    torch = re.search(r"^TORCH_VERSION \?= (\S+)$", (ROOT / "Makefile").read_text(), re.M)
    assert torch is not None
    store = GenerateConfig()
    quotes = [
        f"Python ≥ {python}",
        f"serves torch {torch.group(1)} as a CPU build",
        f"Ray {ray.removeprefix('ray==')}",
        f"per door {store.images} rendered {store.resolution}×{store.resolution} images",
        f"{store.actions} actions with rewards",
        f"per test door {store.candidates} candidate actions",
        f"opened (regret below {OPENED_REGRET:g}) and is truncated after {TRY_CAP} tries",
    ]
    for name, preset in doors.PRESETS.items():
        quotes.append(preset_row(name, preset))
    return quotes


def preset_row(name: str, preset: doors.Preset) -> str:
    """The README's presets table row of ``name`` but its first and its handle-height cells,
    from ``doors.PRESETS``."""
    width, height = (f"{low:.2f}–{high:.2f}" for low, high in (preset.width, preset.height))
    offset = "{:.0f}–{:.0f} % of width".format(*(100 * v for v in preset.handle_offset_fraction))
    limit = "{:.0f}–{:.0f}°".format(*(math.degrees(v) for v in preset.opening_limit))
    if preset.handle_height is None:
        return f"| {width} | {height} | {offset} | anywhere the bar fits | {limit} |"
    return f"| {width} | {height} | {offset} | {span(list(preset.handle_height), 2)} m | {limit} |"


def benchmark(stage: str, name: str) -> float:
    """A figure of the committed benchmark record (docs/benchmarks.json)."""
    stages = json.loads((ROOT / "docs" / "benchmarks.json").read_text())["stages"]
    (value,) = [f["value"] for f in stages[stage]["figures"] if f["name"] == name]
    return value


def record_quotes() -> list[str]:
    """The reproduction's numbers (docs/results/summary.json, reproduce_times.log)."""
    s = record()
    at_50 = [curve(s, "ssnp", 0.5)["mean"][x] - curve(s, "np", 0.5)["mean"][x] for x in range(11)]
    lower_from = min(x for x in range(11) if all(d > 0 for d in at_50[x:]))
    verdicts = {c["number"]: c["verdict"] for c in s["claims"]}
    holds = [n for n, v in verdicts.items() if v == "holds"]
    open_ = [n for n, v in verdicts.items() if v.startswith("not resolved")]
    (failed,) = [n for n, v in verdicts.items() if v == "fails"]
    oracle = [curve(s, "oracle", k)["mean"][0] for k in (0.1, 0.25, 0.5)]
    probe = [curve(s, "probe", k)["mean"][0] for k in (0.1, 0.25, 0.5)]
    log = (RESULTS / "reproduce_times.log").read_text()
    minutes, seconds = divmod(sum(int(t) for t in re.findall(r" (\d+) s status 0: ", log)), 60)
    n_test = load("runs/ssnp_k0.1_s0_m10/metrics.json")["n_test_doors"]
    runs = len(list((RESULTS / "runs").glob("*/summary.json")))
    grid = {(r["model"], r["labeled"], r["seed"]) for r in s["runs"]}
    models_, fractions, seeds = (sorted({key[i] for key in grid}) for i in range(3))
    ssnp = deployed(s, "ssnp")
    (ssnp_deployed,) = [a for a in s["adapt"] if a["model"] == "ssnp"]
    cpus = re.search(r"make reproduce(?:-\w+)? on (\d+) CPUs", log)
    assert cpus is not None
    plateau = re.search(r"after about (\d+) actions", s["claims"][1]["statement"])
    assert plateau is not None
    fraction_verdicts = re.findall(r"(\d+) %: [^;]*\((\w+)", s["claims"][5]["measured"])
    fails_at = [k for k, v in fraction_verdicts if v == "fails"]
    open_at = [k for k, v in fraction_verdicts if v == "not"]
    x10 = {k: [curve(s, m, k)["mean"] for m in ("ssnp", "np")] for k in (0.1, 0.25, 0.5)}
    below = [f"{100 * k:g}" for k, (a, b) in x10.items() if all(map(float.__lt__, a, b))]
    level = [f"{100 * k:g}" for k in x10 if f"{100 * k:g}" not in below]
    deployment = paths("deployment/ssnp_k0.1_s*_m10/adapt.json")
    (candidates,) = {
        load(p)["n_candidates"] for p in paths("deployment/candidates_1000/*/adapt.json")
    }
    five = load("seeds_5/summary.json")["claims"]
    return readme_quotes(s) + [
        f"the grid of {len(models_)} models",
        f"× {len(fractions)} labeled fractions × {len(seeds)} seeds",
        f"({runs} runs, two at a time)",
        f"{minutes} min {seconds} s with",
        f"(means over {len(seeds)} seeds, from docs/results/summary.json)",
        f"the NP's mean is lower from x = {lower_from} by at most {max(at_50):.3f}",
        f"reaches {mean(probe):.2f} from the same images and the oracle {span(oracle, 2)}",
        f"(over the {len(seeds)} seeds, or over the {n_test} test doors",
        f"six claims {and_list(holds)} (more images help) hold",
        f"{open_[0]} (the SSNP plateaus after {plateau.group(1)} interactions, the NP does not)"
        f" and {open_[1]}",
        f"the SSNP keeps improving after {plateau.group(1)} interactions",
        f"{failed} fails at {and_list(fails_at)} % and is not resolved at {and_list(open_at)} %",
        f"on the {cpus.group(1)}-core CPU on",
        f"it stays below the NP at {and_list(below)} % (x = 10:",
        f"level with it at {and_list(level)} %",
        f"the SSNP at {100 * ssnp_deployed['labeled']:g} % solves",
        f"{len(deployment)} seeds of the SSNP of , and {candidates} candidates per step",
        f"(the deployment at {len(deployment)} SSNP seeds",
        f"are not resolved with {len(seeds)} seeds",
        f"With {len({r['seed'] for r in load('seeds_5/summary.json')['runs']})} seeds",
        f"claim 4 {five[3]['verdict']} and claim 2 {five[1]['verdict']} at 10 %",
        f"solves all {n_test} test doors within {ssnp['cap']} interactions",
    ]


def geo_quotes() -> list[str]:
    """The geometry front-end's and the -geo models' numbers (docs/results/geo/)."""
    reads = [load(p)["test_error"]["handle_offset"] for p in paths("geo/frontend_s*/report.json")]
    probe = [
        load(p)["param_error"]["handle_offset"] for p in paths("runs/probe_k0.1_s*/metrics.json")
    ]
    geo = [
        mean(load(p)["regret"][0] for p in paths(f"geo/runs/ssnp-geo_k{k:g}_s*/metrics.json"))
        for k in (0.1, 0.25, 0.5)
    ]
    before = load("geo/c962afa_curves.json")["curves"]
    ssnp = [c["mean"][0] for c in before if c["model"] == "ssnp"]
    (oracle,) = [c["mean"][0] for c in before if (c["model"], c["labeled"]) == ("oracle", 0.1)]
    tries = [load(p)["strategies"]["ucb"]["interactions_median"]
             for p in paths("geo/adapt/ssnp-geo_k0.1_s*/adapt.json")]  # fmt: skip
    return [
        f"reads the handle offset to {span(reads, 2)} of its spread (the record's probe:"
        f" {mean(probe):.2f})",
        "regret {:.3f} / {:.3f} / {:.3f} at 10 / 25 / 50 % labeled (3 seeds, 12 epochs at every"
        " fraction".format(*geo),
        "{:.3f} / {:.3f} / {:.3f}, its oracle {:.3f} at 10 %".format(*ssnp, oracle),
        f"median of {span(tries, 0)} tries",
    ]


def varied_quotes() -> list[str]:
    """The varied look's numbers (docs/results/renderers_varied/)."""
    mujoco = load("renderers_varied/renderers.json")["images"]["mujoco"]["keypoint_median_px"]
    runs = "renderers_varied/runs/{}_ssnp_k0.1_s0_m10/metrics_mujoco.json"
    varied, fixed = (load(runs.format(look))["regret"][0] for look in ("varied", "fixed"))
    adapt = load("renderers_varied/ssnp-geo_k0.1_s0_m10/pybullet_mujoco_renders/adapt.json")
    return [
        f"(MuJoCo's) to {span(list(mujoco.values()), 1)} px",
        f"door in a median of {adapt['strategies']['ucb']['interactions_median']:g} tries with"
        " PyBullet executing",
        f"scores {varied:.3f} at x = 0 on MuJoCo's renders, where the fixed-look one is blind"
        f" ({fixed:.3f})",
    ]


def mechanism_quotes() -> list[str]:
    """The mechanism set's numbers (docs/results/mechanisms/)."""
    config = load("mechanisms/runs/ssnp_k0.1_s0_m10/config.json")
    seeds = len(paths("mechanisms/runs/ssnp_k0.1_s*_m10/config.json"))
    cost = load("mechanisms/cost/mechanisms.json")
    return [
        f"{100 * config['labeled']:g} % labeled, {seeds} seeds; its numbers in",
        f"door regret with {load('mechanisms/mechanisms.json')['x']} interactions",
        f"({cost['train_time']['ratio']:.2f}× for the five models' seed-0 runs",
    ]


def quotes() -> list[str]:
    env = round(benchmark("env", "native vector env: tries per CPU-second"), -3)
    return [
        *settings_quotes(),
        *record_quotes(),
        *geo_quotes(),
        *varied_quotes(),
        *mechanism_quotes(),
        f"(about {env:,.0f} tries per CPU-second)",
        *FACTS,
    ]


def test_every_number_of_the_readme_is_rendered_from_its_file():
    assert_rendered(README.read_text(), quotes())


MUTATIONS = [
    ("0.071 /", "0.051 /"),  # ssnp-geo at 10 % (issue 42's examples first)
    ("probe: 0.62", "probe: 0.42"),
    ("its oracle 0.055", "its oracle 0.044"),
    ("reaches 0.21", "reaches 0.11"),
    ("at most 0.016", "at most 0.006"),
    ("1, 3 and 5 (more images help) hold", "1, 2, 3, 4 and 5 (more images help) hold"),
    ("Python ≥ 3.10", "Python ≥ 3.9"),  # a setting
    ("| 0.08–0.15 |", "| 0.08–0.16 |"),  # the presets table
    ("about 21,000 tries", "about 31,000 tries"),  # a benchmark
    ("## Install", "## Install 7"),  # a number no phrase holds
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_the_readme_fails(before, after):
    assert_change_fails(README.read_text(), before, after, quotes())
