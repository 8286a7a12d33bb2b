"""The Ray engine (doors.engine) behind doors.generate and learning.experiments.

One local Ray instance (2 CPUs) serves the whole file, and is stopped after it. Its workers
run ``install_fakes`` at start: the grid's training and evaluation become the fakes below
(which log to files in the runs directory what they were asked, from which process, with which
resources), and a door block named by a file in the faults directory fails (raises, or kills
its worker once).
"""

from __future__ import annotations

import json
import os
import signal
import sys
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
import zarr
from learning_fakes import fake_metrics, fake_summary, write_store

import doors.data.generation as gen
from doors import engine as engines
from doors.generate import main as generate_main
from learning import adapt, evaluate
from learning import experiments as ex
from learning.experiments import grid as experiment_grid
from learning.experiments import run as experiment_run
from learning.registry import grid_models

TESTS = Path(__file__).resolve().parent
FAULTS = "DOORS_TEST_FAULTS"
"""The environment variable naming the faults directory in the workers."""
TINY_ARGS = "--n 5 --n-test 2 --images 2 --actions 3 --candidates 4 --resolution 32"
"""The flags of conftest.py's ``rendered_config``, whose ``rendered_store`` Ray's must equal."""
TINY_ARGS = [*TINY_ARGS.split(), "--block-size", "2", "--seed", "7", "--no-progress"]


# What the Ray workers run ----------------------------------------------------------------------
def install_fakes() -> None:
    """Worker setup hook: fake training, evaluation and adaptation; faulty door blocks."""
    # the steps go to the workers by name: these replace the names they are found by
    experiment_run.train_run = fake_train
    evaluate.evaluate_run = fake_evaluate
    evaluate.plot_curves = lambda metrics, path: None
    adapt.adapt_run_dir = fake_adapt
    real_block = gen.generate_block

    def faulty_block(config, split, start, stop):
        fault = Path(os.environ[FAULTS]) / f"{split}-{start}"
        if fault.exists():
            log(fault.with_suffix(".attempts"), "attempt")
            if fault.read_text() == "crash once":
                fault.unlink()
                os._exit(1)  # the worker dies mid-task
            raise RuntimeError(f"injected fault in {split} doors {start}..{stop}")
        return real_block(config, split, start, stop)

    gen.generate_block = faulty_block


def log(path: Path, line: str) -> None:
    with open(path, "a") as handle:  # one short appended write: whole lines from any process
        handle.write(line + "\n")


def task_line(name: str, *words: str) -> str:
    import ray

    cpus = ray.get_runtime_context().get_assigned_resources().get("CPU", 0)
    return " ".join([name, f"pid={os.getpid()}", f"cpus={cpus:g}", *words])


def fake_train(cfg, resume: bool, progress: bool) -> None:
    """As tests/learning/test_experiments.py's FakeTraining; waits while ``RUNS/hold`` exists."""
    run = Path(cfg.out)
    run.mkdir(parents=True, exist_ok=True)
    (run / "last.pt").write_text("checkpoint")
    log(run.parent / "trained.log", task_line(run.name, *(["--resume"] if resume else [])))
    deadline = time.monotonic() + 120
    while (run.parent / "hold").exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    summary = fake_summary(cfg.model, cfg.labeled, cfg.seed)
    (run / "summary.json").write_text(json.dumps(summary))


def fake_evaluate(run_dir, data, config):
    run_dir = Path(run_dir)
    log(run_dir.parent / "evaluated.log", task_line(run_dir.name))
    s = json.loads((run_dir / "summary.json").read_text())
    return fake_metrics(s["model"], s["labeled"], s["seed"], config.images_per_door)


def fake_adapt(run_dir, data, target, progress, **options):
    log(Path(run_dir).parent / "adapted.log", task_line(Path(run_dir).name, f"progress={progress}"))
    Path(target).mkdir(parents=True, exist_ok=True)
    (Path(target) / "adapt.json").write_text("{}")


