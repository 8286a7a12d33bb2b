"""Every number docs/results/engines/README.md states is rendered here from the file or the code it
comes from: a changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

The engines' rows are their folders' ``adapt.json``; the analytic executor's are
docs/results/geo/adapt/'s, but those of the paper's SSNP and the NP, which the document takes from
c962afa:docs/results/adapt/ (read with ``at_commit``).
"""

from __future__ import annotations

import json
import math
from statistics import median

import numpy as np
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

from doors.data.store import GenerateConfig
from learning.adapt.config import DEFAULTS
from learning.adapt.optima import EXECUTED, SCREENED

README = RESULTS / "engines" / "README.md"
FACTS = (
    "(2026-12-21, issue 30)",  # the issue the set answers
    "| regret at try 1 |",  # the column's definition: the first try's regret (regret[0])
    # tests/learning/test_engine_optima_swept_by_worker_processes_are_the_same holds this
    "(on 3 doors, the optima swept by 2 processes equal the in-process ones to the bit",
)
"""Phrases whose numbers are the text's own or a behaviour another test holds."""
MACHINE = "ssnp-geo_randomised_k0.1_s0_m10/run/summary.json"
"""The one file of the set that records the machine (adapt.json writes no environment): the
randomised run's, trained in the same session as the deployments."""
OLD = "c962afa"
"""The record whose analytic deployments of the paper's SSNP and the NP the set is set against
(docs/results/adapt/ holds a later reproduction's)."""


def old_ucb(model: str) -> dict:
    """UCB's summary of ``model``'s analytic deployment at :data:`OLD`."""
    path = f"docs/results/adapt/{model}_k0.1_s0_m10/adapt.json"
    return json.loads(at_commit(OLD, path))["strategies"]["ucb"]


def first_doors(s: dict, n: int) -> dict:
    """``s``'s summary over its first ``n`` doors (median, quartiles, solved share)."""
    tried = np.asarray(s["interactions"][:n], float)
    q25, q50, q75 = np.percentile(tried, [25, 50, 75])
    solved = float(np.mean(s["solved"][:n]))
    return {"interactions_median": q50, "interactions_q25": q25, "interactions_q75": q75,
            "solved_fraction": solved}  # fmt: skip


def deployment(folder: str, strategy: str = "ucb") -> dict:
    return load(f"{folder}/adapt.json")["strategies"][strategy]


def tries(s: dict, quartiles: bool = True) -> str:
    """``1 [1, 2.25]``: the median tries to open a door and, with ``quartiles``, its q25, q75."""
    found = f"{s['interactions_median']:g}"
    return found + (f" [{s['interactions_q25']:g}, {s['interactions_q75']:g}]" if quartiles else "")


def row(label: str, executor: str, s: dict, quartiles: bool = True) -> str:
    cells = [label, executor, tries(s, quartiles), percent(s["solved_fraction"])]
    return "| " + " | ".join(cells) + f" | {s['regret'][0]:.3f} |"


