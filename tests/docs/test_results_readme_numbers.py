"""Every number docs/results/README.md states is rendered here from the file or the code it comes
from: a changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

The record's numbers come from this folder's files (summary.json, reproduce_times.log, runs/,
adapt/), the sets it lists from theirs, the sets that left the folder from commit c962afa
(``c962afa:docs/results/...``, read with ``git show``), the grid's replay from
bench.grid_schedule over the committed runs, the pinned trajectories' tolerances from
tests/learning/ and the settings from the code's defaults (learning.registry, learning.config,
learning.adapt.config, doors.data.store).
"""

from __future__ import annotations

import json
import re
from collections import Counter
from datetime import datetime
from pathlib import Path

import _rendered
import pytest
from _doc_numbers import (
    RESULTS,
    ROOT,
    and_list,
    assert_change_fails,
    assert_rendered,
    at_commit,
    load,
    paths,
)

from bench.grid_schedule import grid_order, grid_seconds, makespan
from doors.data.store import GenerateConfig
from learning.adapt.config import AdaptConfig
from learning.config import DEFAULT_FINETUNE_EPOCHS, ModelConfig
from learning.registry import info

DOC = RESULTS / "README.md"
OLD = "c962afa"
"""The commit that holds the record before this one and the sets that left the folder."""
FRACTIONS = (0.1, 0.25, 0.5)

FACTS = (
    "issue 41)",  # the issue the varied look answers
    "issue 31's filer",  # the issue that reported the other machine's runs
    "x = 0 regrets",  # the curves' first point: no context yet
)
"""Phrases whose numbers are the text's own (the issues' numbers, the curves' first point)."""


def old(path: str) -> str:
    """A file as commit c962afa holds it."""
    return at_commit(OLD, path)


def old_json(path: str) -> dict:
    return json.loads(old(f"docs/results/{path}"))


def percent(fraction: float) -> str:
    return f"{100 * fraction:g}"


def exponent(value: float, digits: int) -> str:
    """``2.0e-7``: as the README writes a small relative deviation."""
    mantissa, power = f"{value:.{digits}e}".split("e")
    return f"{mantissa}e{int(power)}"


def configs() -> dict[str, dict]:
    return {Path(p).parent.name: load(p) for p in paths("runs/*/config.json")}


def machine_phrases() -> list[str]:
    """What ran, where and how long (the environment, reproduce_times.log, c962afa's time)."""
    summaries = [load(p) for p in paths("runs/*_m*/summary.json")]
    stated = ("usable_cpus", "cpu", "python", "torch", "numpy", "numpy_blas")
    (machine,) = {tuple(s["environment"][k] for k in stated) for s in summaries}
    cpus, cpu, python, torch, numpy, blas = machine
    assert {s["device"] for s in summaries} == {"cpu"}  # no GPU
    assert {s["threads"] for s in summaries} == {1}  # one-thread runs
    flags = {f for s in summaries for f in s["environment"]["cpu_flags"]}
    assert {"avx512f", "avx512_bf16", "avx512_vnni"} <= flags
    library, version = blas.split()
    log = (RESULTS / "reproduce_times.log").read_text()
    steps = re.findall(r"^(\S+) (\S+) (\d+) s status 0: ", log, re.M)
    total = sum(int(s) for _, _, s in steps)
    rows = []
    for start, end, seconds in steps:
        times = [
            datetime.strptime(t, "%Y-%m-%dT%H:%M:%SZ").strftime("%H:%M:%S") for t in (start, end)
        ]
        minutes, rest = divmod(int(seconds), 60)
        wall = f"{minutes} min {rest} s" if minutes else f"{rest} s"
        rows.append(f"| {times[0]} | {times[1]} | ")
        rows.append(f"| {wall} ")
    before = re.search(r"\| all three \| (\d+) h (\d+) min", old("docs/results/README.md"))
    assert before is not None
    old_epochs = {
        old_json(f"runs/ssnp_k{k:g}_s0_m10/config.json")["epochs"] for k in FRACTIONS
    }  # fmt: skip
    (old_ssnp,) = old_epochs
    new_epochs = [configs()[f"ssnp_k{k:g}_s0_m10"]["epochs"] for k in FRACTIONS]
    return [
        f'On the {cpus}-core CPU of this session\'s machine ({cpus} vCPUs "{cpu}" with AVX-512,'
        f" AVX-512 BF16 and VNNI; no GPU; Python {python}, torch {torch} with its AVX512 kernels,"
        f" numpy {numpy} with {library} {'.'.join(version.split('.')[:3])}:",
        *rows,
        "| | | all three | {} min {} s |".format(*divmod(total, 60)),
        f"took {before.group(1)} h {before.group(2)} min for the same",
        f"({' / '.join(map(str, new_epochs))} epochs at"
        f" {' / '.join(map(percent, FRACTIONS))} % instead of {old_ssnp})",
        f"the {GenerateConfig().resolution} → {ModelConfig().image_size} px downsampling",
        f"keeps {info('ssnp').epochs} fixed epochs",
    ]


