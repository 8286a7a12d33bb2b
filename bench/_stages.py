"""One benchmark per stage of the pipeline, each a function ``(sizes, workdir) -> [Figure]``.

Stages run in pipeline order: URDF generation, kinematics, rewards (against PyBullet), rendering,
the end-to-end generator (1 and 2 workers), and training. A stage whose module cannot be imported
(or whose resource, such as an EGL display, is missing) raises :class:`StageSkipped` with the
reason, and the report says so instead of a figure. Modules outside ``doors``' core are imported
inside the stage, so that one missing piece never stops the others.

Where a stage's own benchmark script has a function that returns figures, the stage calls it:
``bench.bench_generate`` (``bench_rendering``, ``bench_generator``) and ``bench.bench_training``
(``bench_step``, ``bench_predict``). ``bench.bench_rewards`` only prints from its ``main``, so the
rewards stage measures ``planning.rewards`` itself.
"""

from __future__ import annotations

import importlib
import os
import shutil
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numpy as np

import doors
from bench._measure import in_fresh_process, median_seconds
from bench.errors import StageSkipped
from doors.environment import usable_cpus
from doors.errors import RenderError

PRESET = "busybox"
"""Every stage measures the paper's preset, the one the dataset uses by default."""
STEPS = 200
"""Reward rates are normalised to trajectories of this many control steps (issue 3's unit)."""
CANDIDATES = 100
"""Query actions of ``bench.bench_training.bench_predict``: a test door's regret candidates."""


@dataclass(frozen=True)
class Sizes:
    """How much work each benchmark does; every figure is a median over ``repeats`` runs."""

    repeats: int
    urdf_doors: int
    """URDFs rendered per run."""
    fk_calls: int
    """Forward-kinematics calls per run."""
    reward_actions: int
    """Actions per ``planning.rewards`` call."""
    physics_actions: int
    """PyBullet rollouts per run."""
    render_doors: int
    """Doors rendered per run and renderer, ``images`` each."""
    images: int
    """Images per door (the dataset's m), for rendering, generation and training."""
    generate_doors: int
    """Training doors of each generated store (a quarter as many test doors, at least one)."""
    block_size: int
    """Doors per generator block: with 2 workers there must be several blocks."""
    train_doors: int
    """Training doors of the store the models are trained on."""
    train_epochs: int
    """Epochs of SSNP training and of NS pretraining (NS finetuning: 5×, as by default)."""
    learning_repeats: int
    """Training steps timed by ``bench.bench_training`` (``predict`` calls: ten times as many)."""
    env_doors: int = 1000
    """Doors of the native vector env whose tries are timed (``bench.bench_env``)."""


QUICK = Sizes(
    repeats=3,
    urdf_doors=200,
    fk_calls=2000,
    reward_actions=2000,
    physics_actions=5,
    render_doors=5,
    images=10,
    generate_doors=96,
    block_size=12,
    train_doors=200,
    train_epochs=2,
    learning_repeats=10,
    env_doors=256,
)
FULL = Sizes(
    repeats=5,
    urdf_doors=1000,
    fk_calls=20000,
    reward_actions=20000,
    physics_actions=20,
    render_doors=20,
    images=10,
    generate_doors=400,
    block_size=25,
    train_doors=800,
    train_epochs=3,
    learning_repeats=20,
)
TINY = Sizes(
    repeats=1,
    urdf_doors=5,
    fk_calls=20,
    reward_actions=20,
    physics_actions=1,
    render_doors=1,
    images=2,
    generate_doors=2,
    block_size=1,
    train_doors=4,
    train_epochs=1,
    learning_repeats=1,
    env_doors=2,
)
"""For the smoke test: every code path, no meaningful figure."""


@dataclass(frozen=True)
class Figure:
    """One measured figure of a stage."""

    name: str
    value: float
    unit: str
    note: str = ""


def _require(module: str) -> ModuleType:
    try:
        return importlib.import_module(module)
    except ImportError as error:
        raise StageSkipped(f"{module} is not importable ({error})") from error


def _doors(n: int, seed: int = 0) -> list[doors.DoorParams]:
    rng = np.random.default_rng(seed)
    return [doors.DoorParams.sample(rng, PRESET) for _ in range(n)]


def _rate(count: int, function: Callable[[], object], repeats: int) -> float:
    """``count`` units of work per median run of ``function`` [1/s]."""
    return count / median_seconds(function, repeats)


