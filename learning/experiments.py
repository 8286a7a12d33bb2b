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
"""

from __future__ import annotations

import argparse
import fcntl
import json
import os
import shlex
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, fields, replace
from functools import partial
from pathlib import Path
from typing import Any

from doors import engine as engines
from doors.atomic import write_json
from doors.cli import ArgumentParser, needs_extra, reports_errors, run_cli
from doors.config_flags import add_flags, flag_message, given_values
from doors.errors import DatasetError, EngineError
from learning.errors import ConfigError, ExperimentError, LearningError, RunFailed
from learning.registry import adapting_models, grid_models, info, main_model, models

with needs_extra(__name__, "learning"):  # without it, python -m learning.experiments says so
    from tqdm import tqdm

    from doors.data.store import array_shape, open_test_split
    from learning import adapt, evaluate, report
    from learning.config import DEFAULT_FINETUNE_EPOCHS, TrainConfig, override
    from learning.report.adapt import load_adapt_section

PROG = "python -m learning.experiments"
DEFAULT_FRACTIONS = (0.1, 0.25, 0.5)
DEFAULT_SEEDS = (0, 1, 2)
DEFAULT_IMAGES_PER_DOOR = (1, 2, 5, 10)
GRID_FIELDS = ("model", "data", "labeled", "seed", "out", "images_per_door", "phase_cache")
"""The TrainConfig fields each run's place in the grid sets."""
SHARED_FIELDS = ("epochs", "max_doors", "batch_size", "device")
"""The TrainConfig fields that have flags of their own here (learning.train's), for every run."""
GRID_FLAGS = (
    "data",
    "out",
    "runs_dir",
    "models",
    "fractions",
    "seeds",
    "images_per_door",
    "ablation_seeds",
    "jobs",
)
"""The GridConfig fields whose flags come first in ``--help``; the others sit with the flags
of the command they concern."""
ADAPT_FIELDS = ("steps", "cap")
"""The AdaptConfig fields that have flags here (``--adapt-steps``, ``--adapt-cap``); the others
are learning.adapt's defaults."""
DEMO_GENERATE = "python -m doors.generate --n 1000 --n-test 50 --resolution 32 --out data/demo"
"""The demo's dataset (``make demo`` runs it first); 32 pixels is what the models see anyway."""