def grid_phrases() -> list[str]:
    """The grid, the deployment, the epochs and the replayed schedule."""
    s = load("summary.json")
    main = [r for r in s["runs"] if r["images_per_door"] == s["main_images_per_door"]]
    models = sorted({r["model"] for r in main})
    seeds = sorted({r["seed"] for r in main})
    ablation = [r for r in s["runs"] if r["images_per_door"] != s["main_images_per_door"]]
    (ablation_seed,) = {r["seed"] for r in ablation}
    adapts = [load(p) for p in paths("adapt/*/adapt.json")]
    ((labeled, seed, doors),) = {(a["labeled"], a["seed"], a["n_doors"]) for a in adapts}
    adapt = AdaptConfig()
    ssnp = info("ssnp")
    c = configs()
    ssnp_epochs = [c[f"ssnp_k{k:g}_s0_m10"]["epochs"] for k in FRACTIONS]
    oracle = [c[f"oracle_k{k:g}_s0_m10"]["epochs"] for k in FRACTIONS]
    probe = [c[f"probe_k{k:g}_s0_m10"]["finetune_epochs"] for k in FRACTIONS]
    (cap,) = {info(m).labeled_steps for m in ("oracle", "probe")}
    durations = grid_seconds(RESULTS / "runs")
    replay = makespan([durations[n] for n in grid_order(list(durations))], 2)
    log = (RESULTS / "reproduce_times.log").read_text()
    (experiments,) = re.findall(r" (\d+) s status 0: \S+ -m learning.experiments", log)
    deployments = sum(a["seconds"] for a in adapts)
    return [
        f"- {len(models)} models (ssnp, np, ns and the references oracle, probe) ×"
        f" {' / '.join(map(percent, FRACTIONS))} % labeled × seeds {', '.join(map(str, seeds))},"
        f" at {s['main_images_per_door']} images per door: {len(main)} runs.",
        "The SSNP at {} images per door, every fraction, seed {}".format(
            and_list(sorted({r["images_per_door"] for r in ablation})), ablation_seed
        ),
        f"sets more): {len(ablation)} runs.",
        f"{adapt.candidates} candidates, {adapt.steps} reported steps, {adapt.cap} attempts at"
        f" most) of the SSNP, the NP, the oracle and the probe, {percent(labeled)} % labeled, seed"
        f" {seed}, on all {doors} test doors.",
        f"the steps of {ssnp.budget_epochs} epochs at {percent(ssnp.budget_fraction)} % labeled,"
        f" which are {and_list(ssnp_epochs)} epochs at {and_list(map(percent, FRACTIONS))} %;"
        f" NP {info('np').epochs}, NS {info('ns').epochs} + {DEFAULT_FINETUNE_EPOCHS} finetuning,"
        f" oracle {info('oracle').epochs}, probe {info('probe').epochs} + {DEFAULT_FINETUNE_EPOCHS}"
        " finetuning)",
        f"is capped at {cap} optimiser steps",
        f"leaves their {percent(FRACTIONS[0])} % runs as they were and shortens their"
        f" {percent(FRACTIONS[1])} % and {percent(FRACTIONS[2])} % runs (the oracle"
        f" {and_list(oracle[1:])} epochs instead of {oracle[0]}, the probe's finetuning"
        f" {and_list(probe[1:])} instead of {probe[0]};",
        f"gives {replay / 60:.0f} min for the grid on 2 cores as it now runs",
        f"against the {int(experiments) / 60:.0f} min the experiments step took",
        f"the\n{deployments:.0f} s of deployments after the grid",
    ]