# Fixtures and helpers --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def faults(tmp_path_factory):
    """The local Ray instance of this file (stopped after it); yields the faults directory its
    workers read."""
    ray = pytest.importorskip("ray")
    directory = tmp_path_factory.mktemp("faults")
    env = {
        "PYTHONPATH": os.pathsep.join([str(TESTS.parents[1]), str(TESTS.parent), str(TESTS)]),
        "PYOPENGL_PLATFORM": "egl",
        FAULTS: str(directory),
    }
    ray.init(
        address="local",
        num_cpus=2,
        include_dashboard=False,
        log_to_driver=False,
        logging_level="WARNING",
        runtime_env={"env_vars": env, "worker_process_setup_hook": f"{__name__}.install_fakes"},
    )
    yield directory
    ray.shutdown()


def every_array(path: Path) -> dict[str, np.ndarray]:
    root = zarr.open_group(str(path), mode="r")
    return {
        name: np.asarray(node[:])
        for name, node in root.members(max_depth=None)
        if isinstance(node, zarr.Array)
    }


def assert_identical(a: Path, b: Path) -> None:
    left, right = every_array(a), every_array(b)
    assert left.keys() == right.keys() and "train/block_digest" in left
    for name in left:
        np.testing.assert_array_equal(left[name], right[name], err_msg=name)


def flags(path: Path, split: str) -> list[bool]:
    return zarr.open_group(str(path), mode="r")[f"{split}/block_complete"][:].tolist()


def worker_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"  # a zombie is dead


def lines(path: Path) -> list[str]:
    return path.read_text().splitlines() if path.exists() else []


# The generator ---------------------------------------------------------------------------------
def test_ray_writes_the_same_store_as_local(faults, rendered_store, tmp_path, capsys):
    out = tmp_path / "doors"
    assert generate_main([*TINY_ARGS, "--out", str(out), "--engine", "ray"]) == 0
    assert "store complete" in capsys.readouterr().out
    assert_identical(rendered_store, out)


def test_a_killed_worker_is_retried(rendered_config, faults, rendered_store, tmp_path):
    (faults / "train-2").write_text("crash once")
    summary = gen.generate(
        tmp_path / "doors", rendered_config, workers=2, progress=False, engine="ray"
    )
    assert summary.remaining_blocks == 0 and not (faults / "train-2").exists()
    assert lines(faults / "train-2.attempts") == ["attempt"]
    assert_identical(rendered_store, tmp_path / "doors")


def test_a_failing_block_stops_the_run_in_one_line_and_resume_completes(
    rendered_config, faults, rendered_store, tmp_path, capsys
):
    out = tmp_path / "doors"
    # A driver killed early:
    gen.generate(out, rendered_config, workers=1, max_blocks=1, progress=False)
    (faults / "test-0").write_text("raise")
    try:
        with pytest.raises(SystemExit) as exit_info:
            generate_main([*TINY_ARGS, "--out", str(out), "--engine", "ray", "--resume"])
    finally:
        (faults / "test-0").unlink()
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "test block 0 failed 3 times" in err
    assert "RuntimeError: injected fault in test doors 0..2" in err
    assert len(lines(faults / "test-0.attempts")) == 1 + engines.MAX_RETRIES
    assert flags(out, "train")[0] and flags(out, "test") == [False]
    assert generate_main([*TINY_ARGS, "--out", str(out), "--engine", "ray", "--resume"]) == 0
    assert_identical(rendered_store, out)


def test_ctrl_c_stops_generation_in_one_line_with_status_130(
    faults, rendered_store, tmp_path, monkeypatch, capsys
):
    out = tmp_path / "doors"
    write_block = gen.write_block

    def interrupted(root, config, split, block, arrays, digest):  # Ctrl-C after one block
        write_block(root, config, split, block, arrays, digest)
        raise KeyboardInterrupt

    with monkeypatch.context() as patch:
        patch.setattr(gen, "write_block", interrupted)
        assert generate_main([*TINY_ARGS, "--out", str(out), "--engine", "ray"]) == 130
    assert capsys.readouterr().err.splitlines()[-1] == f"interrupted; complete {out} with --resume"
    assert sum(flags(out, "train") + flags(out, "test")) == 1
    assert generate_main([*TINY_ARGS, "--out", str(out), "--engine", "ray", "--resume"]) == 0
    assert_identical(rendered_store, out)