@dataclass(frozen=True)
class GridConfig:
    """What the grid runs: the flags of ``python -m learning.experiments`` that are its own
    (``--field-name``). The fields it passes on are the other commands' configurations':
    ``TrainConfig`` (``--epochs``, ``--max-doors``, ``--batch-size``, ``--device``,
    ``--train-args``), ``EvaluateConfig`` and ``AdaptConfig`` (``--adapt-steps``,
    ``--adapt-cap``). :data:`PAPER` and :data:`DEMO` are the named configurations."""

    data: str = "data/doors"
    """Dataset store."""
    out: str = "reports/paper"
    """Report directory."""
    runs_dir: str | None = None
    """Where the runs live; None: OUT/runs."""
    models: tuple[str, ...] | None = None
    """Models of the main grid; None: the registry's grid (learning.registry.grid_models). The
    -geo models need a 64 px store; they and their geometry front-end (trained once per seed,
    into RUNS/frontend_s{seed}) train on DATA's doors in the varied look, which the grid
    generates beside DATA as DATA_varied (``frontend_store``), and are evaluated on DATA."""
    fractions: tuple[float, ...] = DEFAULT_FRACTIONS
    """Labeled fractions of the training doors."""
    seeds: tuple[int, ...] = DEFAULT_SEEDS
    """Seeds of the main grid."""
    images_per_door: tuple[int, ...] = DEFAULT_IMAGES_PER_DOOR
    """SSNP ablation values; the largest the dataset stores is the main grid's."""
    ablation_seeds: tuple[int, ...] | None = None
    """Seeds of the ablation's runs; None: the first of the seeds (its bands are then over
    test doors, as the appendix's figure)."""
    jobs: int = 1
    """Runs trained at once, each in its own process with cores/JOBS torch threads (what two
    jobs gain on a 2-core CPU: docs/benchmarks.md)."""
    epoch_scale: float | None = None
    """Scale each model's default epochs (and the NS finetuning's) by S, keeping their ratios:
    the quick-run knob; None: the defaults. A scaled model trains for its scaled
    ``ModelInfo.epochs`` at every fraction, the SSNP too (its default without a scale is a step
    budget, ``ModelInfo.budget_fraction``). The demo scales by 1: every model at its fixed
    epochs, the SSNP at 12."""
    max_test_doors: int | None = None
    """Evaluate on the first N test doors; None: all."""
    adapt_models: tuple[str, ...] | None = None
    """Models whose lowest-fraction, first-seed run runs learning.adapt (the flag with no
    model: none); None: those of the registry's grid that adapt."""
    adapt_doors: int | None = None
    """Adapt on the first N test doors; None: all."""

    def __post_init__(self) -> None:
        for f in self.fractions:
            if not 0.0 < f <= 1.0:
                raise ConfigError(f"fractions must lie in (0, 1], got {f:g}")
        if any(s < 0 for s in (*self.seeds, *(self.ablation_seeds or ()))):
            raise ConfigError("seeds must be non-negative")
        if any(m < 1 for m in self.images_per_door):
            raise ConfigError("images_per_door values must be positive")
        for name in ("jobs", "max_test_doors", "adapt_doors"):
            value = getattr(self, name)
            if value is not None and value < 1:
                raise ConfigError(f"{name} must be positive, got {value}")
        if self.epoch_scale is not None and self.epoch_scale <= 0:
            raise ConfigError(f"epoch_scale must be positive, got {self.epoch_scale:g}")

    def main_models(self) -> tuple[str, ...]:
        """The models of the main grid (:attr:`models`, or the registry's grid)."""
        return tuple(grid_models()) if self.models is None else self.models

    def deployed_models(self) -> tuple[str, ...]:
        """The main grid's models the grid deploys (:attr:`adapt_models`, or those of the
        registry's grid that adapt)."""
        chosen = self.adapt_models
        if chosen is None:
            chosen = tuple(m for m in adapting_models() if m in grid_models())
        return tuple(m for m in chosen if m in self.main_models())

    def changes(self) -> dict[str, Any]:
        """The fields that differ from the defaults (:data:`PAPER`): field -> value."""
        return {
            f.name: getattr(self, f.name)
            for f in fields(self)
            if getattr(self, f.name) != getattr(PAPER, f.name)
        }


PAPER = GridConfig()
"""The paper's grid: every model, fraction and seed, at the models' default epochs."""
DEMO = GridConfig(
    data="data/demo",
    out="reports/demo",
    fractions=(0.1, 0.5),
    seeds=(0,),
    images_per_door=(1, 10),
    epoch_scale=1.0,
    adapt_doors=20,
)
"""``--demo``: the whole pipeline, every model at its default epochs on 1000 doors
(:data:`DEMO_GENERATE`), in minutes on a 2-core CPU (docs/benchmarks.md); flags given with it
override its values."""


@dataclass(frozen=True)
class RunSpec:
    """One training run of the grid."""

    model: str
    labeled: float
    seed: int
    images_per_door: int

    @property
    def name(self) -> str:
        return f"{self.model}_k{self.labeled:g}_s{self.seed}_m{self.images_per_door}"

    @classmethod
    def from_name(cls, name: str) -> RunSpec:
        """Inverse of :attr:`name`."""
        model, fraction, seed, images = name.split("_")
        return cls(model, float(fraction[1:]), int(seed[1:]), int(images[1:]))


def plan_grid(
    models: Sequence[str],
    fractions: Sequence[float],
    seeds: Sequence[int],
    images_per_door: Sequence[int],
    stored_images: int,
    ablation_seeds: Sequence[int] | None = None,
) -> list[RunSpec]:
    """The main grid at ``stored_images``, then the SSNP ablation at the smaller values, with
    ``ablation_seeds`` (default: all of ``seeds``).

    An ablation value equal to ``stored_images`` is the main SSNP run itself.
    """
    main = [
        RunSpec(model, f, seed, stored_images)
        for f in fractions
        for seed in seeds
        for model in models
    ]
    ablation = [
        RunSpec(main_model(), f, seed, m)
        for m in sorted(set(images_per_door) - {stored_images})
        for f in fractions
        for seed in (seeds if ablation_seeds is None else ablation_seeds)
    ]
    return main + ablation