def reproduces_phrases() -> list[str]:
    """What reproduces: the bit-for-bit runs, the seed spread and the pinned trajectories."""
    ssnp_old = old_json("runs/ssnp_k0.1_s0_m10/summary.json")
    np_runs = paths("runs/np_*/summary.json")
    np_now = load("runs/np_k0.1_s0_m10/summary.json")["best_val_rmse"]
    assert np_now == old_json("runs/np_k0.1_s0_m10/summary.json")["best_val_rmse"]
    final = old_json("final_defaults/runs/ssnp_k0.1_s0_m10/metrics.json")["regret"][0]
    seeds = [old_json(f"runs/ssnp_k0.1_s{s}_m10/metrics.json")["regret"][0] for s in range(3)]
    epochs = old_json("runs/ssnp_k0.1_s0_m10/config.json")["epochs"]
    tolerance = json.loads((ROOT / "tests/learning/trajectory_tolerance.json").read_text())
    benign, meaningful = tolerance["benign"], tolerance["meaningful"]
    models = [m for m in benign if m != "frontend"]

    def least(change: str) -> float:
        return min(
            v for m in models for k, v in meaningful[m].items() if k.startswith(change) and v
        )

    def size(change: str, model: str = "ssnp") -> str:
        """``0.1 %``: the size of a measured change, as trajectory_tolerance.json names it."""
        (key,) = [k for k in meaningful[model] if k.startswith(f"{change} ")]
        return key.removeprefix(f"{change} ")

    source = (ROOT / "tests/learning/test_trajectories.py").read_text()
    rtol = re.search(r"^DEFAULT_RTOL = (\S+)$", source, re.M)
    front_rtol = re.search(r"^RTOL = \{FRONTEND: (\S+)\}$", source, re.M)
    model_epochs = re.search(
        r"epochs=(\d+),", (ROOT / "tests/learning/trajectories.py").read_text()
    )
    assert rtol and front_rtol and model_epochs
    front = _rendered.frontend_config(Path("store"), Path("out"))
    front_moves = meaningful["frontend"]
    return [
        f"the seed-0 SSNP run at {percent(ssnp_old['labeled'])} % of the",
        f"best validation RMSE to the last digit, {ssnp_old['best_val_rmse']!r};",
        f"its {len(np_runs)} runs here have the best validation RMSE",
        f"(e.g. {np_now!r}",
        f"(SSNP, {percent(ssnp_old['labeled'])} %, seed {ssnp_old['seed']}, {epochs} epochs) gave",
        f"of {final:.3f} (",
        f"{seeds[0]:.3f} (the",
        "three seeds ({}).".format(", ".join(f"{v:.3f}" for v in seeds)),
        f"first losses ({model_epochs.group(1)} epochs on the test stores",
        f"to a relative {rtol.group(1)}, and the geometry front-end's first"
        f" {front.keypoint_epochs + front.head_epochs} epochs to {front_rtol.group(1)}.",
        f"by at most {exponent(max(benign[m] for m in models), 1)} and the front-end's by"
        f" {exponent(benign['frontend'], 1)}; a {size('lr')} change of the learning rate moves"
        f" the models' by {exponent(least('lr '), 1)} or more, a {size('kl_anneal_fraction')}"
        f" change of a KL weight's"
        f" schedule or free bits by {exponent(min(least('kl_'), least('free')), 1)}"
        f" or more where the model has the term, another random stream by"
        f" {exponent(least('random'), 1)} or more.",
        f"tolerance lets through a {size('visibility_weight', 'frontend')} change of its visibility"
        f" weight or of its final learning rate"
        f" ({exponent(front_moves['visibility_weight 1 %'], 1)},"
        f" {exponent(front_moves['min_lr_fraction 1 %'], 1)})",
    ]


