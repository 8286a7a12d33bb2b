"""Every number docs/benchmarks.md states is rendered here from the file or the code it comes
from, or lies in a sentence that says it is exploratory and names its command: a changed digit
anywhere in the document's prose fails.

The harness's section, between ``<!-- bench:begin -->`` and ``<!-- bench:end -->``, is what
``python -m bench`` writes from docs/benchmarks.json (bench._report): it is what bench._report
redraws from the committed record, and every number of that part's prose lies in the redrawn
text.

The hand-written sections are read off the prose (tests/_doc_numbers.py's rules), each table
row and heading ending a sentence (:func:`bounded`), but for the tables whose every figure is
exploratory: their caption, the sentence before them, says so, names the command and runs on to
the table's last row. Each number must lie inside a phrase of
:func:`phrases`, rendered from a committed file (docs/results/speed/: profile.json,
profile_before.json, jobs.txt, projection*.json; docs/results/summary.json, its runs and
reproduce_times.log; docs/benchmarks.json; earlier records as commits c962afa, 3034a67, 1190c35
and b93a158 hold them), from the code's defaults (an SSNP step's FLOPs as
``torch.utils.flop_counter.FlopCounterMode`` counts them: :func:`flops`) or from :data:`FACTS`;
or inside an exploratory sentence that names its command.

Sections checked (by their headings): all of them, the introduction, reward labelling, dataset
generation, the varied look, sliders, the SSNP's training step, store digests, issue 11's SSNP,
grid runs in parallel, engines, where a training step's time goes and ``make reproduce``
measured whole. Not yet checked (:data:`NOT_YET`): none.
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import math
import re
from collections.abc import Callable
from functools import cache
from statistics import mean

import pytest
import torch
from _doc_numbers import (
    RESULTS,
    ROOT,
    assert_change_fails,
    assert_rendered,
    at_commit,
    bounded,
    load,
    paths,
    sibling,
    unchecked,
)
from torch.utils.flop_counter import FlopCounterMode

from bench._report import BEGIN, generated_markdown, replace_generated
from bench.bench_generate import bench_digest
from doors.data.looks import LIT_SHARE
from doors.data.store import GenerateConfig
from learning import experiments as ex
from learning.config import TrainConfig
from learning.data import Batch, Featurizer, epoch_doors
from learning.evaluate import DEFAULT_MAX_CONTEXT
from learning.models import build_model
from learning.modules import prepare_images
from learning.registry import info
from learning.report.results import Grid, load_results
from learning.training.budget import door_splits, resolved, steps_per_epoch
from planning.rollout import CHUNK

DOC = ROOT / "docs" / "benchmarks.md"
RECORD = ROOT / "docs" / "benchmarks.json"
END = "<!-- bench:end -->"


committed = sibling("learning", "test_committed_results")
results_md = sibling("docs", "test_results_md_numbers")
percent, train_time = committed.percent, committed.train_time


# --- The harness's section ---------------------------------------------------------------------


def generated(text: str) -> str:
    """The part of ``text`` that ``python -m bench`` writes, its markers included."""
    start, stop = text.index(BEGIN), text.index(END) + len(END)
    return text[start:stop]


def harness_phrases() -> list[str]:
    """The harness's section, redrawn from docs/benchmarks.json."""
    redrawn = replace_generated(DOC.read_text(), generated_markdown(json.loads(RECORD.read_text())))
    return [generated(redrawn)]


def test_the_harness_section_is_what_bench_redraws_from_the_record():
    text = DOC.read_text()
    record = json.loads(RECORD.read_text())
    assert replace_generated(text, generated_markdown(record)) == text


def test_every_number_of_the_harness_section_is_rendered_from_its_file():
    assert_rendered(generated(DOC.read_text()), harness_phrases())


def harness_mutations() -> list[tuple[str, str]]:
    """A figure, the machine line and a number no phrase holds, each changed in the section."""
    section = generated(DOC.read_text())
    rows = [line for line in section.splitlines() if line.startswith("| ") and "---" not in line]
    figure = next(row for row in rows if any(ch.isdigit() for ch in row.split("|", 2)[2]))
    cell = next(c.strip() for c in figure.split("|")[2:] if any(ch.isdigit() for ch in c))
    changed = cell.replace(cell[0], "9" if cell[0] != "9" else "8", 1)
    return [
        (figure, figure.replace(f"| {cell} |", f"| {changed} |", 1)),  # a figure
        ("2 CPUs (2 usable)", "2 CPUs (4 usable)"),  # the machine line
        ("## Measured by the harness", "## Measured by the harness 3"),  # no phrase holds it
    ]


@pytest.mark.parametrize(("before", "after"), harness_mutations())
def test_a_changed_number_of_the_harness_section_fails(before, after):
    section = generated(DOC.read_text())
    assert before in section and before != after
    assert unchecked(section.replace(before, after, 1), harness_phrases()) != ([], [])


# --- The hand-written sections -----------------------------------------------------------------

