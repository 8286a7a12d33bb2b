"""One run of the grid brought to ``complete``: trained (or resumed), then evaluated, under a lock
that lets several processes share a runs directory (:func:`run_one`), by the steps of
:class:`RunSteps`."""

from __future__ import annotations

import fcntl
import json
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from doors.atomic import write_json
from doors.errors import DatasetError
from learning import evaluate
from learning.config import TrainConfig
from learning.errors import LearningError, RunFailed
from learning.experiments.config import RunSpec
from learning.experiments.plan import frontend_store, run_status, train_config
from learning.registry import info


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

    Returns None, doing nothing, when another process holds the run, or is training the
    front-end it needs, and ``wait`` is False.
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
            # trained once per seed, by whichever run needs it first; a run whose front-end
            # another process is training is left for later like a held run, so that the
            # next worker trains the next seed's front-end instead of waiting for this one
            if info(spec.model).frontend:
                with run_lock(runs_dir, f"frontend_s{spec.seed}", wait) as frontend_held:
                    if not frontend_held:
                        return None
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
