"""Every number docs/results/geo/README.md states is rendered here from the file or the code it
comes from: a changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

Which runs each commit trained is read off each run's ``config.json``: its ``out`` names where
it ran (``runs/geo/`` by hand at b895258, ``reports/geo/`` by fcef232's grid, ``reports/geo_ssnp/``
by 2ff4267's), and the listing of each commit must name every run it holds.
"""

from __future__ import annotations

import math

import pytest
from _doc_numbers import (
    RESULTS,
    and_list,
    assert_change_fails,
    assert_rendered,
    load,
    paths,
    pct,
)

from doors.data.store import DOORS_ONLY_VERSION
from learning.experiments.config import DEFAULT_FRACTIONS, DEFAULT_SEEDS
from learning.metrics import CI_Z

README = RESULTS / "geo" / "README.md"
FACTS = (
    "(2026-12-21, issue 27)",  # the issue the set answers
    "since issue 41,",  # the issue that changed the front-end's default look
)
"""Phrases whose numbers are the text's own (the issues it cites)."""
MACHINE = "engines/ssnp-geo_randomised_k0.1_s0_m10/run/summary.json"
"""The machine's record: the set's runs predate summary.json's "environment"; the session that
trained them (2026-12-21, one session) recorded its machine in docs/results/engines/'s
randomised run, trained on the machine that held these runs (engines/ deployed them from
``runs/geo/``)."""


def machine() -> str:
    """``2-core CPU (no GPU, Python 3.11, torch 2.13.0 CPU build)``, from :data:`MACHINE`."""
    run = load(MACHINE)
    env = run["environment"]
    assert run["device"] == "cpu"
    torch, build = env["torch"].split("+")
    assert build == "cpu"
    python = ".".join(env["python"].split(".")[:2])
    return f"{env['usable_cpus']}-core CPU (no GPU, Python {python}, torch {torch} CPU build)"


GEO_MODELS = ("ssnp-geo", "ns-geo", "probe-geo")
COMMITS = {"b895258": "runs/geo/", "fcef232": "reports/geo/", "2ff4267": "reports/geo_ssnp/"}
"""Where each commit's runs wrote (their ``config.json``'s ``out``)."""


def trained(commit: str) -> set[tuple[str, float, int]]:
    """The (model, labeled, seed) of the set's runs that ``commit`` trained."""
    configs = [load(p) for p in paths("geo/runs/*/config.json")]
    return {
        (c["model"], c["labeled"], c["seed"])
        for c in configs
        if c["out"].startswith(COMMITS[commit])
    }


def seeds(runs: set[tuple[str, float, int]], model: str, labeled: float) -> list[int]:
    found = sorted(s for m, k, s in runs if (m, k) == (model, labeled))
    assert found, (model, labeled)
    return found


def listing(commit: str, entries: list[tuple[str, float]], phrase: str) -> str:
    """``phrase`` with each entry's fraction and seeds (``{k0}``, ``{s0}``...) filled in from
    the runs ``commit`` trained, which the entries must name, all of them."""
    runs = trained(commit)
    assert {(m, k) for m, k, _ in runs} == set(entries), commit
    fields = {}
    for i, (model, labeled) in enumerate(entries):
        found = seeds(runs, model, labeled)
        fields[f"k{i}"] = pct(labeled)
        fields[f"s{i}"] = ", ".join(map(str, found))
        fields[f"a{i}"] = and_list(found)
    return phrase.format(**fields)