# Stages -----------------------------------------------------------------------------------------
def urdf(sizes: Sizes, workdir: Path) -> list[Figure]:
    """URDF text generated per second (``doors.door_urdf``, parameters sampled beforehand)."""
    params = _doors(sizes.urdf_doors)

    def render_all() -> None:
        for p in params:
            doors.door_urdf(p)

    def sample_all() -> None:
        rng = np.random.default_rng(1)
        for _ in params:
            doors.door_urdf(doors.DoorParams.sample(rng, PRESET))

    return [
        Figure("URDFs generated", _rate(len(params), render_all, sizes.repeats), "1/s"),
        Figure(
            "doors sampled and their URDFs generated",
            _rate(len(params), sample_all, sizes.repeats),
            "1/s",
        ),
    ]


def kinematics(sizes: Sizes, workdir: Path) -> list[Figure]:
    """Pinocchio forward kinematics of the handle: through DoorKinematics and raw ``pin`` calls."""
    import pinocchio as pin

    params = _doors(1)[0]
    kin = doors.DoorKinematics(params)
    angles = np.linspace(0.0, params.opening_limit, sizes.fk_calls)
    model, data, frame = kin.model, kin.data, kin.handle_frame_id

    def per_call() -> None:
        for q in angles:
            kin.handle_position(q)

    def raw_frames() -> None:
        for q in angles:
            pin.framesForwardKinematics(model, data, np.array([q]))
            data.oMf[frame].translation  # noqa: B018 (the read is part of the query)

    def raw_one_frame() -> None:
        for q in angles:
            pin.forwardKinematics(model, data, np.array([q]))
            pin.updateFramePlacement(model, data, frame)

    n = len(angles)
    builds = max(1, sizes.urdf_doors // 10)
    return [
        Figure(
            "DoorKinematics.handle_position, one q per call",
            _rate(n, per_call, sizes.repeats),
            "1/s",
        ),  # fmt: skip
        Figure(
            "DoorKinematics.handle_position, array of q",
            _rate(n, lambda: kin.handle_position(angles), sizes.repeats),
            "1/s",
            f"{n} angles per call",
        ),
        Figure(
            "pin.framesForwardKinematics + oMf read", _rate(n, raw_frames, sizes.repeats), "1/s"
        ),  # fmt: skip
        Figure(
            "pin.forwardKinematics + updateFramePlacement",
            _rate(n, raw_one_frame, sizes.repeats),
            "1/s",
            "only the handle frame updated",
        ),
        Figure(
            "DoorKinematics built (URDF -> Pinocchio model)",
            _rate(
                builds, lambda: [doors.DoorKinematics(params) for _ in range(builds)], sizes.repeats
            ),
            "1/s",
        ),  # fmt: skip
    ]


def rewards(sizes: Sizes, workdir: Path) -> list[Figure]:
    """``planning.rewards`` per second at 200 steps, and the same against PyBullet rollouts."""
    planning = _require("planning")
    rollout_module = _require("planning.rollout")
    params = _doors(1)[0]
    kin = doors.DoorKinematics(params)
    space = planning.ActionSpace(PRESET)
    actions = space.sample(np.random.default_rng(2), sizes.reward_actions)
    setup = rollout_module.Setup.build(params, PRESET, kinematics=kin)
    rate = setup.limits.control_rate

    def mean_steps(a: np.ndarray) -> float:
        return float(np.mean(np.ceil(setup.plan(a)[1].total * rate - 1e-9) + 1))

    analytic = _rate(
        len(actions),
        lambda: planning.rewards(params, actions, preset=PRESET, kinematics=kin),
        sizes.repeats,
    )
    analytic_200 = analytic * mean_steps(actions) / STEPS
    figures = [
        Figure(
            "planning.rewards, actions per second at 200 steps",
            analytic_200,
            "1/s",
            f"{len(actions)} actions on one door; {analytic:,.0f}/s at their mean "
            f"{mean_steps(actions):.0f} steps",
        )
    ]
    try:
        bullet = importlib.import_module("planning.bullet")
    except ImportError as error:
        return [*figures, Figure("PyBullet rollouts", float("nan"), "1/s", f"skipped: {error}")]
    few = actions[: sizes.physics_actions]
    tolerance = setup.contact.grasp_tolerance
    planned = [rollout_module.rollout(params, a, preset=PRESET, kinematics=kin) for a in few]
    with bullet.BulletDoorSim() as sim:
        physics = _rate(
            len(few),
            lambda: [sim.run(params, r.times, r.gripper, tolerance) for r in planned],
            sizes.repeats,
        )
    physics_200 = physics * mean_steps(few) / STEPS
    return [
        *figures,
        Figure(
            "PyBullet rollouts per second at 200 steps",
            physics_200,
            "1/s",
            f"bench.physics gripper, {len(few)} of the same actions, URDF loaded each time",
        ),
        Figure("rewards / PyBullet", analytic_200 / physics_200, "×", "same door and actions"),
    ]


FLAT, LIT, TINY_RENDERER = (
    "pyrender flat (doors.data.render)",
    "pyrender lit",
    "PyBullet TinyRenderer",
)
"""The renderers of ``bench.bench_generate`` that the rendering stage compares."""


def render(sizes: Sizes, workdir: Path) -> list[Figure]:
    """Images per second of ``doors.data.render`` beside pyrender's lit shader and PyBullet's
    TinyRenderer, through ``bench.bench_generate.bench_rendering``: the generator's own doors,
    views and 64×64 images, one worker process warmed up before the clock starts."""
    _require("doors.data.render")
    module = _require("bench.bench_generate")
    config = module.GenerateConfig(images=sizes.images, preset=PRESET)
    n_images = sizes.render_doors * sizes.images
    figures, rates = [], {}
    for backend in (FLAT, LIT, TINY_RENDERER):
        try:
            runs = [
                module.bench_rendering(config, sizes.render_doors, 1, backend)
                for _ in range(sizes.repeats)
            ]
        except RenderError as error:
            raise StageSkipped(str(error)) from error
        rates[backend] = n_images / statistics.median(wall for wall, _ in runs)
        per_cpu = n_images / statistics.median(cpu for _, cpu in runs)
        figures.append(
            Figure(f"images per second, {backend}", rates[backend], "1/s",
                   f"{sizes.render_doors} doors × {sizes.images} images, a scene per door; "
                   f"{per_cpu:,.0f} per CPU-second")
        )  # fmt: skip
    figures.append(
        Figure("doors.data.render / PyBullet TinyRenderer", rates[FLAT] / rates[TINY_RENDERER], "×",
               "wall clock, same doors, views and size")
    )  # fmt: skip
    return figures


def _generate_config(sizes: Sizes, n_train: int) -> dict:
    from doors.data.store import GenerateConfig

    config = GenerateConfig(
        n=n_train,
        n_test=max(1, n_train // 4),
        images=sizes.images,
        block_size=sizes.block_size,
        preset=PRESET,
    )
    return config.to_dict()


def _generator_in_child(config: dict, workers: int) -> tuple[float, float]:
    """(wall, CPU) seconds of one whole generator run (``bench.bench_generate``), in a child."""
    from bench.bench_generate import GenerateConfig, bench_generator

    return bench_generator(GenerateConfig.from_dict(config), workers)


def generate(sizes: Sizes, workdir: Path) -> list[Figure]:
    """End-to-end doors per second (``doors.generate``) with 1 and 2 workers, and memory peaks."""
    _require("bench.bench_generate")
    config = _generate_config(sizes, sizes.generate_doors)
    n = config["n"] + config["n_test"]
    what = (
        f"{n} doors, each {config['images']} images and {config['actions']} actions "
        f"({config['candidates']} candidates per test door), zarr store written"
    )
    figures, rates = [], {}
    for workers in (1, 2):
        runs = [
            in_fresh_process(_generator_in_child, config, workers) for _ in range(sizes.repeats)
        ]
        rates[workers] = n / statistics.median(run.value[0] for run in runs)
        per_cpu = n / statistics.median(run.value[1] for run in runs)
        label = f"{workers} worker{'s' * (workers > 1)}"
        figures.append(
            Figure(f"doors generated per second, {label}", rates[workers], "1/s",
                   f"{what}; {per_cpu:.1f} doors per CPU-second (workers included)")
        )  # fmt: skip
        if workers == 1:
            peak, note = max(run.peak_mib for run in runs), "the generating process"
        else:
            peak, note = max(run.children_peak_mib for run in runs), "largest worker process"
        figures.append(Figure(f"generator peak RSS, {label}", peak, "MiB", note))
        what = "same store"
    figures.append(
        Figure("2 workers / 1 worker", rates[2] / rates[1], "×",
               f"wall clock, {usable_cpus()} usable CPUs, starting the workers included")
    )  # fmt: skip
    block, digest = in_fresh_process(_digest_in_child, config, sizes.repeats).value
    figures.append(
        Figure("block digest / block generation", 100 * digest / block, "%",
               f"doors.data.integrity.block_digest of one {config['block_size']}-door block "
               f"({1000 * digest:.1f} ms) against generate_block ({block:.2f} s), one process")
    )  # fmt: skip
    return figures


def _digest_in_child(config: dict, repeats: int) -> tuple[float, float]:
    """``bench.bench_generate.bench_digest`` in a child (it renders)."""
    from bench.bench_generate import GenerateConfig, bench_digest

    return bench_digest(GenerateConfig.from_dict(config), repeats)


def _learning_speed_in_child(repeats: int) -> dict:
    """``bench.bench_training``'s step and predict figures with one thread and with one per
    usable CPU (set explicitly: an inherited ``OMP_NUM_THREADS`` must not decide it)."""
    import torch

    from bench.bench_training import bench_predict, bench_step

    threads = usable_cpus()
    figures: dict = {"threads": threads}
    for n in sorted({1, threads}):
        figures.update(bench_step(repeats, n))
        torch.set_num_threads(n)
        figures.update({f"{key}_{n}t": value for key, value in bench_predict(10 * repeats).items()})
    return figures


def _train_in_child(data: str, out: str, model: str, epochs: int, finetune: int) -> dict:
    """Train one model (``learning.train.train``) and return its ``summary.json``, in a child."""
    import json

    import torch

    from learning.config import TrainConfig
    from learning.train import train

    # One thread: on a shared machine torch's multi-threaded kernels slow down many-fold (compare
    # the step's figures with one thread and several), which would swamp the SSNP/NS comparison.
    torch.set_num_threads(1)
    cfg = TrainConfig(model=model, data=data, out=out, epochs=epochs, finetune_epochs=finetune,
                      device="cpu")  # fmt: skip
    run = train(cfg, overwrite=True, progress=False)
    return json.loads((Path(run) / "summary.json").read_text())


def training(sizes: Sizes, workdir: Path) -> list[Figure]:
    """SSNP training throughput and ``predict`` latency (``bench.bench_training``), SSNP's
    single-phase training time against NS pretraining plus finetuning, and memory peaks."""
    _require("bench.bench_training")
    _require("doors.data.generation")
    from learning.config import DEFAULT_FINETUNE_EPOCHS
    from learning.registry import info

    speed = in_fresh_process(_learning_speed_in_child, sizes.learning_repeats)
    s, threads = speed.value, speed.value["threads"]
    figures = [
        Figure(f"SSNP training images per second, {n} thread{'s' * (n > 1)}",
               s[f"images_per_second_{n}t"], "1/s",
               "one step (forward, backward, Adam) on 32 doors × 10 images, default model")
        for n in sorted({1, threads})
    ] + [
        Figure(f"predict latency, {CANDIDATES} candidates, {k} context pairs, {n} "
               f"thread{'s' * (n > 1)}", s[f"predict_ms_k{k}_{n}t"], "ms", "one door, 10 images")
        for n in sorted({1, threads})
        for k in (10, 0)
    ] + [
        Figure("training step peak RSS", speed.peak_mib, "MiB",
               "the process above: default model and batch, torch included"),
    ]  # fmt: skip

    data = workdir / "train_store"
    in_fresh_process(_generate_in_child, str(data), _generate_config(sizes, sizes.train_doors))
    # NS finetuning epochs in the defaults' proportion to its pretraining epochs (100 : 20).
    finetune = max(1, round(sizes.train_epochs * DEFAULT_FINETUNE_EPOCHS / info("ns").epochs))
    runs = {
        model: [
            in_fresh_process(_train_in_child, str(data), str(workdir / model), model,
                             sizes.train_epochs, finetune)
            for _ in range(sizes.repeats)
        ]
        for model in ("ssnp", "ns")
    }  # fmt: skip
    projected = in_fresh_process(_projection_in_child, str(data), sizes.learning_repeats).value
    shutil.rmtree(data, ignore_errors=True)
    ssnp = statistics.median(r.value["train_seconds"] for r in runs["ssnp"])
    pre = statistics.median(r.value["pretrain_seconds"] for r in runs["ns"])
    fine = statistics.median(r.value["finetune_seconds"] for r in runs["ns"])
    doors_ = runs["ssnp"][0].value["n_train_doors"]
    return figures + [
        Figure("SSNP training time (one phase)", ssnp, "s",
               f"{sizes.train_epochs} epochs over {doors_} doors, 10 % labeled, 1 torch thread"),
        Figure("NS pretraining + finetuning time", pre + fine, "s",
               f"{pre:.2f} s pretraining ({sizes.train_epochs} epochs, all doors) + {fine:.2f} s "
               f"finetuning ({finetune} epochs, labeled doors)"),
        Figure("SSNP / NS training time", ssnp / (pre + fine), "×", "same store, defaults' "
               "epoch proportions"),
        Figure("training run peak RSS (SSNP)", max(r.peak_mib for r in runs["ssnp"]), "MiB",
               "a whole learning.train run, data loading included"),
    ] + _projection_figures(projected)  # fmt: skip


def _projection_in_child(data: str, steps: int) -> dict:
    """``bench.grid_projection``'s projection of the paper's grid from steps timed on ``data``."""
    from bench.grid_projection import projection

    return projection(data, n_doors=8000, cores=2, steps=steps, epochs={})


def _projection_figures(projected: dict) -> list[Figure]:
    """Each model's phases in images (or doors) per second, one thread, and the paper's grid
    projected onto 2 one-thread workers, with and without the shared label-free phases."""
    figures = []
    for key, phase_costs in projected["phases"].items():
        model, images = key.rsplit("_m", 1)
        for phase, cost in phase_costs.items():
            per_step = cost["images_per_step"] or cost["doors_per_step"]
            unit = "images" if cost["images_per_step"] else "doors"
            figures.append(
                Figure(f"{model} {phase}, m = {images} images per door: {unit} per second",
                       per_step / cost["step_seconds"], "1/s",
                       f"1 thread, {1e3 * cost['step_seconds']:.1f} ms per step of "
                       f"{cost['doors_per_step']} doors")
            )  # fmt: skip
    shared, unshared = projected["makespan_minutes"], projected["makespan_minutes_unshared"]
    return figures + [
        Figure("paper's grid, projected training time on 2 one-thread workers", shared, "min",
               f"{projected['one_thread_hours']:.2f} h of one-thread steps over 54 runs of 8000 "
               "doors (bench.grid_projection); label-free phases shared"),
        Figure("the same, every label-free phase trained by every run", unshared, "min",
               "as the grid trained before learning.phase_cache"),
        Figure("shared / unshared", shared / unshared, "×", "same step times"),
    ]  # fmt: skip


def _generate_in_child(path: str, config: dict) -> None:
    """Write the store the training runs read (one worker), in a child."""
    from doors.data.generation import generate as write_store
    from doors.data.store import GenerateConfig

    write_store(path, GenerateConfig.from_dict(config), workers=1, overwrite=True, progress=False)


def _env_in_child(n_envs: int, steps: int, resets: int) -> dict:
    """``bench.bench_env``'s figures, in a child (it renders)."""
    module = importlib.import_module("bench.bench_env")
    reset, render = module.reset_seconds(resets)
    return {"tries": module.tries_per_second(n_envs, steps), "reset": reset, "render": render}


def env(sizes: Sizes, workdir: Path) -> list[Figure]:
    """The gymnasium environments (``bench.bench_env``): the native vector env's tries per
    CPU-second with the analytic model, and a reset's cost against the store's rendering of the
    same door, in one fresh process."""
    _require("doors.env")
    run = in_fresh_process(_env_in_child, sizes.env_doors, 10, max(2, sizes.render_doors))
    value = run.value
    return [
        Figure("native vector env: tries per CPU-second", value["tries"], "1/s",
               f"{sizes.env_doors} BusyBox doors, 10 steps of actions uniform in the box, "
               "resets not counted; target 20,000"),
        Figure("one reset (10 views)", 1000 * value["reset"], "ms"),
        Figure("reset / the store's rendering of the same door", value["reset"] / value["render"],
               "×", "same process and GL context; target 1.5"),
    ]  # fmt: skip


STAGES: dict[str, tuple[str, Callable[[Sizes, Path], list[Figure]]]] = {
    "urdf": ("URDF generation", urdf),
    "kinematics": ("Pinocchio forward kinematics", kinematics),
    "rewards": ("Action rewards (analytic) against PyBullet", rewards),
    "render": ("Rendering", render),
    "generate": ("Dataset generation end to end", generate),
    "training": ("Training and prediction", training),
    "env": ("The gymnasium environments", env),
}
"""Stage name -> (title, function), in pipeline order."""


@dataclass(frozen=True)
class StageResult:
    name: str
    title: str
    figures: list[Figure]
    skipped: str | None
    """Why the stage did not run (None when it did)."""
    seconds: float
    """Wall time of the whole stage [s]."""
    load: tuple[float, float]
    """1-minute load average before and after the stage: how shared the machine was."""


def run_stage(name: str, sizes: Sizes, workdir: Path) -> StageResult:
    """Run one stage; a StageSkipped becomes a result with the reason and no figures."""
    title, function = STAGES[name]
    load_before = os.getloadavg()[0]
    start = time.perf_counter()
    try:
        figures, skipped = function(sizes, workdir), None
    except StageSkipped as reason:
        figures, skipped = [], str(reason)
    seconds = time.perf_counter() - start
    return StageResult(name, title, figures, skipped, seconds, (load_before, os.getloadavg()[0]))