FACTS = (
    "must take at most 3 minutes wall-clock on this 2-core machine",  # the store's target
    "(issue 41, 2026-12-24)",  # the issues the sections answer, and their targets
    "takes at most 1.5× the fixed one's time",
    "(issue 37, 2026-12-25)",
    "`doors.generate` of 2000 items with `--mechanisms door slider` takes at most 1.2× the time",
    "vectorised at 0.6× the door's rate per core",
    "(target 1.2×)",
    # the reward labelling's target, and the definition of bench.bench_rewards' normalised rate
    "the target is at least 20,000 action evaluations per second on one core for 200-step",
    '"At 200 steps" normalises the rate by the mean trajectory length (rate x mean steps / 200)',
    "(issue 29, 2026-12-21)",  # the issues the sections answer
    "(issues 29 and 31, 2026-12-24)",
    "its deployments (issue 42)",
    "the SSNP of issue 11 (",
    "`--engine ray`, issue 12)",
    "the target of ≤ 75 minutes for",  # the targets of issues 29 and 31
    "(target ≤ 75 min;",
    "the 75-minute target is met",
    "The 3-minute target is not met",  # make demo's target (issue 29)
    "**Claim 6 in the same call:**",  # the paper's claim, by its number
    "**Claim 6 at these defaults**",
)
"""Phrases whose numbers are the text's own (the issues' targets, the claim's number)."""

NOT_YET: tuple[str, ...] = ()
"""The headings (their start) of the hand-written sections whose numbers are not checked yet."""

PROFILE_ROWS = (
    ("data loading (store read, decode, collate)", "load"),
    ("uint8 → float and 64 → 32 px (`prepare_images`)", "prepare"),
    ("image encoder, forward + backward", "encoder"),
    ("image decoder, forward + backward", "decoder"),
    ("reward loss (action model on the labeled doors)", "reward loss"),
    ("clipping + Adam", "optimiser"),
    ("the {steps} action-model steps", "action steps"),
    ("rest (latents, likelihood, KLs, Python)", "rest"),
    ("validation and epoch-start encoding, per step", "per epoch"),
)
"""The profile table's rows: the label and profile.json's part."""


def jobs() -> dict[str, float]:
    """docs/results/speed/jobs.txt: ``name: value`` a line."""
    text = (RESULTS / "speed" / "jobs.txt").read_text()
    return {k: float(v) for k, v in re.findall(r"(?m)^\s*(\w+): (\S+)$", text)}


def budget() -> dict[float, int]:
    """The SSNP's epochs at each of the paper's fractions under its default step budget, on the
    default store."""
    n = GenerateConfig().n
    epochs = {}
    for k in ex.PAPER.fractions:
        cfg = dataclasses.replace(TrainConfig(), labeled=k)
        epochs[k] = resolved(cfg, door_splits(cfg, n), n).epochs
    return epochs


def slashed(values) -> str:
    """``8 / 10 / 12``."""
    return " / ".join(f"{v:g}" for v in values)


def machine_quotes() -> list[str]:
    """The machine of the profiling session (issue 29): as the runs it trained at 8 epochs
    record it (docs/results/ssnp_8_epochs/), and its load (profile.json)."""
    environments = {
        json.dumps(e, sort_keys=True)
        for e in (load(q).get("environment") for q in paths("ssnp_8_epochs/runs*/*/summary.json"))
        if e is not None
    }
    (env,) = [json.loads(e) for e in environments]
    assert {"avx2", "fma"} <= set(env["cpu_flags"]) and "avx512f" not in env["cpu_flags"]
    average = load("speed/profile.json")["load_average"]
    return [
        f'Measured on this session\'s machine: {env["usable_cpus"]} vCPUs "{env["cpu"]}" with'
        f" {env['torch_cpu_capability']} and FMA but no AVX-512 or AMX",
        f"torch {env['torch']} with the oneDNN and MKL of its wheel",
        f"idle but for the measurement (load average about {average:.1f})",
    ]


def profile_quotes() -> list[str]:
    """**The profile**: docs/results/speed/profile.json (and profile_before.json)."""
    cfg, store = TrainConfig(), GenerateConfig()
    results = {(r["model"], r["threads"]): r for r in load("speed/profile.json")["results"]}
    (images,) = {r["images_per_step"] for r in results.values()}
    assert images == cfg.batch_size * store.images
    columns = [("ssnp", 1), ("ns", 1), ("ssnp", 2), ("ns", 2)]
    small = cfg.model_config.image_size

    def cell(model: str, threads: int, part: str) -> str:
        ms = results[model, threads]["ms"]
        if not ms[part]:
            return "–"
        return f"{ms[part]:.1f} ({100 * ms[part] / ms['total']:.0f} %)"

    rows = []
    for label, part in PROFILE_ROWS:
        label = label.format(steps=cfg.action_steps)
        rows.append(f"| {label} | " + " | ".join(cell(m, t, part) for m, t in columns) + " |")
    total = " | ".join(
        f"**{results[c]['ms']['total']:.1f} ms, {results[c]['images_per_second']:,.0f} images/s**"
        for c in columns
    )
    before = load("speed/profile_before.json")["results"][0]
    assert (before["model"], before["threads"]) == ("ssnp", 1)
    b = before["ms"]
    ssnp = results["ssnp", 1]["ms"]
    return [
        f"{cfg.batch_size} doors × {store.images} images of {store.resolution} px, at the defaults",
        "| part | SSNP, 1 thread | NS pretraining, 1 thread | SSNP, 2 threads | NS pretraining,"
        " 2 threads |",
        *rows,
        f"| **one step in all** | {total} |",
        f"the {store.resolution} → {small} px step took {b['prepare']:.1f} ms"
        f" ({100 * b['prepare'] / b['total']:.0f} %)",
        f"of ones gives the same bits (sums of integers are exact in any order;"
        f" tests/learning/test_models.py) in {ssnp['prepare']:.1f} ms",
    ]