def phrases() -> list[str]:
    hand, fcef, last = (trained(commit) for commit in COMMITS)
    assert seeds(hand, "ssnp-geo", 0.1) == seeds(hand, "probe-geo", 0.1)
    deployed = {
        (a["model"], a["labeled"], a["seed"]) for a in map(load, paths("geo/adapt/*/adapt.json"))
    }
    assert deployed == {r for r in hand if r[:2] == ("ssnp-geo", 0.1)}
    (n_doors,) = {load(p)["n_doors"] for p in paths("geo/adapt/*/adapt.json")}
    present = hand | fcef | last
    grid = {(m, k, s) for m in GEO_MODELS for k in DEFAULT_FRACTIONS for s in DEFAULT_SEEDS}
    missing = grid - present
    not_run = {m for m, _, _ in missing}
    assert not_run == {"ns-geo", "probe-geo"}
    quarter, half = DEFAULT_FRACTIONS[1:]
    for model in not_run:
        assert {s for m, k, s in missing if (m, k) == (model, half)} == set(DEFAULT_SEEDS)
    (quarter_missing,) = {
        tuple(sorted(s for m, k, s in missing if (m, k) == (model, quarter))) for model in not_run
    }
    expected = [(quarter, quarter_missing), (half, DEFAULT_SEEDS)]
    assert missing == {(m, k, s) for m in not_run for k, ss in expected for s in ss}
    curves = load("geo/c962afa_curves.json")["curves"]
    (n_seeds,) = {c["n_seeds"] for c in curves}
    (n_x,) = {len(c["mean"]) for c in curves}
    ssnp_geo = [load(p) for p in paths("geo/runs/ssnp-geo_k*/config.json")]
    assert {c["labeled"] for c in ssnp_geo} == set(DEFAULT_FRACTIONS)
    (epochs,) = {c["epochs"] for c in ssnp_geo}
    threads = load("geo/frontend_s0/config.json")["threads"]
    assert all(
        c["seed"] == 0
        for c in map(load, paths("geo/runs/*/config.json"))
        if c["threads"] == threads
    )
    late = [
        load(p)["train_seconds"]
        for k in (quarter, half)
        for p in paths(f"geo/runs/ssnp-geo_k{k:g}_s*/summary.json")
    ]
    return [
        f"schema {DOORS_ONLY_VERSION}: the same doors",
        f"the deployment on the {n_doors} test doors",
        f"(means and {round(100 * math.erf(CI_Z / math.sqrt(2)))} % half-widths over {n_seeds}"
        f" seeds, x = 0..{n_x - 1})",
        f"(the SSNP at {epochs} epochs at every fraction)",
        listing(
            "b895258",
            [
                ("ssnp-geo", 0.1),
                ("probe-geo", 0.1),
                ("ns-geo", 0.1),
                ("ssnp-geo", 0.25),
                ("ssnp", 0.1),
            ],
            "`ssnp-geo` and `probe-geo` at {k0} for seeds {s0} (each `ssnp-geo` with its"
            " deployment), `ns-geo` at {k2} seed {s2}, `ssnp-geo` at {k3} seed {s3}, and the"
            " paper's `ssnp` at {k4} seed {s4};",
        ),
        listing(
            "fcef232",
            [("ns-geo", 0.1), ("ns-geo", 0.25), ("probe-geo", 0.25), ("ssnp-geo", 0.25)],
            "`ns-geo` at {k0} seeds {a0} and at {k1} seed {s1}, `probe-geo` and `ssnp-geo` at"
            " {k2} seed {s2} and {s3} respectively;",
        ),
        f"(the same front-ends and {pct(DEFAULT_FRACTIONS[0])} runs, hard-linked in)",
        listing(
            "2ff4267",
            [("ssnp-geo", 0.25), ("ssnp-geo", 0.5)],
            "`ssnp-geo` at {k0} seed {s0} and at {k1} seeds {s1}.",
        ),
        f"Not run: `ns-geo` and `probe-geo` at {pct(quarter)} seeds"
        f" {', '.join(map(str, quarter_missing))} and at {pct(half)}.",
        f"the seed-0 front-end and runs trained with {threads} threads",
        f"({pct(quarter)} and {pct(half)}: {min(late):.0f}-{max(late):.0f} s)",
        f"on this project's {machine()}",
        *FACTS,
    ]


def test_every_number_of_the_geo_readme_is_rendered_from_its_file():
    assert_rendered(README.read_text(), phrases())


MUTATIONS = [
    ("1075-1704 s", "1075-1705 s"),  # a result
    ("schema 3:", "schema 4:"),  # a setting of the code
    ("half-widths over 3 seeds", "half-widths over 5 seeds"),
    ("`ssnp-geo` at 25 % seed 2", "`ssnp-geo` at 25 % seed 1"),  # the listing
    ("with 2 threads while", "with 3 threads while"),
    ("Threads and load:", "Threads and load (7):"),  # a number no phrase holds
    ("torch 2.13.0 CPU", "torch 2.12.0 CPU"),  # the machine's record
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_the_geo_readme_fails(before, after):
    assert_change_fails(README.read_text(), before, after, phrases())
