"""Every number docs/results/seeds_5/README.md states is rendered here from the file or the code
it comes from: a changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

The set's claims are its summary.json's ``claims[*].measured`` (the record's column the record's,
docs/results/summary.json), its regret table ``test_committed_results.table_row``'s rows of its
summary.json, and the runs it added the folders of its ``runs/``.
"""

from __future__ import annotations

import math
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
)

from doors.data.store import GenerateConfig
from learning.evaluate import DEFAULT_MAX_CONTEXT
from learning.metrics import CI_Z
from learning.registry import grid_models
from learning.report.paper_claims import COMPARABLE_TOLERANCE, PLATEAU_X

README = RESULTS / "seeds_5" / "README.md"
FACTS = ("issue 31)",)  # the issue the set answers
"""Phrases whose numbers are the text's own."""
HEADER = (
    "| model | labeled | seeds | x = 0 | x = 1 | x = 2 | x = 4 | x = 10 | {level} half-width x = 0"
    " | RMSE x = 0 [m] | RMSE x = 10 [m] | training [s] |"
)
"""The regret table's header: its x are ``table_row``'s own (0, 1, 2, 4 and 10)."""
PART = re.compile(
    r"(\d+) %(?:, m = [^:]*)?: ([-+][\d.]+) \[([-+][\d.]+), ([-+][\d.]+)\] over (\d+) (\w+)"
    r" \(([^)]*)\)"
)
"""One fraction's part of a claim's ``measured``: fraction in %, mean, low, high, how many, of
what, verdict."""


committed = sibling("learning", "test_committed_results")


def parts(claim: dict) -> list[tuple[str, ...]]:
    found = PART.findall(claim["measured"])
    assert found, claim
    return found


def interval(part: tuple[str, ...], digits: int | None = None) -> str:
    """``10 %: -0.319 [-0.371, -0.266]`` as the file gives it, or at ``digits`` decimals."""
    ends = part[1:4] if digits is None else [f"{float(v):+.{digits}f}" for v in part[1:4]]
    return "{} %: {} [{}, {}]".format(part[0], *ends)


def x_of(claim: dict) -> str:
    """The x at which a claim compares (``at x = 0`` in its criterion)."""
    found = re.search(r" at x = (\d+)", claim["criterion"])
    assert found is not None, claim
    return found.group(1)


def seeds_of(runs: list[dict], model: str, images: int) -> list[int]:
    return sorted(
        {r["seed"] for r in runs if (r["model"], r["images_per_door"]) == (model, images)}
    )


def claim_rows(five: dict, record: dict) -> list[str]:
    """The claims table: the record's verdicts, the set's intervals."""
    c = {claim["number"]: claim for claim in five["claims"]}
    was = {claim["number"]: claim for claim in record["claims"]}
    p = {n: parts(claim) for n, claim in c.items()}
    fewest = min(r["images_per_door"] for r in record["runs"])
    (ab_seed,) = seeds_of(record["runs"], "ssnp", fewest)
    ((doors, of),) = {part[4:6] for part in parts(was[5])}
    assert of == "doors"
    plateau = [part[0] for part in p[2]]
    assert [part[6] for part in p[2]][0] == c[2]["verdict"] == "fails"
    assert all(part[3].startswith("-") for part in p[4])  # below the NS at every fraction
    assert c[3]["verdict"] == "holds" and {q[1:4] for q in p[3]} == {("+0.000",) * 3}
    ((n5, seeds),) = {part[4:6] for part in p[5]}
    assert seeds == "seeds"
    six = {v: [part for part in p[6] if part[6].startswith(v)] for v in ("fails", "not resolved")}
    was6 = {v: [part[0] for part in parts(was[6]) if part[6].startswith(v)] for v in six}
    x5 = re.search(r"RMSE at x = (\d+) \[m\]", c[5]["criterion"])
    assert x5 is not None
    m5 = re.search(r"m = \d+ − m = \d+", c[5]["measured"])
    assert m5 is not None
    v = {n: claim["verdict"] for n, claim in c.items()}
    w = {n: claim["verdict"] for n, claim in was.items()}
    rows = {
        1: (
            f"SSNP below NP at x = {x_of(c[1])}, every fraction",
            w[1],
            f"**{v[1]}**: {'; '.join(map(interval, p[1]))}",
        ),
        2: (
            f"SSNP plateaus after {PLATEAU_X} actions at {and_list(plateau)} %, NP keeps improving",
            w[2],
            f"**{v[2]}**: the SSNP's drop from x = {PLATEAU_X} to {DEFAULT_MAX_CONTEXT} minus the"
            f" NP's is {interval(p[2][0])} (the SSNP keeps improving more than the NP, not less);"
            f" {interval(p[2][1])} ({p[2][1][6]})",
        ),
        3: ("NS does not adapt", w[3], f"**{v[3]}** (by construction)"),
        4: (
            f"SSNP comparable to NS at x = {x_of(c[4])} (the interval below"
            f" +{COMPARABLE_TOLERANCE:g})",
            w[4],
            f"**{v[4]}**: {'; '.join(map(interval, p[4]))}: the SSNP is below the NS at every"
            " fraction",
        ),
        5: (
            f"More images lower the RMSE ({m5.group()} at x = {x5.group(1)}, m)",
            f"{w[5]} over the {doors} test doors of seed {ab_seed}",
            f"**{v[5]} over {n5} seeds**: {'; '.join(map(interval, p[5]))}",
        ),
        6: (
            "SSNP trains faster than NS pretraining + finetuning (s)",
            f"{w[6]} ({and_list(was6['fails'])} %), not resolved"
            f" ({', '.join(was6['not resolved'])} %)",
            f"**{v[6]}**: {'; '.join(interval(q, 1) for q in six['fails'])};"
            f" {' and '.join(interval(q, 1) for q in six['not resolved'])} not resolved (see the"
            " note on times above)",
        ),
    }
    assert set(rows) == set(c) == set(was)
    return [
        f"| {n}. {claim} | {record_cell} | {here} |"
        for n, (claim, record_cell, here) in rows.items()
    ]