MATRIX_PRODUCTS = {torch.ops.aten.mm, torch.ops.aten.addmm, torch.ops.aten.bmm}
"""The operators FlopCounterMode counts that are matrix products."""


def counted(run: Callable[[], object]) -> tuple[int, dict]:
    """FlopCounterMode's FLOPs of ``run()``: in all, and by operator."""
    with FlopCounterMode(display=False) as counter:
        run()
    return counter.get_total_flops(), counter.get_flop_counts()["Global"]


def _backward(output: torch.Tensor) -> None:
    output.backward(torch.ones_like(output))


@cache
def flops() -> dict[str, float]:
    """The FLOPs (FlopCounterMode's) of the default SSNP on bench.bench_training's batch (the
    defaults': TrainConfig's doors, the store's images, actions and resolution, its preset's
    action features, one door in 1 / labeled labeled): one ``model.loss(batch).backward()`` in
    all and by kind, the image encoder's and decoder's forward and backward as
    bench.profile_training times them, and one of the action model's own steps (a batch of
    labeled doors with their contexts, as learning.training.loop.context_batches gives it)."""
    cfg, store = TrainConfig(), GenerateConfig()
    doors, m, n, r = cfg.batch_size, store.images, store.actions, store.resolution
    dim = Featurizer(store.preset).dim
    torch.manual_seed(0)
    model = build_model("ssnp", cfg.model_config, feature_dim=dim)
    generator = torch.Generator().manual_seed(0)
    labeled = torch.arange(doors) % round(1 / cfg.labeled) == 0
    batch = Batch(
        features=torch.rand(doors, n, dim) * 2 - 1,
        rewards=torch.where(labeled[:, None], torch.rand(doors, n) * 0.1, torch.nan),
        labeled=labeled,
        images=torch.randint(0, 256, (doors, m, r, r, 3), dtype=torch.uint8),
    )
    step, by_op = counted(lambda: model.loss(batch, 1.0, generator)[0].backward())
    conv, conv_back = torch.ops.aten.convolution, torch.ops.aten.convolution_backward
    assert set(by_op) <= {conv, conv_back, *MATRIX_PRODUCTS}
    stat = model.statistician
    x = prepare_images(batch.images, stat.image_size).flatten(0, 1)
    latent = torch.randn(x.shape[0], stat.decoder.net[0].in_features, requires_grad=True)
    actions = Batch(
        features=torch.rand(doors, n, dim) * 2 - 1,
        rewards=torch.rand(doors, n) * 0.1,
        labeled=torch.ones(doors, dtype=torch.bool),
        context=torch.randn(doors, cfg.model_config.c_dim),
    )
    return {
        "step": step,
        "forward": by_op[conv],
        "backward": by_op[conv_back],
        "products": sum(by_op.get(op, 0) for op in MATRIX_PRODUCTS),
        "encoder": counted(lambda: _backward(stat.encoder(x)))[0],
        "decoder": counted(lambda: _backward(stat.decoder(latent)))[0],
        "action step": counted(lambda: model.action_loss(actions, 1.0, generator)[0].backward())[0],
    }


def sgemm_peak(text: str) -> float:
    """The single-thread SGEMM peak [GFLOPS] as the document's exploratory sentence gives it:
    the rates after it are quoted as its shares."""
    (peak,) = re.findall(r"single-thread SGEMM peak is ([\d.]+) GFLOPS", " ".join(text.split()))
    return float(peak)