def sets_phrases() -> list[str]:
    """The tables of the other result sets, here and at c962afa."""
    five = load("seeds_5/summary.json")
    main = {r["seed"] for r in five["runs"] if r["images_per_door"] == five["main_images_per_door"]}
    ablation = [r for r in five["runs"] if r["images_per_door"] != five["main_images_per_door"]]
    (one,) = {r["images_per_door"] for r in ablation}
    ablation_seeds = {r["seed"] for r in ablation}
    added = len(paths("seeds_5/runs/*/summary.json"))
    record = {c["number"]: c["verdict"] for c in load("summary.json")["claims"]}
    claims = {c["number"]: c for c in five["claims"]}
    opened = [n for n, v in record.items() if v.startswith("not resolved")]
    assert not any(claims[n]["verdict"].startswith("not resolved") for n in opened)
    fails = re.findall(r"(\d+) %: [^;]*\(fails\)", claims[opened[0]]["measured"])
    (few,) = [n for n, c in claims.items() if f"m = {one}" in c["measured"]]
    (over,) = set(re.findall(r"over (\d+) seeds", claims[few]["measured"]))
    deployment = paths("deployment/ssnp_k0.1_s*_m10/adapt.json")
    (candidates,) = {
        load(p)["n_candidates"] for p in paths("deployment/candidates_1000/*/adapt.json")
    }  # fmt: skip
    (then,) = {load(p)["epochs"] for p in paths("deployment/runs/ssnp*/config.json")}
    images = load("renderers_varied/renderers.json")["images"]
    corruptions = Counter(k.split()[0] for k in images if " " in k)
    (severities,) = set(corruptions.values())
    mech = load("mechanisms/mechanisms.json")
    mech_runs = load("mechanisms/runs/ssnp_k0.1_s0_m10/summary.json")
    n_test = load("mechanisms/runs/ssnp_k0.1_s0_m10/metrics.json")["n_test_doors"]
    (mech_seeds,) = {len(row["seeds"]) for row in mech["models"].values()}
    eight = Counter(load(p)["epochs"] for p in paths("ssnp_8_epochs/runs/*/config.json"))
    tens = [load(p) for p in paths("ssnp_8_epochs/runs_10_epochs/*/config.json")]
    ((ten_at, ten_epochs),) = {(c["labeled"], c["epochs"]) for c in tens}
    old_runs = [f"runs/ssnp_k{k:g}_s{s}_m10/config.json" for k in FRACTIONS for s in range(3)]
    (old_ssnp,) = {old_json(run)["epochs"] for run in old_runs}
    before = re.search(r"\| all three \| (\d+) h (\d+) min", old("docs/results/README.md"))
    assert before is not None
    final = {r["seed"] for r in old_json("final_defaults/summary.json")["runs"]}
    off = re.search(
        r"at (\d+) % labeled, (\d+) seeds", old("docs/results/subset_decoding_off/README.md")
    )
    assert off is not None
    on = old_json("subset_decoding_on/summary.json")["runs"]
    on_seeds = {k: {r["seed"] for r in on if r["labeled"] == k} for k in FRACTIONS}
    paper = old_json("paper_form/summary.json")["runs"]
    reduced = {r["seed"] for r in old_json("reduced_0.3x/summary.json")["runs"]}
    return [
        f"at {len(main)} seeds and the {one}-image ablation at {len(ablation_seeds)}, right after",
        f"({added} runs added to the record's): claims {and_list(opened)} resolved ({opened[0]}"
        f" {claims[opened[0]]['verdict']} at {and_list(fails)} %, {opened[1]}"
        f" {claims[opened[1]]['verdict']}), {few} {claims[few]['verdict']} over {over} seeds",
        f"for {len(deployment)} SSNP seeds",
        f"and {candidates} candidates per step; the SSNP at the {then} epochs of that date",
        f"{len(corruptions)} corruptions at {severities} severities",
        f"({mech_runs['n_train_doors'] + mech_runs['n_val_doors']} + {n_test}, half each) at"
        f" {percent(mech['fraction'])} % labeled, {mech_seeds} seeds",
        f"the SSNP at {min(eight)} (and, at {percent(ten_at)} %, {ten_epochs}) epochs",
        f"the SSNP at {old_ssnp} epochs at every fraction",
        f"per run; {before.group(1)} h {before.group(2)} min |",
        f"every fraction, {len(final)} seeds, at the defaults of that date",
        f"at {off.group(1)} %, {off.group(2)} seeds, subset decoding off",
        f"{percent(FRACTIONS[0])} % with {len(on_seeds[0.1])} seeds, {percent(FRACTIONS[1])} and"
        f" {percent(FRACTIONS[2])} % with seed {and_list(on_seeds[0.25] | on_seeds[0.5])}",
        f"NP and NS, {len(paper)} runs",
        f"at 0.3× the epochs, seed {and_list(sorted(reduced))}",
    ]


def phrases() -> list[str]:
    return [
        *machine_phrases(),
        *grid_phrases(),
        *reproduces_phrases(),
        *sets_phrases(),
        *FACTS,
    ]


def test_every_number_of_the_results_readme_is_rendered_from_its_file():
    assert_rendered(DOC.read_text(), phrases())


MUTATIONS = [
    ("| 63 min 59 s |", "| 63 min 58 s |"),  # the log
    ("gives 60 min for the grid", "gives 61 min for the grid"),  # the replay
    ("0.016418459564497567", "0.016418459564497568"),  # c962afa's run
    ("(0.336, 0.314, 0.319)", "(0.336, 0.315, 0.319)"),  # c962afa's seeds
    ("100 candidates, 10 reported steps", "200 candidates, 10 reported steps"),  # a setting
    ("capped at 7000 optimiser steps", "capped at 8000 optimiser steps"),  # a setting
    ("by at most 2.0e-7", "by at most 3.0e-7"),  # the trajectories' tolerance
    ("## The grid", "## The grid 2"),  # a number no phrase holds
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_the_results_readme_fails(before, after):
    assert_change_fails(DOC.read_text(), before, after, phrases())