def phrases() -> list[str]:
    files = {p.removesuffix("/adapt.json"): load(p) for p in paths("engines/*/*/adapt.json")}
    assert all(not f["failed_doors"] for f in files.values())
    (cap,) = {f["cap"] for f in files.values()}
    (threshold,) = {f["threshold"] for f in files.values()}
    (candidates,) = {f["n_candidates"] for f in files.values()}
    (labeled,) = {f["labeled"] for f in files.values()}
    (seed,) = {f["seed"] for f in files.values()}
    (n50,) = {f["n_doors"] for name, f in files.items() if name.endswith("mujoco_50")}
    (n,) = {f["n_doors"] for name, f in files.items() if not name.endswith("mujoco_50")}
    assert (n, candidates, cap, threshold) == (
        GenerateConfig().n_test,
        DEFAULTS.candidates,
        DEFAULTS.cap,
        DEFAULTS.threshold,
    )
    (executed,) = {
        int(f["optimum"]["executed"]) for f in files.values() if f["executor"] != "analytic"
    }
    assert executed == EXECUTED + 1
    geo = "engines/ssnp-geo_k0.1_s0_m10"
    rand = "engines/ssnp-geo_randomised_k0.1_s0_m10"
    analytic = load("geo/adapt/ssnp-geo_k0.1_s0_m10/adapt.json")["strategies"]
    first = analytic["ucb"]["interactions"][:n50]
    solved_first = sum(analytic["ucb"]["solved"][:n50]) / n50
    np_pb = deployment("engines/np_k0.1_s0_m10/pybullet")
    np_mj = deployment("engines/np_k0.1_s0_m10/mujoco_50")
    ssnp_pb = deployment("engines/ssnp_k0.1_s0_m10/pybullet")
    ssnp_mj = deployment("engines/ssnp_k0.1_s0_m10/mujoco_50")
    shown = deployment(f"{geo}/pybullet_mujoco_renders")
    remedy = deployment(f"{rand}/pybullet_mujoco_renders")
    random_pb = deployment(f"{geo}/pybullet", "random")
    agreement = {r["engine"]: r for r in load("executors/agreement.json")["results"]}
    spt = {engine: r["seconds_per_try"] for engine, r in agreement.items()}
    fixed = load("renderers/renderers.json")
    randomised = load("renderers_randomised/renderers.json")
    offset = {
        (look, images): figures[images]["geometry_error_spread"]["handle_offset"]
        for look, figures in (("fixed", fixed), ("randomised", randomised))
        for images in ("pyrender", "mujoco")
    }
    blind = list(fixed["mujoco"]["keypoint_median_px"].values())
    seen = max(fixed["pyrender"]["keypoint_median_px"].values())
    fixed_look = load("engines/ssnp-geo_randomised_k0.1_s0_m10/run/metrics_fixed_look.json")
    before = load("geo/runs/ssnp-geo_k0.1_s0_m10/metrics.json")
    old_ssnp, old_np = old_ucb("ssnp"), old_ucb("np")
    fields = {
        "n50": n50,
        "np_pybullet": f"{np_pb['interactions_median']:g}",
        "np_pybullet_solved": percent(np_pb["solved_fraction"]),
        "np_mujoco": f"{np_mj['interactions_median']:g}",
        "np_mujoco_solved": percent(np_mj["solved_fraction"]),
        "ssnp_pybullet": f"{ssnp_pb['interactions_median']:g}",
        "ssnp_mujoco": f"{ssnp_mj['interactions_median']:g}",
        "ssnp_mujoco_solved": percent(ssnp_mj["solved_fraction"]),
    }
    return [
        f"(behind the residual GP, {candidates} fresh candidates per step, {n} test doors of the"
        " default store)",
        f"best of a sweep run in that engine: {SCREENED} random actions scored by the analytic"
        f" model, then the best {EXECUTED} of them",
        f"at {100 * labeled:g} % labeled, seed {seed}:",
        f"| ucb, first {n50} test doors |",
        f"| median tries to regret < {threshold:g} [q25, q75] | solved within {cap} |",
        row("`ssnp-geo`, UCB", "analytic", analytic["ucb"]),
        row("`ssnp-geo`, UCB", "PyBullet", deployment(f"{geo}/pybullet")),
        row("the paper's `ssnp`, UCB", "PyBullet", ssnp_pb),
        row("the NP, UCB", "PyBullet", np_pb),
        row("random search", "analytic", analytic["random"], quartiles=False),
        row("random search", "PyBullet", random_pb),
        row(f"`ssnp-geo`, UCB, first {n50} doors", "MuJoCo", deployment(f"{geo}/mujoco_50")),
        row(f"the paper's `ssnp`, UCB, first {n50} doors", "MuJoCo", ssnp_mj),
        row(f"the NP, UCB, first {n50} doors", "MuJoCo", np_mj),
        *old_rows(n50),
        row("`ssnp-geo`, UCB, shown MuJoCo's renders", "PyBullet", shown),
        row(
            "`ssnp-geo` trained on randomised looks, UCB, shown MuJoCo's renders",
            "PyBullet",
            remedy,
        ),
        row(
            "`ssnp-geo` trained on randomised looks, UCB, the store's images",
            "analytic",
            deployment(f"{rand}/analytic"),
        ),
        f"The analytic rows on the first {n50} doors are the first {n50} entries of",
        f"MuJoCo ran on the first {n50} test doors only: a MuJoCo try costs {spt['mujoco']:.3f} s"
        f" here against PyBullet's {spt['pybullet']:.3f} s",
        f"its optimum sweep alone ({executed} tries per door) would take about"
        f" {spt['mujoco'] * executed * n / 60:.0f} min on {n} doors",
        f"on those {n50} doors the analytic executor's run also has median {median(first):g} and"
        f" {percent(solved_first)} solved",
        f"(Spearman {agreement['pybullet']['spearman']:.3f} over {agreement['pybullet']['tries']}"
        " tries",
        f"solves {percent(shown['solved_fraction'])} of the doors (median"
        f" {shown['interactions_median']:g} tries), worse than random search"
        f" ({percent(random_pb['solved_fraction'])}, median {random_pb['interactions_median']:g})",
        f"on these renders they are {math.floor(min(blind))}–{math.ceil(max(blind))} px off"
        f" (median per keypoint) where they are under {math.ceil(10 * seen) / 10:.1f} px",
        f"the handle offset reads to {offset['fixed', 'mujoco']:.2f} of its spread instead of"
        f" {offset['fixed', 'pyrender']:.2f}",
        f"reads MuJoCo's renders to {span(randomised['mujoco']['keypoint_median_px'].values(), 1)}"
        " px and the handle offset to"
        f" {offset['randomised', 'mujoco']:.2f} of its spread",
        f"solves {percent(remedy['solved_fraction'])} of the doors shown MuJoCo's renders, median"
        f" {remedy['interactions_median']:g} tries, against {percent(shown['solved_fraction'])}"
        f" and {shown['interactions_median']:g} before; the first try's regret falls from"
        f" {shown['regret'][0]:.3f} to {remedy['regret'][0]:.3f}",
        f"regret at x = 0 {fixed_look['regret'][0]:.3f} against the fixed-look model's"
        f" {before['regret'][0]:.3f}",
        f"and still median {deployment(f'{rand}/analytic')['interactions_median']:g},"
        f" {percent(deployment(f'{rand}/analytic')['solved_fraction'])} solved.",
        *FACTS,
        "(median {} → {np_pybullet}, {} → {np_pybullet_solved} solved) and to MuJoCo ({} →"
        " {np_mujoco}, {np_mujoco_solved}) than the paper's SSNP does ({} → {ssnp_pybullet} with"
        " PyBullet; {} → {ssnp_mujoco} with MuJoCo, {ssnp_mujoco_solved} solved)".format(
            f"{old_np['interactions_median']:g}",
            percent(old_np["solved_fraction"]),
            f"{first_doors(old_np, n50)['interactions_median']:g}",
            f"{old_ssnp['interactions_median']:g}",
            f"{first_doors(old_ssnp, n50)['interactions_median']:g}",
            **fields,
        ),
        f"on the {load(f'engines/{MACHINE}')['environment']['usable_cpus']}-core CPU (the"
        f" machine `{MACHINE}` records) with one torch thread",
    ]


