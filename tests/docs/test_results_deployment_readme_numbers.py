"""Every number docs/results/deployment/README.md states is rendered here from the file or the
code it comes from: a changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

The deployments' settings and figures are their ``adapt.json``'s (formatted as
``learning.report.adapt.adapt_table`` writes them), the per-quintile shares
``learning.report.adapt.breakdown``'s of them, the caps the runs' ``config.json``.
"""

from __future__ import annotations

import pytest
from _doc_numbers import RESULTS, assert_change_fails, assert_rendered, load, paths, percent, span

from learning.adapt.config import DEFAULTS
from learning.config import TrainConfig
from learning.registry import info
from learning.report.adapt import breakdown
from learning.training.budget import cap_labeled_epochs

README = RESULTS / "deployment" / "README.md"
FACTS = (
    "(2026-12-18 14:30 UTC)",  # c3a9bff's commit time (git log), part of its date
)
"""Phrases whose numbers are the text's own."""
ROWS = (
    ("ssnp seed 0", "ssnp_k0.1_s0_m10"),
    ("ssnp seed 1", "ssnp_k0.1_s1_m10"),
    ("ssnp seed 2", "ssnp_k0.1_s2_m10"),
    ("np seed 0", "np_k0.1_s0_m10"),
    ("probe seed 0", "probe_k0.1_s0_m10"),
    ("oracle seed 0", "oracle_k0.1_s0_m10"),
    ("ssnp seed 0, `--residual none`", "residual_none/ssnp_k0.1_s0_m10"),
)
"""The main table's rows and their folders."""
STRATEGIES = ("greedy", "ucb", "thompson", "random")


def whole(fraction: float) -> str:
    """``80 %``, as ``adapt_table`` writes a share."""
    return f"{100 * fraction:.0f} %"


def tries(s: dict) -> str:
    return f"{s['interactions_median']:g} [{s['interactions_q25']:g}, {s['interactions_q75']:g}]"


def steps(s: dict) -> str:
    """``0.395 → 0.086``: the mean regret at the first and the last step."""
    return f"{s['regret'][0]:.3f} → {s['regret'][-1]:.3f}"