def arithmetic_quotes() -> list[str]:
    """**How close to the CPU's arithmetic**: the FLOPs (:func:`flops`), the profile's times
    (docs/results/speed/profile.json) and the peak its exploratory sentence measures."""
    cfg = TrainConfig()
    f = {part: value / 1e9 for part, value in flops().items()}
    ms = {(r["model"], r["threads"]): r for r in load("speed/profile.json")["results"]}
    ssnp = ms["ssnp", 1]["ms"]
    peak = sgemm_peak(DOC.read_text())
    encoder, decoder = f["encoder"] / ssnp["encoder"] * 1e3, f["decoder"] / ssnp["decoder"] * 1e3
    rate = f["step"] / ssnp["total"] * 1e3
    dim = Featurizer(GenerateConfig().preset).dim
    last = build_model("ssnp", cfg.model_config, feature_dim=dim).statistician.decoder.net[-1]
    assert isinstance(last, torch.nn.ConvTranspose2d)
    (kernel,), (stride,) = set(last.kernel_size), set(last.stride)
    assert stride**2 == 4  # "four" sub-pixel convolutions, of kernel // stride pixels a side
    return [
        f"One SSNP step is {f['step']:.2f} GFLOP",
        f"(`FlopCounterMode`: {f['forward']:.2f} forward and {f['backward']:.2f} backward in"
        f" convolutions, {f['products']:.2f} in matrix products)",
        f"The encoder runs at {f['encoder']:.2f} GFLOP / {ssnp['encoder']:.1f} ms ="
        f" {encoder:.0f} GFLOPS ({100 * encoder / peak:.0f} % of it), the decoder at"
        f" {f['decoder']:.2f} / {ssnp['decoder']:.1f} ms = {decoder:.0f} GFLOPS"
        f" ({100 * decoder / peak:.0f} %)",
        f"Its last transposed convolution ({last.in_channels} → {last.out_channels} channels at"
        f" {cfg.model_config.image_size} px)",
        f"The step as a whole runs at {rate:.0f} GFLOPS, {100 * rate / peak:.0f} % of the peak",
        f"({ssnp['action steps'] / cfg.action_steps:.0f} ms per action step for about"
        f" {round(f['action step'] * 1e3, -1):.0f} MFLOP)",
        f"as four {kernel // stride} × {kernel // stride} sub-pixel convolutions (same FLOPs)",
        # the widths tried, the text's own
        f"padding the last one's {last.out_channels} output channels to 8 or 16: slower",
    ]


def jobs_quotes() -> list[str]:
    """**Jobs and threads**: docs/results/speed/jobs.txt."""
    j = jobs()
    one = sorted([j["step_ms_1t"], j["step_ms_1jobs"]])
    rate = sorted([j["images_per_second_1t"], j["images_per_second_1jobs"]])
    assert j["slowdown_2jobs"] < 1
    return [
        f"| 1 process, 1 thread | {one[0]:.0f}–{one[1]:.0f} | 1 | {rate[0]:,.0f}–{rate[1]:,.0f} |",
        f"| 1 process, 2 threads | {j['step_ms_2t']:.1f} | – | {j['images_per_second_2t']:,.0f} |",
        *(
            f"| {n} processes, 1 thread each | {j[f'step_ms_{n}jobs']:.1f} |"
            f" {j[f'slowdown_{n}jobs']:.2f}{' (none)' if j[f'slowdown_{n}jobs'] < 1 else ''} |"
            f" {j[f'images_per_second_{n}jobs']:,.0f} |"
            for n in (2, 3)
        ),
        f"give {j['images_per_second_2jobs'] / j['images_per_second_2t']:.2f}× the throughput",
    ]