def run_status(run_dir: Path) -> str:
    """``complete``, ``trained`` (needs evaluating), ``interrupted`` (resume) or ``new``.

    Any started run without ``summary.json`` is resumed: ``learning.train --resume`` continues
    from ``last.pt``, or starts afresh in the directory when it was killed before one.
    """
    if (run_dir / "summary.json").exists():
        return "complete" if (run_dir / "metrics.json").exists() else "trained"
    return "interrupted" if run_dir.exists() else "new"


def train_config(spec: RunSpec, data: Path, run_dir: Path, values: dict[str, Any]) -> TrainConfig:
    """The configuration of one run: the grid's fields, then the model's options ``values``
    (config field -> value, as :func:`train_options` gives them)."""
    reads_frontend = info(spec.model).frontend
    grid = TrainConfig(
        model=spec.model,
        # the -geo models learn from the varied look, their front-end's; all are evaluated on data
        data=str(frontend_store(data) if reads_frontend else data),
        labeled=spec.labeled,
        seed=spec.seed,
        out=str(run_dir),
        images_per_door=spec.images_per_door,
        frontend=str(frontend_dir(run_dir.parent, spec.seed)) if reads_frontend else None,
        # one pretraining per seed, whatever the fraction (learning.phase_cache)
        phase_cache=str(phase_cache_dir(run_dir.parent)) if info(spec.model).pretrains else None,
    )
    return override(grid, values)


def phase_cache_dir(runs_dir: Path) -> Path:
    """Where the grid keeps the label-free phases its runs share (``TrainConfig.phase_cache``)."""
    return runs_dir / "phases"


def frontend_dir(runs_dir: Path, seed: int) -> Path:
    """Where the grid keeps the geometry front-end of ``seed``: one per seed, shared by every
    model that reads it (``ModelInfo.frontend``) at every fraction."""
    return runs_dir / f"frontend_s{seed}"


def frontend_store(data: Path) -> Path:
    """The store the grid's geometry front-ends and -geo models train on: ``data``'s doors in
    the varied look (``--appearance varied``, docs/dataset.md), beside it as ``{data}_varied``.
    They are evaluated and deployed on ``data``'s test doors, as every model; the paper's models
    never see this store."""
    return data.with_name(f"{data.name}_varied")


def prepare_frontend_store(data: Path, progress: bool) -> Path:
    """Generate (or complete, or find complete) :func:`frontend_store` of ``data``: ``data``'s
    generator configuration with the varied look. Raises DatasetError for an unreadable
    ``data`` or a store there of other doors."""
    from doors.data.generation import generate
    from doors.data.store import open_store, read_config

    config = read_config(open_store(data))
    varied = replace(config, appearance="varied")
    path = frontend_store(data)
    if path.exists() and not read_config(open_store(path)).same_doors(varied):
        raise DatasetError(f"{path} holds other doors than {data}: move it away")
    if progress:
        print(f"the front-ends' store: {path} ({data}'s doors in the varied look)")
    generate(path, varied, resume=path.exists(), progress=progress)
    return path


def train_frontend(data: Path, seed: int, out: Path, progress: bool) -> None:
    """Train (or finish, or find complete) the geometry front-end of ``seed`` on the store
    ``data`` (the grid passes :func:`frontend_store`) in ``out`` (``learning.frontend`` at its
    defaults)."""
    from learning.frontend.train import FrontEndConfig
    from learning.frontend.train import train_frontend as train

    train(FrontEndConfig(data=str(data), seed=seed, out=str(out)), resume=True, progress=progress)


def train_run(cfg: TrainConfig, resume: bool, progress: bool) -> None:
    """Train one run in this process (``learning.train.train``)."""
    from learning import train

    train.train(cfg, resume=resume, progress=progress)


@dataclass(frozen=True)
class Deployment:
    """How the grid deploys its adapting runs (``--adapt-models``) after training them."""

    config: adapt.AdaptConfig = adapt.DEFAULTS
    """``learning.adapt``'s configuration (``--adapt-steps``, ``--adapt-cap``)."""
    max_doors: int | None = None
    """Deploy on the first N test doors; None: all (``--adapt-doors``)."""


