"""The grid runner: it skips complete runs, resumes interrupted ones, trains in parallel."""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from functools import partial
from pathlib import Path

import pytest
import zarr
from _tiny_store import write_store as write_tiny_store
from learning_fakes import fake_metrics, fake_summary, write_store

from doors.config_flags import field_docs
from doors.errors import DatasetError
from learning import experiments as ex
from learning.config import DEFAULT_FINETUNE_EPOCHS, DEVICES, TrainConfig
from learning.errors import TrainingError
from learning.experiments import deploy as deploy_module
from learning.registry import grid_models, info

MODELS = grid_models()


class FakeTraining:
    """Stands in for training, evaluation and the report (the grid's ``steps`` and
    ``write_report``); counts what the grid asks of them."""

    def __init__(self, fail: bool = False):
        self.trained: list[tuple[TrainConfig, bool]] = []  # (configuration, resume)
        self.evaluated: list[str] = []
        self.reported: list[int] = []  # the number of runs of each report
        self.fail = fail
        self.frontends: list[tuple[int, Path]] = []  # (seed, directory) of each front-end step
        self.frontend_stores: list[Path] = []  # the stores front-ends are asked to train on
        self.prepared: list[Path] = []  # the data whose front-end store was prepared
        self.steps = ex.RunSteps(
            train_run=self.train,
            prepare_frontend_store=lambda data, progress: self.prepared.append(data),
            train_frontend=self.train_frontend,
            evaluate_run=self.evaluate,
            plot_curves=lambda metrics, path: None,
        )

    def train_frontend(self, data, seed, out, progress):
        self.frontends.append((seed, Path(out)))
        self.frontend_stores.append(Path(data))
        Path(out).mkdir(parents=True, exist_ok=True)

    def train(self, cfg, resume, progress):
        self.trained.append((cfg, resume))
        if self.fail:
            raise TrainingError("the loss became NaN")
        run = Path(cfg.out)
        run.mkdir(parents=True, exist_ok=True)
        (run / "last.pt").write_text("checkpoint")
        summary = fake_summary(cfg.model, cfg.labeled, cfg.seed)
        (run / "summary.json").write_text(json.dumps(summary))

    def evaluate(self, run_dir, data, config):
        self.evaluated.append(Path(run_dir).name)
        s = json.loads((Path(run_dir) / "summary.json").read_text())
        return fake_metrics(s["model"], s["labeled"], s["seed"], config.images_per_door)

    def report(self, results, out, **options):
        self.reported.append(len(results))

    def main(self, argv: list[str], steps: ex.RunSteps | None = None) -> int:
        """``learning.experiments``' command line with these steps (or ``steps``)."""
        return ex.main(argv, steps=steps or self.steps, write_report=self.report)


def train_in_a_worker(parent: int, cfg: TrainConfig, resume: bool, progress: bool) -> None:
    """The real training step, refusing to run in the process ``parent``."""
    assert os.getpid() != parent, "trained in the parent"
    ex.train_run(cfg, resume, progress)


@contextmanager
def held_elsewhere(runs: Path, name: str) -> Iterator[threading.Event]:
    """``RUNS/.{name}.lock`` held by a thread standing in for another process (flock conflicts
    between open files, even within one process) until the event it yields is set; it is set,
    and the holder joined, on leaving."""
    held, release = threading.Event(), threading.Event()

    def hold():
        with ex.run_lock(runs, name, wait=True):
            held.set()
            release.wait(30)

    holder = threading.Thread(target=hold)
    holder.start()
    held.wait(30)
    try:
        yield release
    finally:
        release.set()
        holder.join()


@pytest.fixture()
def store(tmp_path):
    path = tmp_path / "data.zarr"
    write_store(path, m=3)
    return path


def grid_argv(store, out, *extra):
    return [
        "--data",
        str(store),
        "--out",
        str(out),
        "--fractions",
        "0.1",
        "0.5",
        "--seeds",
        "0",
        "1",
        "--images-per-door",
        "1",
        "3",
        "--adapt-models",
        *extra,
    ]