def projection_quotes() -> list[str]:
    """**The grid's time, projected**: docs/results/speed/projection*.json, the SSNP's step
    budget (learning.training.budget) and the runs at 8 epochs (docs/results/ssnp_8_epochs/)."""
    p = load("speed/projection.json")
    d, e8 = p["defaults"], p["ssnp_8_epochs"]
    sb = load("speed/projection_step_budget.json")
    epochs = budget()
    fractions = ex.PAPER.fractions
    cfg = TrainConfig()
    steps = {}
    for k in fractions:
        at_k = dataclasses.replace(cfg, labeled=k)
        steps[k] = steps_per_epoch(door_splits(at_k, GenerateConfig().n), at_k)
    total = steps[fractions[0]] * epochs[fractions[0]]
    full = info("ssnp").epochs
    old = json.loads(at_commit("c962afa", "docs/results/summary.json"))
    evaluation = mean(r["eval_seconds"] for r in old["runs"])
    deployments = re.search(
        r"its (\d+) s of deployments", at_commit("c962afa", "docs/results/README.md")
    )
    assert deployments is not None
    deploy_min = round(int(deployments.group(1)) / 60)
    eval_min = math.ceil(len(old["runs"]) * round(evaluation, -1) / d["cores"] / 60)  # rounded up
    (eight,) = {load(q)["epochs"] for q in paths("ssnp_8_epochs/runs/*/config.json")}
    grid8 = Grid(load_results(RESULTS / "ssnp_8_epochs" / "runs"))
    bands = {
        c["labeled"]: c for c in load("geo/c962afa_curves.json")["curves"] if c["model"] == "ssnp"
    }
    inside = {}
    for k in fractions:
        regret = grid8.curve("ssnp", k, "regret")
        assert regret is not None
        inside[k] = [
            abs(regret.mean[x] - bands[k]["mean"][x]) <= bands[k]["ci"][x] for x in (0, 10)
        ]
    good = [k for k in fractions if all(inside[k])]
    (bad,) = [k for k in fractions if not all(inside[k])]
    assert inside[bad] == [True, False]
    by_model = d["by_model_seconds"]
    runs, runs8 = d["runs"], e8["runs"]
    ns = sorted([runs["ns_k0.1_s0_m10"], runs8["ns_k0.1_s0_m10"]])
    results = {(r["model"], r["threads"]): r for r in load("speed/profile.json")["results"]}
    ssnp_doors = len(epoch_doors(door_splits(cfg, GenerateConfig().n), cfg.run_labeled_repeat))
    assert math.ceil(ssnp_doors / cfg.batch_size) == results["ssnp", 1]["steps_per_epoch"]
    ns_doors = GenerateConfig().n
    assert math.ceil(ns_doors / cfg.batch_size) == results["ns", 1]["steps_per_epoch"]
    harness = {
        f["name"]: f for f in json.loads(RECORD.read_text())["stages"]["training"]["figures"]
    }
    grid = harness["paper's grid, projected training time on 2 one-thread workers"]
    hours = re.search(r"([\d.]+) h of one-thread steps", grid["note"])
    assert hours is not None
    unshared = harness["the same, every label-free phase trained by every run"]["value"]
    # The two calls' step times of the image phases at the store's images per door, and their
    # projected grids at the defaults: the harness's (docs/benchmarks.json) against projection.json.
    m = GenerateConfig().images
    spread = []
    for model, phase in (("ssnp", "train"), ("ns", "pretrain"), ("probe", "pretrain")):
        timed = d["phases"][f"{model}_m{m}"][phase]
        rate = harness[f"{model} {phase}, {m} images per door: images per second"]["value"]
        spread.append(100 * (timed["images_per_step"] / rate / timed["step_seconds"] - 1))
    grids = 100 * (grid["value"] / d["makespan_minutes"] - 1)
    ratio = harness["shared / unshared"]["value"]
    assert f"{ratio:.2f}" == f"{d['makespan_minutes'] / d['makespan_minutes_unshared']:.2f}"
    assert round(1 - ratio, 1) == 0.2  # "a fifth"
    store = json.loads(RECORD.read_text())["sizes"]["train_doors"]
    # The NS at 50 %: its pretraining (the call's step time, its epochs of the store's batches)
    # plus its finetuning at 50 % (that run's seconds: the pretraining is charged to the 10 % run).
    ns_cfg = dataclasses.replace(cfg, model="ns")
    pretraining = (
        d["phases"]["ns_m10"]["pretrain"]["step_seconds"]
        * ns_cfg.run_epochs
        * (results["ns", 1]["steps_per_epoch"])
    )
    ns_half = pretraining + runs["ns_k0.5_s0_m10"]
    return [
        f"| schedule | one-thread training | on {d['cores']} workers | the same with every"
        " label-free phase repeated |",
        f"(the harness table above, on its own {store}-door store) gives"
        f" {grid['value']:.0f} min ({hours.group(1)} h) at the defaults and {unshared:.0f} without"
        " the shared phases",
        f"the step times of the image phases ({m} images per door) of two calls on this machine"
        f" differ by {min(spread):.0f}–{max(spread):.0f} % and their projected grids by"
        f" {grids:.0f} %",
        f"{runs['ssnp_k0.5_s0_m10']:.0f} s ({full} epochs) against about {round(ns_half, -1):.0f}"
        " s.",
        f"saves a fifth of the {d['cores']}-worker grid",  # 1 − the ratio above: 0.20
        f"training only: evaluation adds about {round(evaluation, -1):.0f} s a run, the"
        f" deployments about {deploy_min} min)",
        f"| the defaults (SSNP {full} epochs) | {d['one_thread_hours']:.2f} h |"
        f" {d['makespan_minutes']:.0f} min | {d['makespan_minutes_unshared']:.0f} min |",
        f"| SSNP {eight} epochs | {e8['one_thread_hours']:.2f} h | {e8['makespan_minutes']:.0f} min"
        f" | {e8['makespan_minutes_unshared']:.0f} min |",
        f"| SSNP step budget {total} ({slashed(epochs.values())} epochs at"
        f" {slashed(100 * k for k in fractions)} %), another call | {sb['one_thread_hours']:.2f} h"
        f" | {sb['makespan_minutes']:.0f} min ({sb['makespan_minutes_defaults']:.0f} at the"
        f" defaults in that call) | {sb['makespan_minutes_unshared']:.0f} min |",
        f"(0.{100 * d['makespan_minutes'] / d['makespan_minutes_unshared']:.0f} in both)",
        f"The replay's order loses little: {d['makespan_minutes']:.0f} minutes against the"
        f" {60 * d['one_thread_hours'] / d['cores']:.0f} of a perfect split of"
        f" {d['one_thread_hours']:.2f} h over two workers",
        f"The SSNP's runs are {100 * by_model['ssnp'] / sum(by_model.values()):.0f} % of the rest"
        f" ({by_model['ssnp']:.0f} of {sum(by_model.values()):.0f} s)",
        f"At {eight} epochs its regret stays within the record's bands at"
        f" {' and '.join(percent(k) for k in good)} but not at x = 10 at {percent(bad)}",
        f"so the defaults keep {full}",
        f"(about {d['makespan_minutes']:.0f} + {eval_min} + {deploy_min} minutes projected at the"
        " defaults)",
        f"one SSNP run at {percent(fractions[0])} costs {runs['ssnp_k0.1_s0_m10']:.0f} s ({full}"
        f" epochs) or {runs8['ssnp_k0.1_s0_m10']:.0f} s ({eight} epochs) against the NS's"
        f" pretraining plus finetuning, {ns[0]:.0f}–{ns[1]:.0f} s; at {percent(fractions[-1])}"
        f" {runs['ssnp_k0.5_s0_m10']:.0f} s ({full} epochs) against",
        f"({results['ssnp', 1]['ms']['total']:.0f} against {results['ns', 1]['ms']['total']:.0f}"
        f" ms, above), and at {percent(fractions[0])} an epoch visits {ssnp_doors} doors (labeled"
        f" ones {cfg.run_labeled_repeat} times) against the NS pretraining's {ns_doors}",
    ]