# The experiment grid ---------------------------------------------------------------------------
@pytest.fixture()
def grid(tmp_path, monkeypatch):
    """``grid(*flags)``: learning.experiments.main under Ray on a fake store (report and
    adaptive-deployment section stubbed in this process); the runs directory is
    ``tmp_path / "report" / "runs"``."""
    store = tmp_path / "data.zarr"
    write_store(store, m=3)
    reports: list[int] = []
    monkeypatch.setattr(experiment_grid, "load_adapt_section", lambda adapt_dir, out: ("", []))
    argv = ["--data", str(store), "--out", str(tmp_path / "report"), "--fractions", "0.1", "0.5"]
    argv += ["--seeds", "0", "1", "--images-per-door", "1", "3", "--engine", "ray"]

    def main(*flags: str) -> int:
        return ex.main([*argv, *flags], write_report=lambda r, out, **kw: reports.append(len(r)))

    main.reports = reports
    return main


def test_grid_on_ray_skips_complete_runs_and_resumes_interrupted_ones(faults, grid, tmp_path):
    runs = tmp_path / "report" / "runs"
    assert grid("--adapt-models", "ssnp", "np") == 0
    n_runs = len(grid_models()) * 2 * 2 + 2  # the ablation: the first seed
    trained, evaluated = lines(runs / "trained.log"), lines(runs / "evaluated.log")
    assert len(trained) == n_runs and len(evaluated) == n_runs
    assert all(f"pid={os.getpid()} " not in line for line in trained + evaluated)
    assert all(" cpus=1" in line for line in trained + evaluated)  # a task of one CPU each
    adapted = lines(runs / "adapted.log")
    assert sorted(a.split()[0] for a in adapted) == ["np_k0.1_s0_m3", "ssnp_k0.1_s0_m3"]
    assert all("progress=False" in a for a in adapted)

    assert grid("--adapt-models", "ssnp", "np") == 0  # nothing finished is redone
    assert len(lines(runs / "trained.log")) == n_runs and len(lines(runs / "adapted.log")) == 2

    (runs / "np_k0.5_s1_m3" / "summary.json").unlink()  # killed during training
    (runs / "np_k0.5_s1_m3" / "metrics.json").unlink()
    (runs / "ssnp_k0.1_s0_m1" / "metrics.json").unlink()  # killed during evaluation
    assert grid("--adapt-models") == 0
    again = lines(runs / "trained.log")[n_runs:]
    assert len(again) == 1 and again[0].startswith("np_k0.5_s1_m3 ") and "--resume" in again[0]
    evaluated = sorted(e.split()[0] for e in lines(runs / "evaluated.log")[n_runs:])
    assert evaluated == ["np_k0.5_s1_m3", "ssnp_k0.1_s0_m1"]
    assert grid.reports == [n_runs] * 3


def test_grid_on_ray_waits_at_the_end_for_a_run_another_process_holds(faults, tmp_path):
    store = tmp_path / "data.zarr"
    write_store(store, m=3)
    runs = tmp_path / "runs"
    runs.mkdir()
    specs = ex.plan_grid(["np", "ns"], [0.5], [0], [3], stored_images=3)
    held = threading.Event()

    def other_process():  # holds the first run until the grid has done the other, then does it
        with ex.run_lock(runs, specs[0].name, wait=True):
            held.set()
            deadline = time.monotonic() + 60
            while not (runs / specs[1].name / "metrics.json").exists():
                assert time.monotonic() < deadline
                time.sleep(0.05)
            run = runs / specs[0].name
            run.mkdir()
            (run / "summary.json").write_text(json.dumps(fake_summary("np", 0.5, 0)))
            (run / "metrics.json").write_text(json.dumps(fake_metrics("np", 0.5, 0, 3)))

    holder = threading.Thread(target=other_process)
    holder.start()
    held.wait(30)
    engine = ex.grid_engine(2, "ray")
    results = ex.run_grid(specs, store, runs, progress=False, engine=engine)
    holder.join()
    assert [t.split()[0] for t in lines(runs / "trained.log")] == [specs[1].name]
    assert [r.name for r in results] == [s.name for s in specs]