def test_the_grids_training_flags_are_trainconfig_fields():
    parser, docs = ex.build_parser(), field_docs(TrainConfig)
    for name in ex.SHARED_FIELDS:
        action = parser._option_string_actions["--" + name.replace("_", "-")]
        assert action.help.startswith(docs[name].replace("%", "%%")), name
    assert parser._option_string_actions["--device"].choices == DEVICES


def test_plan_grid_the_first_fraction_then_the_ssnp_ablation_then_the_other_fractions():
    specs = ex.plan_grid(["ssnp", "np", "ns"], [0.1, 0.5], [0, 1], [1, 2, 10], stored_images=10)
    assert len(specs) == 3 * 2 * 2 + 2 * 2 * 2
    assert specs[0].name == "ssnp_k0.1_s0_m10"
    first, ablation, rest = specs[:6], specs[6:14], specs[14:]
    assert {(s.labeled, s.images_per_door) for s in first} == {(0.1, 10)}
    assert {s.model for s in ablation} == {"ssnp"}
    assert {s.images_per_door for s in ablation} == {1, 2}
    assert {(s.labeled, s.images_per_door) for s in rest} == {(0.5, 10)}
    assert [s.model for s in rest[-3:]] == ["ssnp", "np", "ns"]  # the grid ends on the mix
    assert len({s.name for s in specs}) == len(specs)


def test_a_run_name_parses_back_into_its_spec():
    spec = ex.RunSpec("probe", 0.25, 2, 5)
    assert ex.RunSpec.from_name(spec.name) == spec


def test_plan_grid_ablation_seeds_are_their_own():
    specs = ex.plan_grid(["ssnp", "np"], [0.1, 0.5], [0, 1, 2], [1, 10], 10, ablation_seeds=[2])
    ablation = [s for s in specs if s.images_per_door == 1]
    assert [(s.labeled, s.seed, s.images_per_door) for s in ablation] == [(0.1, 2, 1), (0.5, 2, 1)]


def test_the_ablation_runs_the_first_seed_unless_told(store):
    parser = ex.build_parser()
    plan = ex.plan_experiment(parser, *ex.parse_arguments(parser, grid_argv(store, "r")), "cmd")
    assert {s.seed for s in plan.specs if s.images_per_door == 1} == {0}
    argv = grid_argv(store, "r") + ["--ablation-seeds", "0", "1"]
    plan = ex.plan_experiment(parser, *ex.parse_arguments(parser, argv), "cmd")
    assert {s.seed for s in plan.specs if s.images_per_door == 1} == {0, 1}
    assert plan.data == Path(store)  # as given, not resolved: the runs record it


def test_grid_skips_complete_runs_and_resumes_interrupted_ones(store, tmp_path):
    fake = FakeTraining()
    out = tmp_path / "report"
    assert fake.main(grid_argv(store, out)) == 0
    n_runs = len(MODELS) * 2 * 2 + 2  # main grid + SSNP at 1 image per door, first seed
    assert len(fake.trained) == n_runs and len(fake.evaluated) == n_runs
    first, resumed = fake.trained[0]
    assert first.images_per_door == 3 and not resumed

    assert fake.main(grid_argv(store, out)) == 0  # nothing finished is redone
    assert len(fake.trained) == n_runs and len(fake.evaluated) == n_runs

    runs = out / "runs"
    (runs / "np_k0.5_s1_m3" / "summary.json").unlink()  # killed during training
    (runs / "np_k0.5_s1_m3" / "metrics.json").unlink()
    (runs / "ssnp_k0.1_s0_m1" / "metrics.json").unlink()  # killed during evaluation
    assert fake.main(grid_argv(store, out)) == 0
    last, resumed = fake.trained[-1]
    assert len(fake.trained) == n_runs + 1 and resumed and last.out.endswith("np_k0.5_s1_m3")
    assert fake.evaluated[n_runs:] == ["ssnp_k0.1_s0_m1", "np_k0.5_s1_m3"]
    assert fake.reported == [n_runs] * 3


