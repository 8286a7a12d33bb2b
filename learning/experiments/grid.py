"""The grid worked through: its runs on an engine (local processes or Ray), each adapting run
deployed by its worker once evaluated, a bar that says how long is left, then the report
(:func:`run_experiment`)."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

from tqdm import tqdm

from doors import engine as engines
from learning import evaluate, report
from learning.experiments.config import RunSpec
from learning.experiments.deploy import Deployment, deploy_planned
from learning.experiments.plan import check_runs_dir, run_status
from learning.experiments.run import RunSteps, run_one
from learning.experiments.timing import minutes_left, run_seconds, time_left
from learning.registry import info
from learning.report.adapt import load_adapt_section


def _set_threads(threads: int) -> None:
    """Pool initializer: torch threads of one worker (learning.train's --threads still wins)."""
    import torch

    torch.set_num_threads(threads)


def grid_engine(
    jobs: int, kind: str = "local", address: str | None = None, device: str | None = None
) -> engines.Engine:
    """``jobs`` runs at once: local processes of ``cores / jobs`` torch threads each, or Ray
    tasks of one CPU each (one GPU too under ``device`` ``cuda``), see :mod:`doors.engine`."""
    threads = max(1, (os.cpu_count() or 1) // jobs)
    return engines.make_engine(
        kind,
        jobs,
        address,
        initializer=_set_threads,
        initargs=(threads,),
        num_gpus=int(device == "cuda"),
    )


def run_then_deploy(
    spec: RunSpec,
    run: Callable[[RunSpec], dict[str, Any] | None],
    deploy: Callable[[RunSpec], None],
) -> dict[str, Any] | None:
    """``run(spec)`` (:func:`run_one`), then ``deploy(spec)`` if it brought the run to complete
    (it returned metrics, not None for a run left for later)."""
    metrics = run(spec)
    if metrics is not None:
        deploy(spec)
    return metrics


def run_grid(
    specs: Sequence[RunSpec],
    data: Path,
    runs_dir: Path,
    options: dict[str, dict[str, Any]] | None = None,
    eval_config: evaluate.EvaluateConfig = evaluate.DEFAULTS,
    progress: bool = True,
    jobs: int = 1,
    engine: engines.Engine | None = None,
    steps: RunSteps | None = None,
    deploy: Callable[[RunSpec], None] | None = None,
) -> list[report.RunResult]:
    """Complete every run of ``specs`` (skipping complete ones); their results, in order.

    ``options`` are each model's configuration fields (:func:`train_options`); ``jobs`` runs
    are worked on at once, in as many processes, or on ``engine`` if given. Runs another
    process holds are left to the end, then waited for. ``steps``: :func:`run_one`'s.
    ``deploy(spec)``, if given, runs where each run was completed, right after it (a picklable
    function, as ``steps``': :func:`learning.experiments.deploy.deploy_planned`). The bar says
    about how long is left (:func:`time_left`, from the runs finished so far).
    """
    runs_dir.mkdir(parents=True, exist_ok=True)
    engine = engine or grid_engine(jobs)
    steps = steps or RunSteps()  # made here: the workers get these functions, by name
    bar = tqdm(total=len(specs), desc="grid", unit="run", disable=not progress)
    finished: dict[RunSpec, float] = {}
    workers = 1 if engine.in_process else engine.workers

    def left() -> str:
        return minutes_left(time_left([s for s in specs if s not in finished], finished, workers))

    def serial(
        work: Callable[[RunSpec], Any], pending: Sequence[RunSpec]
    ) -> Iterator[tuple[RunSpec, Any]]:  # the bar names the run being worked on
        for spec in pending:
            status = run_status(runs_dir / spec.name)
            bar.set_postfix_str(", ".join(filter(None, [f"{spec.name} ({status})", left()])))
            yield spec, work(spec)

    pending = list(specs)
    with engine, bar:
        for wait in (False, True):
            work = partial(
                run_one,
                data=data,
                runs_dir=runs_dir,
                options=options or {},
                eval_config=eval_config,
                wait=wait,
                quiet=not engine.in_process,
                steps=steps,
            )
            if deploy is not None:
                work = partial(run_then_deploy, run=work, deploy=deploy)
            deferred = []
            if engine.in_process:
                results = serial(work, pending)
            else:
                results = engine.map_unordered(work, pending, lambda spec: spec.name)
            for spec, result in results:
                if result is None:
                    deferred.append(spec)
                else:
                    finished[spec] = run_seconds(runs_dir / spec.name)
                    if not engine.in_process:
                        bar.set_postfix_str(left(), refresh=False)
                    bar.update()
            pending = deferred
    return [report.RunResult.load(runs_dir / spec.name) for spec in specs]


@dataclass(frozen=True)
class Experiment:
    """What one invocation does, checked (:func:`plan_experiment`): the grid's runs, where they
    live, how each is trained and evaluated, and which of them are deployed."""

    data: Path
    out: Path
    runs_dir: Path
    specs: list[RunSpec]
    options: dict[str, dict[str, Any]]
    """Each model's configuration fields beyond the grid's (:func:`train_options`)."""
    eval_config: evaluate.EvaluateConfig
    adapt_specs: list[RunSpec]
    deployment: Deployment
    command: str
    """The command line, as the report names it."""


def run_experiment(
    plan: Experiment,
    engine: engines.Engine,
    steps: RunSteps | None = None,
    write_report: Callable[..., Any] = report.write_report,
) -> list[report.RunResult]:
    """Complete the grid's runs on ``engine`` (``steps``: :func:`run_one`'s), each adapting run
    deployed by the worker that completed it, and write the report (``write_report``:
    :func:`learning.report.write_report`'s signature); the grid's results.

    Raises ExperimentError for a runs directory of another dataset or other options, RunFailed
    when a run fails.
    """
    check_runs_dir(plan.runs_dir, {"data": str(plan.data), "train_options": plan.options})
    if any(info(spec.model).frontend for spec in plan.specs):
        (steps or RunSteps()).prepare_frontend_store(plan.data, True)
    deploy = partial(
        deploy_planned,
        planned=frozenset(plan.adapt_specs),
        data=plan.data,
        runs_dir=plan.runs_dir,
        out=plan.out,
        deployment=plan.deployment,
        progress=engine.in_process,
    )
    with engine:  # one pool or Ray session for the runs and their deployments
        results = run_grid(
            plan.specs,
            plan.data,
            plan.runs_dir,
            plan.options,
            plan.eval_config,
            engine=engine,
            steps=steps,
            deploy=deploy,
        )
    section, numbers = load_adapt_section(plan.out / "adapt", plan.out)
    write_report(
        results, plan.out, adapt_section=section, adapt_summary=numbers, command=plan.command
    )
    return results