def old_rows(n50: int) -> list[str]:
    """The analytic rows of the paper's SSNP and the NP, from :data:`OLD`'s deployments (the
    first try's regret is given for the SSNP over all doors only)."""
    ssnp, np_ = old_ucb("ssnp"), old_ucb("np")

    def cells(label: str, s: dict, quartiles: bool, regret: str = "") -> str:
        return (
            f"| {label} | analytic | {tries(s, quartiles)} | {percent(s['solved_fraction'])} |"
            f" {regret}|"
        )

    return [
        cells("the paper's `ssnp`, UCB", ssnp, False, f"{ssnp['regret'][0]:.3f} "),
        cells("the NP, UCB", np_, False),
        cells(f"the paper's `ssnp`, UCB, first {n50} doors", first_doors(ssnp, n50), True),
        cells(f"the NP, UCB, first {n50} doors", first_doors(np_, n50), True),
    ]


def test_every_number_of_the_engines_readme_is_rendered_from_its_file():
    assert_rendered(README.read_text(), phrases())


MUTATIONS = [
    ("| 9 [3, 17] | 86.5 % |", "| 9 [3, 17] | 85.5 % |"),  # a result
    ("falls from 0.680 to 0.181", "falls from 0.680 to 0.191"),
    ("about 36 min", "about 46 min"),
    ("| analytic | 2 [2, 3.75] |", "| analytic | 2 [2, 3.25] |"),  # c962afa's deployment
    ("2000 random actions", "3000 random actions"),  # a setting of the code
    ("100 fresh candidates", "200 fresh candidates"),
    ("**The remedy, measured.**", "**The remedy, measured (2).**"),  # a number no phrase holds
    ("on the 2-core CPU (the", "on the 4-core CPU (the"),  # the run's record of the machine
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_the_engines_readme_fails(before, after):
    assert_change_fails(README.read_text(), before, after, phrases())