def test_the_geo_models_read_one_front_end_per_seed_made_before_their_runs(store, tmp_path):
    fake = FakeTraining()
    argv = grid_argv(store, tmp_path / "report", "--models", "ssnp", "ssnp-geo", "probe-geo")
    assert fake.main(argv) == 0
    runs = tmp_path / "report" / "runs"
    geo = [cfg for cfg, _ in fake.trained if cfg.model.endswith("-geo")]
    assert len(geo) == 2 * 2 * 2  # two models, two fractions, two seeds, the main grid only
    assert all(cfg.frontend == str(runs / f"frontend_s{cfg.seed}") for cfg in geo)
    assert all(cfg.frontend is None for cfg, _ in fake.trained if cfg.model == "ssnp")
    # Asked before each geo run (the step finds a finished front-end and returns at once).
    assert [seed for seed, _ in fake.frontends] == [cfg.seed for cfg in geo]
    assert {out for _, out in fake.frontends} == {runs / "frontend_s0", runs / "frontend_s1"}
    # on the store's doors in the varied look, prepared once before the runs
    assert fake.prepared == [Path(store)]
    assert set(fake.frontend_stores) == {Path(f"{store}_varied")}
    assert {cfg.data for cfg in geo} == {f"{store}_varied"}  # and so do the -geo runs
    assert {cfg.data for cfg, _ in fake.trained if cfg.model == "ssnp"} == {str(store)}


def test_epoch_scale_keeps_the_models_ratios_and_options_pass_through(store, tmp_path):
    fake = FakeTraining()
    argv = grid_argv(store, tmp_path / "r", "--epoch-scale", "0.25", "--max-doors", "40")
    assert fake.main([*argv, "--models", "np", "ns", "--images-per-door", "3"]) == 0
    configs = {cfg.model: cfg for cfg, _ in fake.trained}
    epochs = {m: cfg.epochs for m, cfg in configs.items()}
    assert epochs == {m: round(0.25 * info(m).epochs) for m in ("np", "ns")}
    assert configs["ns"].finetune_epochs == round(0.25 * DEFAULT_FINETUNE_EPOCHS)
    assert all(cfg.max_doors == 40 for cfg, _ in fake.trained)


def test_demo_fills_in_its_sizes_and_flags_override(store, tmp_path, monkeypatch, capsys):
    fake = FakeTraining()
    argv = ["--demo", "--data", str(store), "--out", str(tmp_path / "d"), "--adapt-models"]
    assert fake.main([*argv, "--images-per-door", "1", "3"]) == 0
    # one seed, the demo's fractions; the SSNP also at 1 image per door
    fractions = len(ex.DEMO.fractions)
    assert len(fake.trained) == (len(MODELS) + 1) * fractions
    assert {cfg.seed for cfg, _ in fake.trained} == {0}
    ssnp = fake.trained[0][0]
    assert ssnp.epochs == round(ex.DEMO.epoch_scale * info("ssnp").epochs)  # fixed, no budget
    monkeypatch.chdir(tmp_path)  # where there is no data/demo
    with pytest.raises(SystemExit):
        ex.main(["--demo"])
    assert ex.DEMO_GENERATE in capsys.readouterr().err


def test_grid_refuses_a_runs_dir_of_other_options(store, tmp_path, capsys):
    fake = FakeTraining()
    out = tmp_path / "report"
    assert fake.main(grid_argv(store, out, "--epochs", "2")) == 0
    assert fake.main(grid_argv(store, out, "--epochs", "3")) == 2
    assert "another --out" in capsys.readouterr().err


