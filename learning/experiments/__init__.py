"""The paper's experiments end to end: train and evaluate the grid, then write the report.

``python -m learning.experiments --data DIR --out reports/paper`` trains every
(model, labeled fraction, seed) at the dataset's number of images per door (the *main* grid,
Figure 4 and its RMSE version), and the SSNP at each ``--images-per-door`` value below that,
at every fraction with the first seed (``--ablation-seeds``; the appendix's ablation),
evaluates every run (``learning.evaluate``), runs the adaptive deployment loop
(``learning.adapt``) on the lowest fraction's first seed, and writes ``report.md``,
``summary.json`` and the figures (``learning.report``) into ``--out``.

Runs live in ``--runs-dir`` (default ``OUT/runs``), one directory each, named
``{model}_k{fraction}_s{seed}_m{images}``. The grid can be interrupted at any point and
started again with the same command: a run with ``summary.json`` and ``metrics.json`` is not
redone, a trained run without ``metrics.json`` is only evaluated, and a run interrupted during
training (its directory but no ``summary.json``) is resumed with ``--resume``. ``RUNS/grid.json``
records the dataset and the training options; a runs directory made with other ones is refused,
so runs of different settings are never mixed in one report.

``--jobs N`` trains N runs at once, each in its own process with ``cores / N`` torch threads
(these small models use the cores somewhat better that way than by sharing threads). A process
holds ``RUNS/.{run}.lock`` while it works on a run, so several invocations on one machine may
share a runs directory (say, one per seed): each skips the runs another holds and waits for them
at the end. The operating system drops the lock of a killed process.

``--engine ray`` makes each run (train, then evaluate) and each adaptive deployment a Ray task
of one CPU (and one GPU under ``--device cuda``), on the cluster at ``--ray-address`` or on a
Ray instance started here with ``--jobs`` CPUs; the runs directory and the dataset must then be
on a filesystem every node sees (docs/distributed.md). This process writes the report.

The package, one job per module: the grid's configuration (:mod:`~learning.experiments.config`),
its plan (:mod:`~learning.experiments.plan`), one run (:mod:`~learning.experiments.run`), the
time-left estimate (:mod:`~learning.experiments.timing`), the deployments
(:mod:`~learning.experiments.deploy`), the grid's loop (:mod:`~learning.experiments.grid`) and
the command line (:mod:`~learning.experiments.cli`). Their public names are imported here on
first use (PEP 562), so that ``python -m learning.experiments`` can say in one line that the
``learning`` extra is missing.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from doors.lazy import lazy_getattr

if TYPE_CHECKING:
    from learning.experiments.cli import (
        PROG,
        build_parser,
        main,
        parse_arguments,
        plan_experiment,
        train_options,
    )
    from learning.experiments.config import (
        ADAPT_FIELDS,
        DEFAULT_FRACTIONS,
        DEFAULT_IMAGES_PER_DOOR,
        DEFAULT_SEEDS,
        DEMO,
        DEMO_GENERATE,
        GRID_FIELDS,
        GRID_FLAGS,
        PAPER,
        SHARED_FIELDS,
        GridConfig,
        RunSpec,
    )
    from learning.experiments.deploy import Deployment, adapt_file, adapt_one, deploy_planned
    from learning.experiments.grid import Experiment, grid_engine, run_experiment, run_grid
    from learning.experiments.plan import (
        check_runs_dir,
        frontend_dir,
        frontend_store,
        phase_cache_dir,
        plan_grid,
        run_status,
        train_config,
    )
    from learning.experiments.run import (
        RunSteps,
        prepare_frontend_store,
        run_lock,
        run_one,
        train_frontend,
        train_run,
    )
    from learning.experiments.timing import run_seconds, time_left

__all__ = [
    "ADAPT_FIELDS",
    "DEFAULT_FRACTIONS",
    "DEFAULT_IMAGES_PER_DOOR",
    "DEFAULT_SEEDS",
    "DEMO",
    "DEMO_GENERATE",
    "Deployment",
    "Experiment",
    "GRID_FIELDS",
    "GRID_FLAGS",
    "GridConfig",
    "PAPER",
    "PROG",
    "RunSpec",
    "RunSteps",
    "SHARED_FIELDS",
    "adapt_file",
    "adapt_one",
    "build_parser",
    "check_runs_dir",
    "deploy_planned",
    "frontend_dir",
    "frontend_store",
    "grid_engine",
    "main",
    "parse_arguments",
    "phase_cache_dir",
    "plan_experiment",
    "plan_grid",
    "prepare_frontend_store",
    "run_experiment",
    "run_grid",
    "run_lock",
    "run_one",
    "run_seconds",
    "run_status",
    "time_left",
    "train_config",
    "train_frontend",
    "train_options",
    "train_run",
]

_LAZY = {
    "ADAPT_FIELDS": "learning.experiments.config",
    "DEFAULT_FRACTIONS": "learning.experiments.config",
    "DEFAULT_IMAGES_PER_DOOR": "learning.experiments.config",
    "DEFAULT_SEEDS": "learning.experiments.config",
    "DEMO": "learning.experiments.config",
    "DEMO_GENERATE": "learning.experiments.config",
    "GRID_FIELDS": "learning.experiments.config",
    "GRID_FLAGS": "learning.experiments.config",
    "PAPER": "learning.experiments.config",
    "SHARED_FIELDS": "learning.experiments.config",
    "GridConfig": "learning.experiments.config",
    "RunSpec": "learning.experiments.config",
    "check_runs_dir": "learning.experiments.plan",
    "frontend_dir": "learning.experiments.plan",
    "frontend_store": "learning.experiments.plan",
    "phase_cache_dir": "learning.experiments.plan",
    "plan_grid": "learning.experiments.plan",
    "run_status": "learning.experiments.plan",
    "train_config": "learning.experiments.plan",
    "RunSteps": "learning.experiments.run",
    "prepare_frontend_store": "learning.experiments.run",
    "run_lock": "learning.experiments.run",
    "run_one": "learning.experiments.run",
    "train_frontend": "learning.experiments.run",
    "train_run": "learning.experiments.run",
    "run_seconds": "learning.experiments.timing",
    "time_left": "learning.experiments.timing",
    "Deployment": "learning.experiments.deploy",
    "adapt_file": "learning.experiments.deploy",
    "adapt_one": "learning.experiments.deploy",
    "deploy_planned": "learning.experiments.deploy",
    "Experiment": "learning.experiments.grid",
    "grid_engine": "learning.experiments.grid",
    "run_experiment": "learning.experiments.grid",
    "run_grid": "learning.experiments.grid",
    "PROG": "learning.experiments.cli",
    "build_parser": "learning.experiments.cli",
    "main": "learning.experiments.cli",
    "parse_arguments": "learning.experiments.cli",
    "plan_experiment": "learning.experiments.cli",
    "train_options": "learning.experiments.cli",
}

__getattr__ = lazy_getattr(__name__, _LAZY)