@pytest.mark.xfail(
    reason="in the whole suite (not alone, not after either half of the earlier files) the "
    "grid's main thread does not see Ctrl-C for the fake run's 120 s hold since 2026-12-21; "
    "root cause open (see the closing note of that day)",
    strict=False,
)
def test_ctrl_c_stops_the_grid_in_one_line_and_the_run_resumes(faults, grid, tmp_path, capsys):
    runs = tmp_path / "report" / "runs"
    runs.mkdir(parents=True)
    (runs / "hold").touch()  # the fake training waits while this exists

    returned = threading.Event()

    def press_ctrl_c():
        # Only once the fake training has started (a Ray worker can take a minute to start on
        # a loaded machine; pressing earlier tests nothing). On a loaded machine a press was
        # seen to go unnoticed: press again if the grid has not stopped 20 s later.
        deadline = time.monotonic() + 300
        while not lines(runs / "trained.log") and time.monotonic() < deadline:
            time.sleep(0.05)
        for _ in range(2):
            os.kill(os.getpid(), signal.SIGINT)
            if returned.wait(20):
                return

    one_run = ["--models", "np", "--fractions", "0.1", "--seeds", "0", "--images-per-door", "3"]
    # A CLI process starts with Python's own SIGINT handler; in this long-lived pytest process a
    # library an earlier test ran may have put another in its place (the suspected cause of the
    # xfail above): give the grid what a fresh process has, and say what was there.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    if previous is not signal.default_int_handler:
        warnings.warn(f"SIGINT handler before the test: {previous!r}", stacklevel=1)
    threading.Thread(target=press_ctrl_c, daemon=True).start()
    try:
        status = grid(*one_run, "--adapt-models")
    finally:
        returned.set()
        signal.signal(signal.SIGINT, previous)
    assert status == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == f"interrupted; run the same command again to resume {runs}"
    started = [run.name for run in runs.iterdir() if run.is_dir()]
    assert started == ["np_k0.1_s0_m3"] and ex.run_status(runs / started[0]) == "interrupted"
    worker = int(lines(runs / "trained.log")[0].split()[1].removeprefix("pid="))
    deadline = time.monotonic() + 30
    while worker_alive(worker):  # the cancelled task's worker is killed (Ray does it shortly)
        assert time.monotonic() < deadline, "the interrupted run's worker was not killed"
        time.sleep(0.05)
    (runs / "hold").unlink()
    assert grid(*one_run, "--adapt-models") == 0
    resumed = [t.split()[0] for t in lines(runs / "trained.log") if "--resume" in t]
    assert resumed == started and grid.reports == [1]


# Without Ray, and the flags --------------------------------------------------------------------
@pytest.mark.parametrize("cli", ["generate", "experiments"])
def test_engine_ray_without_ray_is_a_one_line_error_naming_the_extra(
    cli, tmp_path, monkeypatch, capsys
):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray fails
    store = tmp_path / "data.zarr"
    write_store(store, m=3)
    out = tmp_path / "out"
    main, argv = {
        "generate": (generate_main, [*TINY_ARGS, "--out", str(out)]),
        "experiments": (ex.main, ["--data", str(store), "--out", str(out)]),
    }[cli]
    with pytest.raises(SystemExit) as exit_info:
        main([*argv, "--engine", "ray"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install 'ssnp-doors[ray]'" in err
    with pytest.raises(SystemExit) as exit_info:
        main([*argv, "--ray-address", "10.0.0.1:6379"])
    assert exit_info.value.code == 2 and "needs --engine ray" in capsys.readouterr().err
    assert not out.exists()


def test_grid_tasks_ask_for_a_gpu_under_device_cuda_and_none_is_refused(faults, grid, capsys):
    assert ex.grid_engine(2, "ray", device="cuda").resources == {"num_cpus": 1, "num_gpus": 1}
    assert ex.grid_engine(2, "ray", device="auto").resources == {"num_cpus": 1, "num_gpus": 0}
    assert grid("--device", "cuda", "--adapt-models") == 2  # this instance has no GPU
    last = capsys.readouterr().err.strip().splitlines()[-1]  # after the progress bar
    prog = "python -m learning.experiments"
    assert last == f"{prog}: error: each task needs 1 GPU, the Ray cluster has 0"