def test_grid_stops_on_a_failed_run(store, tmp_path, capsys):
    fake = FakeTraining(fail=True)
    assert fake.main(grid_argv(store, tmp_path / "r")) == 1
    assert len(fake.trained) == 1 and "training ssnp_k0.1_s0_m3 failed" in capsys.readouterr().err


def test_an_interrupted_grid_says_so_in_one_line_and_resumes(store, tmp_path, capsys):
    fake = FakeTraining()

    def interrupted(cfg, resume, progress):  # Ctrl-C during the second run's training
        if len(fake.trained) == 1:
            fake.trained.append((cfg, resume))
            raise KeyboardInterrupt
        fake.train(cfg, resume, progress)

    steps = dataclasses.replace(fake.steps, train_run=interrupted)
    out = tmp_path / "r"
    assert fake.main(grid_argv(store, out), steps) == 130
    assert capsys.readouterr().err.strip().splitlines()[-1].startswith("interrupted; run the same")
    assert fake.main(grid_argv(store, out), steps) == 0
    assert fake.reported == [len(MODELS) * 2 * 2 + 2]


def test_a_run_another_process_holds_is_waited_for_at_the_end(store, tmp_path):
    fake = FakeTraining()
    runs = tmp_path / "runs"
    runs.mkdir()
    specs = ex.plan_grid(["np", "ns"], [0.5], [0], [3], stored_images=3)
    with held_elsewhere(runs, specs[0].name) as release:

        def train(cfg, resume, progress):  # the holder lets go once the grid has done the rest
            fake.train(cfg, resume, progress)
            release.set()

        steps = dataclasses.replace(fake.steps, train_run=train)
        results = ex.run_grid(specs, store, runs, progress=False, steps=steps)
    trained = [Path(cfg.out).name for cfg, _ in fake.trained]
    assert trained == [specs[1].name, specs[0].name]
    assert [r.name for r in results] == [s.name for s in specs]


def test_a_run_whose_front_end_another_process_trains_waits_while_the_next_seed_goes_on(
    store, tmp_path
):
    fake = FakeTraining()
    runs = tmp_path / "runs"
    runs.mkdir()
    specs = ex.plan_grid(["ssnp-geo", "probe-geo"], [0.1], [0, 1], [3], stored_images=3)
    with held_elsewhere(runs, "frontend_s0") as release:  # another worker training seed 0's

        def train(cfg, resume, progress):  # it finishes once the grid has done seed 1's runs
            fake.train(cfg, resume, progress)
            if cfg.seed == 1 and cfg.model == "probe-geo":
                release.set()

        steps = dataclasses.replace(fake.steps, train_run=train)
        results = ex.run_grid(specs, store, runs, progress=False, steps=steps)
    trained = [(cfg.model, cfg.seed) for cfg, _ in fake.trained]
    seed_1 = [("ssnp-geo", 1), ("probe-geo", 1)]
    assert trained == [*seed_1, ("ssnp-geo", 0), ("probe-geo", 0)]
    assert [r.name for r in results] == [s.name for s in specs]


def test_each_run_is_deployed_where_and_right_after_it_is_evaluated(store, tmp_path):
    fake = FakeTraining()
    events: list[tuple[str, str]] = []

    def evaluate(run_dir, data, config):
        events.append(("evaluated", Path(run_dir).name))
        return fake.evaluate(run_dir, data, config)

    specs = ex.plan_grid(["np", "oracle"], [0.5], [0], [3], stored_images=3)
    steps = dataclasses.replace(fake.steps, evaluate_run=evaluate)
    deploy = lambda spec: events.append(("deployed", spec.name))  # noqa: E731
    ex.run_grid(specs, store, tmp_path / "runs", progress=False, steps=steps, deploy=deploy)
    first, second = (spec.name for spec in specs)
    assert events == [
        ("evaluated", first),
        ("deployed", first),
        ("evaluated", second),
        ("deployed", second),
    ]