def demo_quotes() -> list[str]:
    """The demo's sizes, where a sentence quotes them outside an exploratory one."""
    return []


def reproduce_quotes() -> list[str]:
    """## `make reproduce` measured whole: reproduce_times.log, docs/results/summary.json, its
    runs, the projection and the record before (c962afa)."""
    first, seconds = results_md.reproduce_log()
    s = committed.record()
    old = results_md.old_record()
    environments = {
        json.dumps(load(q)["environment"], sort_keys=True) for q in paths("runs/*/summary.json")
    }
    (env,) = [json.loads(e) for e in environments]
    cpus = re.search(r"on (\d+) CPUs", first)
    assert cpus is not None and int(cpus.group(1)) == env["usable_cpus"]
    earlier = re.search(
        r"\| all three \| (\d+ h \d+ min) \d+ s \|", results_md.before("docs/results/README.md")
    )
    assert earlier is not None
    epochs = budget()
    fractions = ex.PAPER.fractions
    sb = load("speed/projection_step_budget.json")
    hours = sum(r["train_seconds"] + r["eval_seconds"] for r in s["runs"]) / 3600
    old_hours = sum(r["train_seconds"] + r["eval_seconds"] for r in old["runs"]) / 3600
    (n_seeds,) = {t["n_seeds"] for t in s["train_time"]}
    full = info("ssnp").epochs
    labels = {
        "ssnp": f"SSNP ({slashed(epochs.values())} epochs)",
        "ns": "NS (shared pretraining + finetuning)",
        "probe": "probe (shared reader + finetuning)",
        "np": "NP",
        "oracle": "oracle",
    }
    rows = []
    for model in ("ssnp", "ns", "probe", "np", "oracle"):
        new = " | ".join(f"{train_time(s, model, k)['train_seconds']:.0f}" for k in fractions)
        was = committed.seconds(old, model)
        tail = f" ({full} epochs each)" if model == "ssnp" else ""
        rows.append(f"| {labels[model]} | {new} | {was}{tail} |")
    np_ratio = [
        train_time(s, "np", k)["train_seconds"] / train_time(old, "np", k)["train_seconds"]
        for k in fractions
    ]
    assert [epochs[k] / full for k in fractions[:2]] == [2 / 3, 5 / 6]  # a third, a sixth fewer
    claim6 = s["claims"][5]
    assert claim6["number"] == 6
    parts = results_md.parts(claim6)
    verdicts = ["not resolved: level", "not resolved", "fails"]
    measured = " and ".join(
        f"{results_md.ci(m, lo, hi, 0, ' s')} at {k} % ({v})"
        for (k, m, lo, hi, _, _), v in zip(parts, verdicts, strict=True)
    )
    measured = measured.replace(" and ", ", ", len(parts) - 2)
    (e_mid, e_high) = (epochs[k] for k in fractions[1:])
    return [
        f'Measured on this session\'s machine: {env["usable_cpus"]} vCPUs "{env["cpu"]}" with',
        f"torch {env['torch']} running its {env['torch_cpu_capability']} kernels",
        f"| `doors.generate --n 8000 --n-test 200` (the store from nothing) | {seconds[1]} s |",
        f"(54 runs, {len(s['adapt'])} deployments, the report) |"
        f" {results_md.minutes(seconds[2])} |".replace("54", str(len(s["runs"]))),
        f"in all (`.venv` built) | **{results_md.minutes(sum(seconds))}** (target ≤ 75 min; the"
        f" record of 2026-12-18: {earlier.group(1)}) |",
        f"the SSNP by its step budget ({slashed(epochs.values())} epochs at"
        f" {slashed(100 * k for k in fractions)} %, adopted in that commit from the projection"
        f" above, {sb['makespan_minutes']:.0f} against {sb['makespan_minutes_defaults']:.0f}"
        " projected minutes",
        f"The grid's {len(s['runs'])} runs took {hours:.2f} h of one-thread training and"
        " evaluation",
        f"against {old_hours:.2f} h in the record of",
        f"(means over {n_seeds} seeds, two one-thread runs",
        f"| model | {' | '.join(percent(k) for k in fractions)} | 2026-12-18 record"
        f" ({slashed(100 * k for k in fractions)} %) |",
        *rows,
        f"trained in {min(np_ratio):.2f}–{max(np_ratio):.2f} of its 2026-12-18 time",
        f"(a third fewer SSNP steps at {percent(fractions[0])}, a sixth fewer at"
        f" {percent(fractions[1])})",
        f"projection at these defaults was {sb['makespan_minutes']:.0f} minutes of training",
        f"training time is {measured}",
        f"at {100 * fractions[1]:g} and {percent(fractions[2])} the SSNP needs {e_mid} and"
        f" {e_high} epochs for its regret",
    ]


