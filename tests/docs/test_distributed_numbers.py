"""Every number docs/distributed.md states is rendered here from the file or the code it comes
from: a changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

The store's sizes come from ``doors.data.store.GenerateConfig`` and the demo's dataset command,
the grids from ``learning.experiments``' configurations (``PAPER``, ``DEMO``) and
``plan_grid``, the replayed schedule from ``bench.grid_schedule`` over the committed runs
(docs/results/runs/, adapt/), the reproduction's times from docs/results/reproduce_times.log,
the peak memory from docs/benchmarks.json. The Ray-against-local measurements are exploratory
sentences that name their commands.
"""

from __future__ import annotations

import json
import re
from dataclasses import replace
from math import ceil

import pytest
import tomllib
from _doc_numbers import RESULTS, ROOT, and_list, assert_change_fails, assert_rendered

from bench.grid_schedule import Options, grid_order, grid_seconds, makespan
from doors.data.store import GenerateConfig
from learning.experiments import RunSpec, plan_grid
from learning.experiments.config import DEMO, DEMO_GENERATE, PAPER

DOC = ROOT / "docs" / "distributed.md"
DOC_TEXT = DOC.read_text()
FACTS = (
    "`--engine ray` is a one-line error (exit status 2)",  # doors.cli's errors (test_cli.py)
    "refused at the start in one line (exit status 2)",
    "(exit status 2), a grid run that still fails stops the grid (exit status 1)",
    "with one line and exit status 130",  # 128 + SIGINT, doors.cli.run_cli
)
"""Phrases whose numbers are behaviours other tests hold (tests/doors/test_cli.py,
tests/learning/test_ray_engine.py)."""


def megabytes(config: GenerateConfig, resolution: int) -> str:
    """A block's RGB images [MB]: block_size doors × images × H × W × 3 bytes."""
    return f"{config.block_size * config.images * resolution**2 * 3 / 1e6:.1f} MB"


def grid_runs(grid) -> list[RunSpec]:
    """The runs ``learning.experiments`` plans for ``grid`` (its cli's call)."""
    stored = max(grid.images_per_door)
    seeds = grid.ablation_seeds or grid.seeds[:1]
    return plan_grid(
        grid.main_models(), grid.fractions, grid.seeds, grid.images_per_door, stored, seeds
    )


def store_quotes() -> list[str]:
    config = GenerateConfig()
    demo = re.search(r"--resolution (\d+)", DEMO_GENERATE)
    assert demo is not None
    blocks = ceil(config.n / config.block_size) + ceil(config.n_test / config.block_size)
    return [
        f"{megabytes(config, config.resolution)} of images per {config.block_size} doors at"
        f" {config.resolution} px, {megabytes(config, int(demo.group(1)))} at {demo.group(1)} px",
        f"({megabytes(config, config.resolution)} of images) through its object store",
        f"({blocks} of {config.block_size} doors for the default dataset",
        f"the generator's {blocks} blocks",
    ]


def grid_quotes() -> list[str]:
    # the demo as measured: its command's fractions (the demo's default then)
    measured = re.search(
        r"--demo --fractions ([\d. ]+) --data \S+ --out runs/demo_ray", DOC.read_text()
    )
    assert measured is not None
    demo = grid_runs(replace(DEMO, fractions=tuple(map(float, measured.group(1).split()))))
    paper = grid_runs(PAPER)
    main = max(PAPER.images_per_door)
    ablation = sorted(set(PAPER.images_per_door) - {main})
    (ablation_seed,) = PAPER.ablation_seeds or PAPER.seeds[:1]
    runs = RESULTS / "runs"
    seconds = grid_seconds(runs)
    assert sorted(seconds) == sorted(spec.name for spec in paper)
    durations = [seconds[name] for name in grid_order(list(seconds))]
    adapts = sorted((RESULTS / "adapt").glob("*/adapt.json"))
    rows = [f"| {cores} | {makespan(durations, cores) / 60:.0f} min |" for cores in Options().cores]
    longest = max(seconds, key=seconds.get)
    spec = RunSpec.from_name(longest)
    floor = round(seconds[longest] / 60)
    # "more cores change little": the first core count whose grid is within a minute of the floor
    flat = min(c for c in Options().cores if round(makespan(durations, c) / 60) - floor <= 1)
    log = (RESULTS / "reproduce_times.log").read_text()
    cpus = re.search(r"make reproduce(?:-\w+)? on (\d+) CPUs", log)
    step = re.search(r" (\d+) s status 0: \S+ -m learning.experiments ", log)
    assert cpus is not None and step is not None
    stages = json.loads((ROOT / "docs" / "benchmarks.json").read_text())["stages"]
    (rss,) = [
        f["value"]
        for f in stages["training"]["figures"]
        if f["name"] == "training run peak RSS (SSNP)"
    ]
    return [
        f"; {len(demo)} runs, 2 at a time",  # 2: the demo commands' --jobs 2
        f"the adaptive deployment of {len(DEMO.deployed_models())} models on {DEMO.adapt_doors}"
        " doors",
        f"summed over the {len(demo)} runs",
        f"long and few: {len(paper)} for `make reproduce` ({len(PAPER.main_models())} models ×"
        f" {len(PAPER.fractions)} fractions × {len(PAPER.seeds)} seeds at {main} images, the SSNP"
        f" also at {and_list(ablation)} images with seed {ablation_seed})",
        f"this {cpus.group(1)}-core CPU), add up to {sum(durations) / 3600:.2f} h",
        f"each of the {len(adapts)} adaptive deployments in its run's task",
        *rows,
        f"The {Options().cores[0]}-core row is to be held against the measured"
        f" {int(step.group(1)) / 60:.0f} min",
        f"the SSNP at {100 * spec.labeled:g} % labeled (about {floor} min): from about {flat}"
        " cores on",
        f"(peak memory about {rss / 1000:.1f} GB per run",
    ]


def phrases() -> list[str]:
    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    (ray,) = pyproject["project"]["optional-dependencies"]["ray"]
    assert f"Ray {ray.removeprefix('ray==')}" in DOC.read_text()  # the code block's pin
    return [*store_quotes(), *grid_quotes(), *FACTS]


def test_every_number_of_distributed_md_is_rendered_from_its_file():
    assert_rendered(DOC.read_text(), phrases())


MUTATIONS = [
    ("| 8 | 18 min |", "| 8 | 19 min |"),  # a replayed result
    ("add up to 1.99 h", "add up to 2.41 h"),
    ("3.1 MB at 32 px", "3.1 MB at 48 px"),  # a setting
    ("(82 of 100 doors", "(80 of 100 doors"),
    ("## Starting a cluster", "## Starting a cluster of 3"),  # a number no phrase holds
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_distributed_md_fails(before, after):
    assert_change_fails(DOC.read_text(), before, after, phrases())