def phrases() -> list[str]:
    deployments = {folder: load(f"deployment/{folder}/adapt.json") for _, folder in ROWS}
    larger = [load(p) for p in paths("deployment/candidates_1000/*/adapt.json")]
    main = [d for folder, d in deployments.items() if not folder.startswith("residual_none")]
    alone = deployments["residual_none/ssnp_k0.1_s0_m10"]
    (settings,) = {
        (d["residual"], tuple(d["kernel"].items()), d["beta"], d["n_candidates"], d["cap"])
        + (d["threshold"], d["n_doors"], d["labeled"])
        for d in main
    }
    residual, kernel, beta, candidates, cap, threshold, n_doors, labeled = settings
    kernel = dict(kernel)
    ((first, last),) = {
        (s["step"][0], s["step"][-1])
        for d in deployments.values()
        for s in d["strategies"].values()
    }
    for d in main:  # every run behind the GP solves every door, in every quintile and side
        found = breakdown(d)
        assert found is not None
        assert all(s["solved_fraction"] == 1 for n, s in d["strategies"].items() if n != "random")
        assert all(min(found["by_quintile"][n]) == 1 for n in STRATEGIES if n != "random")
    alone_found = breakdown(alone)
    assert alone_found is not None
    models = [n for n in STRATEGIES if n != "random"]
    bounds = [1000 * b for b in alone_found["quintile_bounds"]]
    by_quintile = alone_found["by_quintile"]
    unsolved = sorted(1 - alone["strategies"][n]["solved_fraction"] for n in models)
    unsolved = [unsolved[0], unsolved[-1]]
    random_solved = alone["strategies"]["random"]["solved_fraction"]
    assert all(alone["strategies"][n]["solved_fraction"] < random_solved for n in models)
    rows = []
    for label, folder in ROWS:
        s = deployments[folder]["strategies"]
        cells = [f"{tries(s[n])}, {whole(s[n]['solved_fraction'])}" for n in STRATEGIES]
        rows.append(f"| {label} | " + " | ".join(cells) + f" | {steps(s['ucb'])} |")
    (n_larger,) = {d["n_candidates"] for d in larger}
    (random_larger,) = {
        f"{tries(d['strategies']['random'])}, {whole(d['strategies']['random']['solved_fraction'])}"
        for d in larger
    }
    larger_rows = []
    for d in sorted(larger, key=lambda d: d["seed"]):
        s = d["strategies"]["ucb"]
        third = sum(i <= 3 for i in s["interactions"]) / len(s["interactions"])
        larger_rows.append(
            f"| seed {d['seed']} | {tries(s)} | {whole(s['solved_fraction'])} | {percent(third)}"
            f" | {steps(s)} |"
        )
    ssnp_seeds = sorted(d["seed"] for d in main if d["model"] == "ssnp")
    (reproduction_seed,) = {load(p)["seed"] for p in paths("adapt/*/adapt.json")}
    configs = {p.split("/")[-2]: load(p) for p in paths("deployment/runs/*/config.json")}
    caps = {c["labeled_steps"] for c in configs.values() if info(c["model"]).reference}
    (cap_steps,) = caps
    assert cap_steps == info("oracle").labeled_steps == info("probe").labeled_steps
    assert all(c["labeled_steps"] is None for c in configs.values() if c["model"] in ("ssnp", "np"))
    for name, c in configs.items():  # the cap changes no run of the set
        n_labeled = load(f"deployment/runs/{name}/summary.json")["n_labeled_doors"]
        cfg = TrainConfig.from_dict(c)
        assert cap_labeled_epochs(cfg, n_labeled) == cfg
    k = f"{100 * labeled:g} %"
    return [
        f"# Adaptive deployment behind the residual GP, {k} labeled (",
        f"the cap changes no {k} run (a {k} reference's labeled-door phase",
        f"(`runs/ssnp_base` is the SSNP of seed {configs['ssnp_base']['seed']} at the defaults",
        f"for {len(ssnp_seeds)} SSNP seeds, `--residual none` and {n_larger} candidates",
        f"(seed {reproduction_seed} of each model)",
        f"(`--residual {residual}`, kernel psi {kernel['psi']:g} rad, radius"
        f" {1000 * kernel['radius']:g} mm, goal {kernel['goal']:g} rad, noise {kernel['noise']:g};"
        f" UCB β = {beta:g}; {candidates} fresh candidates per step; cap {cap}; success = executed"
        f" regret < {threshold:g} against the door's true optimum) on the {n_doors} test doors",
        f"(`learning/config.py`), {100 * labeled:g} % labeled.",
        f"`null` for the SSNPs and the NP, {cap_steps} for the oracle and the probe",
        f"takes fewer steps than {cap_steps})",
        f"Median interactions to regret < {threshold:g} [quartiles], and the share of the"
        f" {n_doors} doors solved within {cap}, per strategy; last column: UCB's mean executed"
        f" regret at step {first} and step {last}:",
        f"| ucb regret step {first} → {last} |",
        *rows,
        f"the model alone leaves {'–'.join(percent(u).removesuffix(' %') for u in unsolved)} %"
        " unsolved",
        f"the lowest handle-offset quintile ({bounds[0]:.0f}–{bounds[1]:.0f} mm:"
        f" {span((100 * (1 - by_quintile[n][0]) for n in models), 0)} % unsolved) and the highest"
        f" ({bounds[-2]:.0f}–{bounds[-1]:.0f} mm:"
        f" {span((100 * (1 - by_quintile[n][-1]) for n in models), 0)} %)",
        f"## More candidates per step (`--candidates {n_larger}`)",
        f"choosing among {n_larger} fresh random actions per step instead of {candidates},",
        f"(other candidates, so other figures: {random_larger})",
        f"| SSNP, UCB, {n_larger} candidates | median [quartiles] | solved within {cap} |",
        f"| regret step {first} → {last} |",
        *larger_rows,
        f"With {n_larger} candidates the median is at most"
        f" {max(d['strategies']['ucb']['interactions_median'] for d in larger):g} on every seed."
        f" The default stays {DEFAULTS.candidates}: it is the paper's evaluation protocol (the"
        f" best of {DEFAULTS.candidates} random actions)",
        f"were not measured with {n_larger}. UCB and random on the {n_doors} doors took"
        f" {span((d['seconds'] for d in larger), 0)} s per seed with {n_larger} candidates",
        f"no same-conditions timing at {candidates} was taken",
        *FACTS,
    ]


def test_every_number_of_the_deployment_readme_is_rendered_from_its_file():
    assert_rendered(README.read_text(), phrases())


MUTATIONS = [
    ("| 0.335 → 0.114 |", "| 0.335 → 0.115 |"),  # a result
    ("| 60.5 % |", "| 61.5 % |"),
    ("35–48 % unsolved", "35–49 % unsolved"),
    ("radius 6 mm", "radius 5 mm"),  # a setting
    ("7000 for the oracle", "6000 for the oracle"),
    ("216–236 s per seed", "216–246 s per seed"),
    ("## More candidates per step", "## 2 More candidates per step"),  # no phrase holds it
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_the_deployment_readme_fails(before, after):
    assert_change_fails(README.read_text(), before, after, phrases())