def test_a_planned_deployment_runs_once_and_no_other(tmp_path, monkeypatch):
    adapted: list[str] = []

    def adapt_one(spec, data, runs_dir, out, deployment, progress):
        adapted.append(spec.name)
        ex.adapt_file(out, spec).parent.mkdir(parents=True)
        ex.adapt_file(out, spec).write_text("{}")

    monkeypatch.setattr(deploy_module, "adapt_one", adapt_one)
    planned, other = ex.RunSpec("ssnp", 0.1, 0, 10), ex.RunSpec("ssnp", 0.5, 0, 10)
    deploy = partial(
        ex.deploy_planned,
        planned=frozenset([planned]),
        data=tmp_path / "data",
        runs_dir=tmp_path / "runs",
        out=tmp_path,
        deployment=ex.Deployment(),
        progress=False,
    )
    for spec in (planned, other, planned):
        deploy(spec)
    assert adapted == [planned.name]


def test_jobs_train_in_parallel_processes_as_a_serial_grid_does(tmp_path):
    data = write_tiny_store(tmp_path / "doors", n_train=16, n_test=4)
    argv = ["--data", str(data), "--models", "np", "--fractions", "0.5", "--seeds", "0", "1"]
    argv += ["--images-per-door", "4", "--epochs", "1", "--adapt-models"]
    argv += ["--train-args", "--threads 1"]
    # This process must not train: its workers do.
    elsewhere = ex.RunSteps(train_run=partial(train_in_a_worker, os.getpid()))
    parallel = [*argv, "--out", str(tmp_path / "parallel"), "--jobs", "2"]
    assert ex.main(parallel, steps=elsewhere) == 0
    assert ex.main([*argv, "--out", str(tmp_path / "serial")]) == 0
    for run in ("np_k0.5_s0_m4", "np_k0.5_s1_m4"):
        parallel, serial = (
            json.loads((tmp_path / out / "runs" / run / "metrics.json").read_text())
            for out in ("parallel", "serial")
        )
        assert parallel["regret"] == serial["regret"] and parallel["rmse"] == serial["rmse"]
    assert (tmp_path / "parallel" / "report.md").exists()


@pytest.mark.parametrize(
    ("flag", "value", "message"),
    [
        ("--fractions", "1.5", "(0, 1]"),
        ("--images-per-door", "4", "exceed"),
        ("--epochs", "0", "--epochs"),
    ],
)
def test_bad_arguments_are_one_line_errors(store, tmp_path, flag, value, message, capsys):
    with pytest.raises(SystemExit) as exc:
        ex.main(["--data", str(store), "--out", str(tmp_path), flag, value])
    assert exc.value.code == 2 and message in capsys.readouterr().err
    with pytest.raises(SystemExit):
        ex.main(["--data", str(tmp_path / "missing"), "--out", str(tmp_path)])


def test_train_args_set_config_fields_but_not_the_grids(store, tmp_path, capsys):
    fake = FakeTraining()
    argv = grid_argv(store, tmp_path / "r", "--models", "np", "--images-per-door", "3")
    assert fake.main([*argv, "--train-args", "--lr 0.01 --channels 8 16"]) == 0
    assert {(cfg.lr, cfg.model_config.channels) for cfg, _ in fake.trained} == {(0.01, (8, 16))}
    capsys.readouterr()
    for extra, message in (("--seed 3", "cannot set --seed"), ("--bogus 1", "--bogus")):
        with pytest.raises(SystemExit) as exit_info:
            ex.main([*argv, "--out", str(tmp_path / "x"), "--train-args", extra])
        err = capsys.readouterr().err
        assert exit_info.value.code == 2 and message in err and err.count("\n") == 1