def phrases() -> list[str]:
    five, record = load("seeds_5/summary.json"), committed.record()
    level = f"{round(100 * math.erf(CI_Z / math.sqrt(2)))} %"
    main = five["main_images_per_door"]
    assert main == record["main_images_per_door"] and not five["adapt"]  # no deployment
    models = sorted({r["model"] for r in five["runs"]}, key=grid_models().index)
    fractions = sorted({r["labeled"] for r in five["runs"]})
    n5 = {len(seeds_of(five["runs"], m, main)) for m in models}
    (n5,) = n5
    (n3,) = {c["n_seeds"] for c in record["curves"] if c["images_per_door"] == main}
    (fewest,) = {r["images_per_door"] for r in five["runs"]} - {main}
    ablation = seeds_of(five["runs"], "ssnp", fewest)
    record_ablation = seeds_of(record["runs"], "ssnp", fewest)
    seeds = seeds_of(five["runs"], models[0], main)
    # The runs this set added (its runs/), and the record's it took over.
    added = [load(p) for p in paths("seeds_5/runs/*/config.json")]
    added_main = sorted({c["seed"] for c in added if c["images_per_door"] == main})
    added_fewest = sorted({c["seed"] for c in added if c["images_per_door"] == fewest})
    assert {c["model"] for c in added if c["images_per_door"] == main} == set(models)
    assert {c["model"] for c in added if c["images_per_door"] == fewest} == {"ssnp"}
    recorded = {r["name"]: r for r in record["runs"]}
    taken = [r for r in five["runs"] if r["name"] in recorded]
    assert all(r == recorded[r["name"]] for r in taken)
    assert len(taken) + len(added) == len(five["runs"])
    n_main = sum(r["images_per_door"] == main for r in five["runs"])
    n_fewest = sum(r["images_per_door"] == fewest for r in five["runs"])
    others = sorted({r["images_per_door"] for r in record["runs"]} - {main, fewest})
    cpus = {
        load(p)["environment"]["usable_cpus"]
        for p in paths("seeds_5/runs/*/summary.json") + paths("runs/*/summary.json")
    }
    (cpus,) = cpus
    store = GenerateConfig()
    summary = load("seeds_5/runs/ssnp_k0.1_s3_m10/summary.json")
    assert summary["n_train_doors"] + summary["n_val_doors"] == store.n
    assert load("seeds_5/runs/ssnp_k0.1_s3_m10/metrics.json")["n_test_doors"] == store.n_test
    # The claims: those the record leaves open.
    open_ = [c["number"] for c in record["claims"] if c["verdict"].startswith("not resolved")]
    (open_verdict,) = {c["verdict"] for c in record["claims"] if c["number"] in open_}
    (images_claim,) = [c["number"] for c in five["claims"] if "m = " in c["measured"]]
    (timed,) = [c["number"] for c in five["claims"] if "wall time" in c["criterion"]]
    report = (RESULTS / "seeds_5" / "report.md").read_text()
    assert all(c["measured"] in report for c in five["claims"])
    # The 5-seed means outside the record's band.
    outside = []
    for model in models:
        for k in fractions:
            for x in (0, DEFAULT_MAX_CONTEXT):
                new, was = committed.curve(five, model, k), committed.curve(record, model, k)
                if abs(new["mean"][x] - was["mean"][x]) > was["ci"][x]:
                    outside.append((model, k, x, new["mean"][x], was["mean"][x], was["ci"][x]))
    ((model_out,),) = {(o[0],) for o in outside}
    ((x_out,),) = {(o[2],) for o in outside}
    new_seeds = sorted(set(seeds) - set(seeds_of(record["runs"], model_out, main)))
    for _, k, x, *_ in outside:  # the new seeds' lower than every one of the record's
        runs = [r for r in five["runs"] if (r["model"], r["labeled"]) == (model_out, k)]
        old = [r["regret"][x] for r in runs if r["seed"] not in new_seeds]
        assert all(r["regret"][x] < min(old) for r in runs if r["seed"] in new_seeds)
    rows = [committed.table_row(five, model, k) for k in fractions for model in models]
    return [
        f"at {n5} seeds, and the images-per-door ablation at {len(ablation)} (",
        f'the record (docs/results/, {n3} seeds) leaves "{open_verdict}"'
        f" ({and_list(open_)}) judged again",  # the quote's next line begins with "> "
        f"with {n5} seeds, and claim {images_claim} with its ablation at {len(ablation)} seeds"
        f" instead of {len(record_ablation)}.",
        f"store (`data/doors`, {store.n} + {store.n_test} doors)",
        f"skipped the record's {len(taken)} runs of these models and trained only the"
        f" {len(added)} new ones",
        f"× {' / '.join(f'{100 * k:g}' for k in fractions)} % labeled × seeds"
        f" {seeds[0]}–{seeds[-1]} at {main} images per door ({n_main} runs); the SSNP at"
        f" {fewest} image per door × every fraction × seeds {ablation[0]}–{ablation[-1]}"
        f" ({n_fewest} runs).",
        f"`runs/` holds the {len(added)} runs this set added (seeds {and_list(added_main)} of the"
        f" three models, seeds {and_list(added_fewest)} of the {fewest}-image SSNP)",
        f"the other {len(taken)} are the record's",
        f"wrote over all {len(five['runs'])}.",
        f"the {others[0]}- and {others[1]}-image runs it finds there",
        f"The training times of seeds {and_list(added_main)} were taken",
        f"on the same {cpus} cores, so claim {timed}'s times here are less clean than the record's"
        f" (its {n3} seeds ran",
        f'## The claims at {n5} seeds (report.md, "Claims"; {level} t intervals',
        f"| claim | the record, {n3} seeds | here |",
        *claim_rows(five, record),
        f"## Regret and RMSE at {n5} seeds (report.md's tables; means, {level} half-width at"
        f" x = 0)",
        HEADER.format(level=level),
        *rows,
        f"Every {n5}-seed mean lies within the {n3}-seed record's {level} band at x = 0 and x ="
        f" {DEFAULT_MAX_CONTEXT} but the NP's at x = {x_out} at "
        + " and ".join(
            f"{100 * k:g} % ({new:.3f} against {was:.3f} ± {ci:.3f})"
            for _, k, _, new, was, ci in outside
        )
        + f": seeds {and_list(new_seeds)} of the NP score lower regrets",
        f"{['One', 'Two', 'Three', 'Four', 'Five'][n3 - 1]} seeds' bands are narrow for that.",
        *FACTS,
    ]


def test_every_number_of_the_seeds_5_readme_is_rendered_from_its_file():
    assert_rendered(README.read_text(), phrases())


MUTATIONS = [
    ("-0.344 [-0.382, -0.306]", "-0.344 [-0.382, -0.305]"),  # a claim's interval
    ("+62.8 [-38.6, +164.3]", "+62.8 [-38.6, +164.4]"),
    ("| 0.285 | 0.214 |", "| 0.285 | 0.215 |"),  # the regret table
    ("| 0.0376 | 0.0113 | 74 |", "| 0.0376 | 0.0113 | 75 |"),
    ("(0.629 against 0.643 ± 0.012)", "(0.629 against 0.643 ± 0.013)"),  # against the record
    ("(the interval below +0.02)", "(the interval below +0.03)"),  # a setting of the code
    ("8000 + 200 doors", "8000 + 300 doors"),
    ("on the same 2 cores", "on the same 4 cores"),
    ("only the 24 new ones", "only the 25 new ones"),  # the runs
    ("## What ran", "## What ran (7)"),  # a number no phrase holds
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_the_seeds_5_readme_fails(before, after):
    assert_change_fails(README.read_text(), before, after, phrases())