@dataclass(frozen=True)
class RunSteps:
    """What the grid does with each run, where the run is worked on: the real steps by default.

    A caller (a test) may pass others; where runs go to other processes (``--jobs``, Ray),
    each must be a function those processes can import by name, or a partial of one."""

    train_run: Callable[[TrainConfig, bool, bool], None] = train_run
    """``train_run(cfg, resume, progress)``: train one run in this process."""
    prepare_frontend_store: Callable[[Path, bool], Path] = prepare_frontend_store
    """``prepare_frontend_store(data, progress)``: make sure the front-ends' store exists,
    before any run (:func:`frontend_store`)."""
    train_frontend: Callable[[Path, int, Path, bool], None] = train_frontend
    """``train_frontend(store, seed, out, progress)``: make sure the seed's front-end exists,
    trained on ``store``."""
    evaluate_run: Callable[..., dict[str, Any]] = evaluate.evaluate_run
    """``evaluate_run(run_dir, data, config: EvaluateConfig) -> metrics``."""
    plot_curves: Callable[[dict[str, Any], Path], None] = evaluate.plot_curves
    """``plot_curves(metrics, path)``: one run's figure."""


def check_runs_dir(runs_dir: Path, record: dict[str, Any]) -> None:
    """Refuse a runs directory made for another dataset or other training options."""
    path = runs_dir / "grid.json"
    record = json.loads(json.dumps(record))  # as it is stored: tuples become lists
    if path.exists():
        previous = json.loads(path.read_text())
        if previous != record:
            raise ExperimentError(
                f"{runs_dir} holds runs made with {previous}, not {record}; "
                "choose another --out or --runs-dir"
            )
    else:
        write_json(path, record)


@contextmanager
def run_lock(runs_dir: Path, name: str, wait: bool) -> Iterator[bool]:
    """Hold ``RUNS/.{name}.lock``; yields False, holding nothing, if another process holds it
    and ``wait`` is False."""
    with open(runs_dir / f".{name}.lock", "a") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
        except BlockingIOError:
            yield False
            return
        try:
            yield True
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def run_one(
    spec: RunSpec,
    data: Path,
    runs_dir: Path,
    options: dict[str, dict[str, Any]],
    eval_config: evaluate.EvaluateConfig,
    wait: bool = True,
    quiet: bool = False,
    steps: RunSteps | None = None,
) -> dict[str, Any] | None:
    """Bring one run to ``complete`` (train or resume, then evaluate); returns its metrics.

    Returns None, doing nothing, when another process holds the run and ``wait`` is False.
    ``quiet`` hides the training progress bar; ``steps`` default to the real ones.
    """
    steps = steps or RunSteps()
    run_dir = runs_dir / spec.name
    with run_lock(runs_dir, spec.name, wait) as held:
        if not held:
            return None
        status = run_status(run_dir)
        if status in ("new", "interrupted"):
            cfg = train_config(spec, data, run_dir, options.get(spec.model, {}))
            if info(spec.model).frontend:  # trained once per seed, whichever run needs it first
                with run_lock(runs_dir, f"frontend_s{spec.seed}", wait=True):
                    frontend = Path(cfg.run_frontend)
                    steps.train_frontend(Path(cfg.data), spec.seed, frontend, not quiet)
            try:
                steps.train_run(cfg, status == "interrupted", not quiet)
            except LearningError as exc:  # a DatasetError (a damaged store) goes up as it is
                raise RunFailed(f"training {spec.name} failed: {exc}") from exc
            if not (run_dir / "summary.json").exists():
                raise RunFailed(f"training {spec.name} wrote no summary.json into {run_dir}")
        if status != "complete":
            metrics = steps.evaluate_run(
                run_dir, data, replace(eval_config, images_per_door=spec.images_per_door)
            )
            write_json(run_dir / "metrics.json", metrics)
            steps.plot_curves(metrics, run_dir / "curves.png")
    return json.loads((run_dir / "metrics.json").read_text())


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


def run_seconds(run_dir: Path) -> float:
    """An evaluated run's training plus evaluation time [s] (``summary.json``'s
    ``train_seconds``, ``metrics.json``'s ``eval_seconds``)."""
    summary = json.loads((run_dir / "summary.json").read_text())
    metrics = json.loads((run_dir / "metrics.json").read_text())
    return summary["train_seconds"] + metrics["eval_seconds"]


def time_left(
    pending: Sequence[RunSpec], finished: dict[RunSpec, float], workers: int
) -> float | None:
    """About how long the ``pending`` runs take on ``workers`` workers [s]: each at the mean
    time of the ``finished`` runs (spec -> seconds) most like it (the same model, fraction and
    images per door; else the same model and images; else the same model; else any), the sum
    shared evenly; None before any run has finished."""
    if not finished:
        return None
    alike: dict[tuple, list[float]] = {}
    for spec, seconds in finished.items():
        for key in _likeness(spec):
            alike.setdefault(key, []).append(seconds)

    def estimate(spec: RunSpec) -> float:
        times = next(alike[key] for key in _likeness(spec) if key in alike)
        return sum(times) / len(times)

    return sum(estimate(spec) for spec in pending) / max(1, workers)