def rewards_quotes() -> list[str]:
    """## Planning: reward labelling: how planning.rollout chunks the actions."""
    return [f"before they are chunked ({CHUNK} per chunk)"]


RENDER_ROWS = (
    "pyrender lit shader, colour + depth read-back (pyrender's defaults)",
    "flat shader, colour + depth read-back",
    "flat shader, colour only (`doors.data.render`)",
)
"""The rows of the "Render options" table (dataset generation)."""


def render_table(text: str) -> list[float]:
    """The CPU ms per frame of :data:`RENDER_ROWS`, as the document's exploratory table gives
    them: the prose after it, and the varied look's section, quote their ratios."""
    found = []
    for row in RENDER_ROWS:
        (ms,) = re.findall(rf"(?m)^\| {re.escape(row)} \| ([\d.]+) \|", text)
        found.append(float(ms))
    return found


def generation_quotes() -> list[str]:
    """## Dataset generation: the default store (GenerateConfig) and the render options'
    ratios (their exploratory table)."""
    g = GenerateConfig()
    lit, flat, colour = render_table(DOC.read_text())
    return [
        f"({g.n} + {g.n_test} doors, {g.images} images each at {g.resolution}×{g.resolution},"
        f" {g.actions} actions each, {g.candidates} candidates per test door)",
        f"is {lit / flat:.1f}× faster than the lit shader; skipping the depth read-back saves"
        f" another {100 * (1 - colour / flat):.0f} %",
    ]


def varied_quotes() -> list[str]:
    """## The varied look's cost: doors.data.looks.LIT_SHARE, and the lit shader's cost as the
    "Render options" table gives it."""
    lit, flat, _ = render_table(DOC.read_text())
    return [
        f"{100 * LIT_SHARE:.0f} % of the doors drawn with the lit shader"
        f" ({lit / flat:.1f}× a flat frame",
    ]


def training_step_quotes() -> list[str]:
    """## The SSNP's training step: what bench.bench_training times (the defaults), the
    harness's record of that day (b93a158:docs/benchmarks.json) and the record's reward std."""
    cfg, store = TrainConfig(), GenerateConfig()
    r, small = store.resolution, cfg.model_config.image_size
    old = json.loads(at_commit("b93a158", "docs/benchmarks.json"))["stages"]["training"]
    rates = {f["name"]: f["value"] for f in old["figures"]}
    one, two = (rates[f"SSNP training images per second, {t}"] for t in ("1 thread", "2 threads"))
    return [
        f"({cfg.batch_size} doors × {store.images} uint8 images of {r}×{r}, area-downsampled to"
        f" {small}×{small} **inside the model**, {percent(cfg.labeled)} of the doors labeled);"
        f" `predict` for one new door ({store.images} images, {DEFAULT_MAX_CONTEXT} context"
        f" pairs, {store.candidates} candidate actions,",
        f"taken at a load average of about {round(old['load'][1])}, shows {two:,.0f} images/s with"
        f" 2 threads against {one:,.0f} with one",
        f"(rewards' std {committed.record()['reward_std']:.3f} m)",
    ]


def digest_quotes() -> list[str]:
    """## Store digests: what ``bench_digest`` times (its defaults, the store's)."""
    store = GenerateConfig()
    repeats = inspect.signature(bench_digest).parameters["repeats"].default
    return [
        f"first {store.block_size}-door training block of the default configuration,"
        f" {store.resolution} px",
        f"median of {repeats}, one process",
    ]


def issue11_quotes() -> list[str]:
    """## The SSNP of issue 11: the reproduction of that day (3034a67:docs/results/summary.json)
    and the one before (1190c35)."""
    s = json.loads(at_commit("3034a67", "docs/results/summary.json"))
    was = json.loads(at_commit("1190c35", "docs/results/summary.json"))
    k = ex.PAPER.fractions[0]
    runs = [r["train_seconds"] for r in results_md.runs_of(s, "ssnp", k)]
    ssnp = train_time(s, "ssnp", k)
    (n_seeds,) = {t["n_seeds"] for t in s["train_time"] if t["labeled"] == k}
    assert len(runs) == n_seeds and ssnp["n_seeds"] == n_seeds
    others = ", ".join(
        f"{name} {train_time(s, model, k)['train_seconds']:.0f} s"
        for model, name in (("np", "NP"), ("ns", "NS"), ("oracle", "oracle"), ("probe", "probe"))
    )
    before = train_time(was, "ssnp", k)["train_seconds"]
    more = 100 * (ssnp["train_seconds"] / before - 1)
    return [
        f"beside another run), {n_seeds} seeds | {min(runs):.0f}–{max(runs):.0f} s"
        f" (`train_seconds`, mean {ssnp['train_seconds']:.0f};",
        f"| the other {percent(k)} grid runs, one thread beside another, mean of {n_seeds} seeds |"
        f" {others} | |",
        f"the previous reproduction ({before:.0f} s as a grid run,",
        f"a run costs about {round(more, -1):.0f} % more",
    ]


