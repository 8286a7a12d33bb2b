"""Every number docs/results/executors/README.md states is rendered here from the file or the code
it comes from: a changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

The slider table is what ``bench.executors.table`` writes of ``agreement_slider.json``; the door
table is the same rows less the column ``agreement.json`` predates. Neither record names the
machine (bench.executors writes no environment): the door record's is the one that day's
session recorded (docs/results/engines/'s randomised run, :data:`DOOR_MACHINE`), the slider
record's the one docs/benchmarks.json records the same night (its date is the section's).
"""

from __future__ import annotations

import json
import re

import pytest
from _doc_numbers import RESULTS, ROOT, assert_change_fails, assert_rendered, load

from bench.executors import NEAR_BEST, table

README = RESULTS / "executors" / "README.md"
DOOR_MACHINE = "engines/ssnp-geo_randomised_k0.1_s0_m10/run/summary.json"
"""The record of the machine of 2026-12-21 (the session that wrote agreement.json)."""


def flags(record: dict) -> dict[str, int]:
    """The record's command's numeric flags (``--doors 25`` ...)."""
    return {k: int(v) for k, v in re.findall(r"--(\w+) (\d+)", record["command"])}


def door_row(r: dict) -> str:
    """A row of the door table: ``bench.executors.table``'s but the optimum's column."""
    return (
        f"| {r['engine']} | {r['tries']} | {r['spearman']:.3f} "
        f"| {100 * r['same_best_share']:.0f} % of {r['doors']} doors "
        f"| {1000 * r['mean_abs_difference']:.2f} / {1000 * r['max_abs_difference']:.1f} "
        f"| {r['seconds_per_try']:.3f} |"
    )


def phrases() -> list[str]:
    doors, sliders = (load(f"executors/{name}.json") for name in ("agreement", "agreement_slider"))
    quotes = []
    for record, kind, what in ((doors, "doors", "actions"), (sliders, "sliders", "lines")):
        given = flags(record)
        (tries,) = {r["tries"] for r in record["results"]}
        (n,) = {r["doors"] for r in record["results"]}
        assert n == given["doors"] and tries == n * (given["actions"] + 1)
        quotes.append(
            f"{n} BusyBox {kind} sampled from seed {given['seed']}, each with {given['actions']}"
            f" random {what}"
        )
        quotes.append(f"its optimal one ({tries} tries)")
    (n_doors,) = {r["doors"] for r in doors["results"]}
    near = f"{100 * NEAR_BEST:.0f} %"
    return [
        *quotes,
        *(door_row(r) for r in doors["results"]),
        *table(sliders["results"]).splitlines(),
        f"best try is at least {near} of the engine's own best",
        f"The same run's door record ({n_doors} doors, the command above)",
        f'at least {near} of its own best (the issue\'s "within {100 * (1 - NEAR_BEST):.0f} %")',
        *machine_phrases(),
    ]


def machine_phrases() -> list[str]:
    """The two records' machines: the door record's day's and the slider record's night's."""
    doors = load(DOOR_MACHINE)["environment"]
    text = README.read_text()
    assert f"`docs/results/{DOOR_MACHINE}`" in " ".join(text.split())
    sliders = json.loads((ROOT / "docs" / "benchmarks.json").read_text())["machine"]
    date = re.search(r"^## Sliders \((\d{4}-\d\d-\d\d)\)$", text, re.M)
    assert date is not None and sliders["date"].startswith(date.group(1))
    assert "avx512f" in sliders["cpu_flags"] and "avx512f" not in doors["cpu_flags"]
    return [
        f"On the project's {doors['usable_cpus']}-core CPU (the machine",
        f"on this session's {sliders['usable_cpus']}-core CPU (the machine `docs/benchmarks.json`"
        " records the same night: another machine than the door record's, with AVX-512)",
    ]


def test_every_number_of_the_executors_readme_is_rendered_from_its_file():
    assert_rendered(README.read_text(), phrases())


MUTATIONS = [
    ("| 0.914 |", "| 0.915 |"),  # a result
    ("97 % of 30 doors", "96 % of 30 doors"),
    ("at least 90 % of the", "at least 80 % of the"),  # a setting of the code
    ("sliders sampled from seed 0", "sliders sampled from seed 1"),
    ("## Sliders", "## Sliders 2"),  # a number no phrase holds
    ("project's 2-core CPU", "project's 4-core CPU"),  # the machine's record
    ("session's\n2-core CPU", "session's\n4-core CPU"),
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_the_executors_readme_fails(before, after):
    assert_change_fails(README.read_text(), before, after, phrases())