def _likeness(spec: RunSpec) -> tuple[tuple, ...]:
    """The keys a run is compared by, the most alike first."""
    return (
        (spec.model, spec.labeled, spec.images_per_door),
        (spec.model, spec.images_per_door),
        (spec.model,),
        (),
    )


def _minutes(seconds: float | None) -> str:
    return "" if seconds is None else f"about {max(1, round(seconds / 60))} min left"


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
) -> list[report.RunResult]:
    """Complete every run of ``specs`` (skipping complete ones); their results, in order.

    ``options`` are each model's configuration fields (:func:`train_options`); ``jobs`` runs
    are worked on at once, in as many processes, or on ``engine`` if given. Runs another
    process holds are left to the end, then waited for. ``steps``: :func:`run_one`'s. The bar
    says about how long is left (:func:`time_left`, from the runs finished so far).
    """
    runs_dir.mkdir(parents=True, exist_ok=True)
    engine = engine or grid_engine(jobs)
    steps = steps or RunSteps()  # made here: the workers get these functions, by name
    bar = tqdm(total=len(specs), desc="grid", unit="run", disable=not progress)
    finished: dict[RunSpec, float] = {}
    workers = 1 if engine.in_process else engine.workers

    def left() -> str:
        return _minutes(time_left([s for s in specs if s not in finished], finished, workers))

    def serial(work, pending):  # the bar names the run being worked on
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


def adapt_runs(
    specs: Sequence[RunSpec],
    data: Path,
    runs_dir: Path,
    out: Path,
    deployment: Deployment,
    engine: engines.Engine | None = None,
) -> None:
    """Run the adaptive deployment loop on each run of ``specs`` unless its outputs exist: one
    after the other in this process, or on ``engine``."""
    engine = engine or engines.LocalEngine()
    todo = [spec for spec in specs if not (out / "adapt" / spec.name / "adapt.json").exists()]
    work = partial(
        adapt_one,
        data=data,
        runs_dir=runs_dir,
        out=out,
        deployment=deployment,
        progress=engine.in_process,
    )
    with engine:
        for _ in engine.map_unordered(work, todo, lambda spec: f"adapting {spec.name}"):
            pass


def adapt_one(
    spec: RunSpec, data: Path, runs_dir: Path, out: Path, deployment: Deployment, progress: bool
) -> None:
    """The adaptive deployment loop on one run, into ``OUT/adapt/{run}``."""
    adapt.adapt_run_dir(
        runs_dir / spec.name,
        data,
        out / "adapt" / spec.name,
        config=deployment.config,
        max_doors=deployment.max_doors,
        progress=progress,
    )


def _words(value: Any) -> str:
    return " ".join(map(str, value)) if isinstance(value, tuple) else str(value)


def build_parser() -> ArgumentParser:
    from learning import train

    parser = ArgumentParser(
        prog=PROG,
        formatter_class=argparse.HelpFormatter,  # the help strings name their defaults
        description="Train and evaluate the paper's grid (skipping complete runs), run the "
        "adaptive deployment loop, and write report.md, summary.json and the figures.",
    )
    parser.add_argument(
        "--demo",
        action="store_true",
        help="the demo's configuration (flags override): "
        + ", ".join(f"--{k.replace('_', '-')} {_words(v)}" for k, v in DEMO.changes().items())
        + f", on the store of `{DEMO_GENERATE}`",
    )
    grid = GridConfig()
    described = {
        "models": str(list(grid.main_models())),
        "adapt_models": str(list(grid.deployed_models())),
        "runs_dir": "OUT/runs",
        "ablation_seeds": "the first of --seeds",
    }
    add_flags(
        parser,
        grid,
        only=GRID_FLAGS,
        choices={"models": models(), "adapt_models": models()},
        described=described,
    )
    engines.add_arguments(parser, "--jobs")
    group = parser.add_argument_group("passed to learning.train (quick runs)")
    length = group.add_mutually_exclusive_group()
    train.config_flags(length, TrainConfig(), only=["epochs"])
    add_flags(length, grid, only=["epoch_scale"])
    train.config_flags(group, TrainConfig(), only=[f for f in SHARED_FIELDS if f != "epochs"])
    group.add_argument(
        "--train-args",
        type=shlex.split,
        default="",
        help="further learning.train options (any TrainConfig or ModelConfig field but the "
        "grid's own), one quoted string",
    )
    ev = parser.add_argument_group("evaluation and adaptation")
    add_flags(
        ev,
        grid,
        only=["max_test_doors", "adapt_models", "adapt_doors"],
        choices={"adapt_models": models()},
        described=described,
        nargs={"adapt_models": "*"},
    )
    add_flags(ev, adapt.DEFAULTS, only=ADAPT_FIELDS, prefix="adapt")
    return parser