def parallel_quotes() -> list[str]:
    """## Grid runs in parallel: the machine's cores (the project's 2-vCPU machine, as
    reproduce_times.log records it) and the reproduction of that day (1190c35)."""
    first, _ = results_md.reproduce_log()
    cpus = re.search(r"on (\d+) CPUs", first)
    assert cpus is not None
    was = json.loads(at_commit("1190c35", "docs/results/summary.json"))
    k = ex.PAPER.fractions[0]
    runs = [r["train_seconds"] for r in results_md.runs_of(was, "ssnp", k)]
    return [
        f"one two-thread run at a time on the {cpus.group(1)}-core machine",
        f"the committed reproduction's {percent(k)} SSNP runs took {min(runs):.0f}–{max(runs):.0f}"
        " s each",
    ]


@cache
def phrases() -> tuple[str, ...]:
    """Every number-bearing phrase of the hand-written sections checked, rendered from its file."""
    return (
        *machine_quotes(),
        *profile_quotes(),
        *arithmetic_quotes(),
        *jobs_quotes(),
        *projection_quotes(),
        *demo_quotes(),
        *rewards_quotes(),
        *training_step_quotes(),
        *generation_quotes(),
        *varied_quotes(),
        *digest_quotes(),
        *issue11_quotes(),
        *parallel_quotes(),
        *reproduce_quotes(),
        *FACTS,
    )


def checked(text: str) -> str:
    """The hand-written sections of the document but those of :data:`NOT_YET`, each table row and
    heading ending a sentence but the rows of a table an exploratory caption holds
    (:func:`bounded`)."""
    start, stop = text.index(BEGIN), text.index(END) + len(END)
    sections = re.split(r"(?m)^(?=## )", text[:start] + text[stop:])
    left = [s for s in sections if not s.startswith(NOT_YET)]
    assert len(sections) - len(left) == len(NOT_YET)
    return bounded("".join(left))


def test_every_number_of_benchmarks_md_is_rendered_from_its_file():
    assert_rendered(checked(DOC.read_text()), phrases())


MUTATIONS = [
    ("| 45.7 (29 %) |", "| 45.7 (28 %) |"),  # profile.json
    ("| 140.6 | 0.96 (none) |", "| 140.6 | 0.97 (none) |"),  # jobs.txt
    ("| 3.24 h | 99 min | 123 min |", "| 3.24 h | 98 min | 123 min |"),  # projection.json
    ("| 237 | 337 | 346 |", "| 238 | 337 | 346 |"),  # summary.json's train_time
    ("**64 min 45 s**", "**64 min 44 s**"),  # reproduce_times.log
    ("+78 s [+39, +116]", "+78 s [+38, +116]"),  # summary.json's claim 6
    ("an epoch visits 10800 doors", "an epoch visits 9800 doors"),  # a setting (the budget)
    ("ones 5 times) against", "ones 4 times) against"),  # a setting (labeled_repeat)
    ("probe 166 s |", "probe 170 s |"),  # 3034a67:docs/results/summary.json
    ("took 488–504 s each", "took 488–495 s each"),  # 1190c35:docs/results/summary.json
    ("a fifth of the 2-worker grid", "a fifth of the 3-worker grid"),  # projection.json's cores
    ("median of 3, one process", "median of 5, one process"),  # a setting (bench_digest)
    ("machine, exploratory\n(`.venv/bin/python -c", "machine\n(`.venv/bin/python -c"),  # a caption
    ("(256 per chunk)", "(128 per chunk)"),  # a setting (planning.rollout.CHUNK)
    ("(8000 + 200 doors, 10 images", "(8000 + 200 doors, 12 images"),  # GenerateConfig
    ("lights), 15 % of the doors", "lights), 20 % of the doors"),  # doors.data.looks.LIT_SHARE
    ("is 2.3× faster than the lit", "is 2.4× faster than the lit"),  # the render table's ratio
    ("shows 278 images/s with", "shows 287 images/s with"),  # b93a158:docs/benchmarks.json
    # a caption that no longer says exploratory: its table's figures are loose
    ("UTC, the figures\nexploratory (`python", "UTC, the figures\n(`python"),
    ("**The profile**", "**The profile 2**"),  # a number no phrase holds
    ("step is 5.25 GFLOP", "step is 5.26 GFLOP"),  # FlopCounterMode's count (flops)
    ("for about 120 MFLOP", "for about 60 MFLOP"),  # an action step's count (flops)
    ("GFLOPS (70 % of it)", "GFLOPS (71 % of it)"),  # a share of the exploratory peak
    ("(16 → 3 channels at 32 px)", "(16 → 4 channels at 32 px)"),  # the decoder's last layer
    ("four 2 × 2 sub-pixel", "four 3 × 3 sub-pixel"),  # its kernel and stride
    ("differ by 14–22 %", "differ by 15–20 %"),  # benchmarks.json against projection.json
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_benchmarks_md_fails(before, after):
    assert_change_fails(DOC.read_text(), before, after, phrases(), checked)