def test_the_demo_is_a_named_configuration_that_flags_override(store, tmp_path):
    parser = ex.build_parser()
    _, grid = ex.parse_arguments(parser, ["--demo", "--seeds", "3", "--adapt-models"])
    assert grid == dataclasses.replace(ex.DEMO, seeds=(3,), adapt_models=())
    assert grid.deployed_models() == () and ex.DEMO.deployed_models() == ex.PAPER.deployed_models()
    assert set(ex.DEMO.changes()) == {
        "data",
        "out",
        "fractions",
        "seeds",
        "images_per_door",
        "epoch_scale",
        "adapt_doors",
    }
    _, grid = ex.parse_arguments(parser, ["--demo", "--epochs", "2"])
    assert grid.epoch_scale is None  # an explicit --epochs beats the demo's scale


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--seeds", "-1"], "--seeds must be non-negative"),
        (["--jobs", "0"], "--jobs must be a positive integer, got 0"),
        (["--epoch-scale", "0"], "--epoch-scale must be positive, got 0"),
        (["--adapt-doors", "0"], "--adapt-doors must be a positive integer, got 0"),
        (["--images-per-door", "0"], "--images-per-door must be a positive integer, got 0"),
    ],
)
def test_a_bad_grid_value_is_a_one_line_error_naming_its_flag(argv, message, cli_error):
    assert message in cli_error(ex.main, argv)


def test_the_grid_shares_each_seeds_label_free_phases_across_fractions(tmp_path):
    runs = tmp_path / "runs"
    for model, shared in (("ns", True), ("probe", True), ("ssnp", False), ("np", False)):
        for fraction in (0.1, 0.5):
            spec = ex.RunSpec(model, fraction, 0, 10)
            cfg = ex.train_config(spec, tmp_path / "doors", runs / spec.name, {})
            assert cfg.phase_cache == (str(runs / "phases") if shared else None), model


def test_time_left_prices_each_pending_run_by_the_finished_runs_most_like_it():
    spec = ex.RunSpec
    finished = {
        spec("ssnp", 0.1, 0, 10): 100.0,
        spec("ssnp", 0.5, 0, 10): 300.0,
        spec("np", 0.1, 0, 10): 10.0,
    }
    assert ex.time_left([spec("ssnp", 0.1, 1, 10)], {}, 2) is None  # nothing to go by yet
    pending = [
        spec("ssnp", 0.5, 1, 10),  # the same model, fraction and images: 300
        spec("ssnp", 0.25, 1, 10),  # the same model and images: 200
        spec("ssnp", 0.1, 0, 1),  # the same model: 200
        spec("ns", 0.1, 0, 10),  # any: 410 / 3
    ]
    expected = (300 + 200 + 200 + 410 / 3) / 2
    assert ex.time_left(pending, finished, workers=2) == pytest.approx(expected)
    assert ex.time_left([], finished, workers=2) == 0


def test_the_grids_bar_says_how_long_is_left(store, tmp_path, capsys):
    fake = FakeTraining()
    assert fake.main([*grid_argv(store, tmp_path / "r"), "--models", "np", "ns"]) == 0
    assert "min left" in capsys.readouterr().err


def test_the_front_ends_store_is_the_varied_look_of_the_grids_doors(rendered_store, tmp_path):
    from doors.data.store import open_store, read_config

    data = tmp_path / "doors"
    shutil.copytree(rendered_store, data)
    path = ex.prepare_frontend_store(data, progress=False)
    assert path == tmp_path / "doors_varied" == ex.frontend_store(data)
    fixed, varied = read_config(open_store(data)), read_config(open_store(path))
    assert varied.appearance == "varied" and fixed.same_doors(varied) and fixed != varied
    written = (path / "zarr.json").stat().st_mtime_ns
    assert ex.prepare_frontend_store(data, progress=False) == path  # complete: found as it is
    assert (path / "zarr.json").stat().st_mtime_ns == written
    root = zarr.open_group(str(path), mode="r+")
    root.attrs["config"] = {**root.attrs["config"], "seed": 99}  # now of other doors
    with pytest.raises(DatasetError, match="other doors"):
        ex.prepare_frontend_store(data, progress=False)