def grid_config(parser: ArgumentParser, args: argparse.Namespace) -> GridConfig:
    """The :class:`GridConfig` of the flags given, on :data:`DEMO` under ``--demo`` (else
    :data:`PAPER`); a bad value is the parser's one-line error."""
    base = DEMO if args.demo else PAPER
    given: dict[str, Any] = {  # argparse's lists as the fields' tuples
        name: tuple(value) if isinstance(value, list) else value
        for name, value in given_values(args, GridConfig).items()
    }
    if args.demo and args.epochs is not None:  # an explicit --epochs beats the demo's scale
        given["epoch_scale"] = None
    try:
        return replace(base, **given)
    except ConfigError as exc:
        parser.error(flag_message(exc))


def _validate(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """The shared learning.train flags (TrainConfig checks them only when a run is made)."""
    for flag in ("epochs", "max_doors", "batch_size"):
        value = getattr(args, flag)
        if value is not None and value < 1:
            parser.error(f"--{flag.replace('_', '-')} must be positive, got {value}")


def adapt_config(parser: ArgumentParser, args: argparse.Namespace) -> adapt.AdaptConfig:
    """The :class:`~learning.adapt.AdaptConfig` of the ``--adapt-*`` flags given; a bad value
    is the parser's one-line error."""
    try:
        return adapt.AdaptConfig(**given_values(args, adapt.AdaptConfig, prefix="adapt"))
    except LearningError as exc:
        parser.error(flag_message(exc, prefix="adapt"))


def train_options(args: argparse.Namespace, grid: GridConfig) -> dict[str, dict[str, Any]]:
    """Each model's configuration fields beyond the grid's (field -> value): the scaled
    epochs, then the shared flags and ``--train-args``."""
    from learning import train

    shared = given_values(args, TrainConfig, only=SHARED_FIELDS)
    extra = train.build_parser()
    extra.prog = "python -m learning.experiments --train-args"  # its errors name this flag
    values = train.explicit_values(extra.parse_args(args.train_args))
    grid_set = [name for name in GRID_FIELDS if name in values]
    if grid_set:
        flags = ", ".join(f"--{name.replace('_', '-')}" for name in grid_set)
        extra.fail(f"cannot set {flags}: the grid sets them for each run")
    shared.update(values)
    options = {}
    for model in dict.fromkeys([*grid_models(), *grid.main_models()]):
        scaled = {}
        if grid.epoch_scale is not None:
            scaled["epochs"] = max(1, round(grid.epoch_scale * info(model).epochs))
            if info(model).pretrains:  # a finetuning phase too
                scaled["finetune_epochs"] = max(
                    1, round(grid.epoch_scale * DEFAULT_FINETUNE_EPOCHS)
                )
        options[model] = {**scaled, **shared}
    return options


@dataclass(frozen=True)
class Experiment:
    """What one invocation does, checked (:func:`plan_experiment`): the grid's runs, where they
    live, how each is trained and evaluated, and the adaptive deployments after them."""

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


def parse_arguments(
    parser: ArgumentParser, argv: list[str]
) -> tuple[argparse.Namespace, GridConfig]:
    """The flags and the grid's configuration (:func:`grid_config`); a one-line error (exit
    status 2) for a bad one."""
    args = parser.parse_args(argv)
    grid = grid_config(parser, args)
    _validate(parser, args)
    engines.check_arguments(parser, args)
    return args, grid


def stored_images(parser: ArgumentParser, grid: GridConfig, data: Path) -> int:
    """The images per door the dataset stores; a one-line error if it cannot be read or if
    ``--images-per-door`` asks for more."""
    try:
        stored = array_shape(open_test_split(data), "images")[1]
    except DatasetError as exc:
        demo = grid.data == DEMO.data
        parser.error(f"{exc}; for the demo run `{DEMO_GENERATE}`" if demo else str(exc))
    too_many = [m for m in grid.images_per_door if m > stored]
    if too_many:
        parser.error(f"--images-per-door {too_many} exceed the {stored} images the dataset stores")
    return stored


def plan_experiment(
    parser: ArgumentParser, args: argparse.Namespace, grid: GridConfig, command: str
) -> Experiment:
    """The :class:`Experiment` the grid's configuration and the other flags ask for (one-line
    errors as :func:`stored_images` and :func:`train_options` give them)."""
    # Ray workers may start in another directory; local ones share this one, and the runs'
    # records keep the path as given (no machine's absolute path in committed files).
    data = Path(grid.data).resolve() if args.engine == "ray" else Path(grid.data)
    stored = stored_images(parser, grid, data)
    out = Path(grid.out)
    return Experiment(
        data=data,
        out=out,
        runs_dir=Path(grid.runs_dir) if grid.runs_dir else out / "runs",
        specs=plan_grid(
            grid.main_models(),
            grid.fractions,
            grid.seeds,
            grid.images_per_door,
            stored,
            grid.ablation_seeds or grid.seeds[:1],
        ),
        options=train_options(args, grid),
        eval_config=evaluate.EvaluateConfig(max_doors=grid.max_test_doors),
        adapt_specs=[
            RunSpec(model, min(grid.fractions), grid.seeds[0], stored)
            for model in grid.deployed_models()
        ],
        deployment=Deployment(adapt_config(parser, args), max_doors=grid.adapt_doors),
        command=command,
    )


def run_experiment(
    plan: Experiment,
    engine: engines.Engine,
    steps: RunSteps | None = None,
    write_report: Callable[..., Any] = report.write_report,
    adapt_on_engine: bool = False,
) -> list[report.RunResult]:
    """Complete the grid's runs on ``engine`` (``steps``: :func:`run_one`'s), run the adaptive
    deployments (on ``engine`` too if ``adapt_on_engine``, else here), and write the report
    (``write_report``: :func:`learning.report.write_report`'s signature); the grid's results.

    Raises ExperimentError for a runs directory of another dataset or other options, RunFailed
    when a run fails.
    """
    check_runs_dir(plan.runs_dir, {"data": str(plan.data), "train_options": plan.options})
    if any(info(spec.model).frontend for spec in plan.specs):
        (steps or RunSteps()).prepare_frontend_store(plan.data, True)
    with engine:  # one pool or Ray session for the runs and the adaptive deployments
        results = run_grid(
            plan.specs,
            plan.data,
            plan.runs_dir,
            plan.options,
            plan.eval_config,
            engine=engine,
            steps=steps,
        )
        adapt_runs(
            plan.adapt_specs,
            plan.data,
            plan.runs_dir,
            plan.out,
            plan.deployment,
            engine=engine if adapt_on_engine else None,
        )
    section, numbers = load_adapt_section(plan.out / "adapt", plan.out)
    write_report(
        results, plan.out, adapt_section=section, adapt_summary=numbers, command=plan.command
    )
    return results


# DatasetError: a damaged store; RunFailed and TaskFailed exit with 1, the others with 2
@reports_errors(PROG, LearningError, DatasetError, EngineError)
def main(
    argv: list[str] | None = None,
    steps: RunSteps | None = None,
    write_report: Callable[..., Any] = report.write_report,
) -> int:
    """The command line; returns the exit status: 0, 1 (a run failed), 2 (bad flags or data, a
    runs directory of other options) or 130 (interrupted). ``steps`` and ``write_report``:
    :func:`run_experiment`'s."""
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else argv
    args, grid = parse_arguments(parser, argv)
    plan = plan_experiment(parser, args, grid, f"{PROG} {shlex.join(argv)}")
    engine = grid_engine(grid.jobs, args.engine, args.ray_address, args.device)
    try:
        results = run_experiment(plan, engine, steps, write_report, args.engine == "ray")
    except KeyboardInterrupt:  # finished runs are kept; an interrupted one resumes
        print(f"interrupted; run the same command again to resume {plan.runs_dir}", file=sys.stderr)
        return 130
    print(f"{len(results)} runs; report -> {plan.out / 'report.md'}")
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
