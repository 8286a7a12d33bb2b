"""Benchmark of dataset generation: doors/s and images/s, pyrender (EGL) beside PyBullet.

    .venv/bin/python -m bench.bench_generate                       # full default dataset
    .venv/bin/python -m bench.bench_generate --n 800 --n-test 20   # a quicker, extrapolated look

Two parts, each with 1 and 2 worker processes (``--workers``):

1. **Rendering only**, on the same doors (the generator's first ``--doors`` training doors: same
   URDFs, same angles, same cameras): a door's scene built once, then its 10 images. pyrender
   through EGL as ``doors.data.render`` does it (flat shading with baked light, and pyrender's lit
   shader), beside PyBullet's TinyRenderer (``p.DIRECT``, ``p.loadURDF`` of the same URDF written
   to a temporary file, ``p.getCameraImage(..., renderer=ER_TINY_RENDERER)`` with the same view
   and projection).
2. **Block digests**: ``doors.data.integrity.block_digest`` of one block against ``generate_block``
   of the same block, in one process (their ratio is what the digests add to generation).
3. **The whole generator** (``doors.data.generation.generate``: sampling, rendering, rewards of the
   actions and candidates, compression, zarr writes) for ``--n`` + ``--n-test`` doors, with the
   time extrapolated linearly to the default 8000 + 200 doors when fewer are run; with
   ``--appearances fixed,varied`` once per look, and with ``--mechanism-sets door,door+slider``
   once per set of kinds (``GenerateConfig.mechanisms``), one after the other with the same
   workers, and each variant's time as a ratio to the first's.

Wall-clock rates depend on what else runs on the machine; the CPU-time rates (the workers' own
CPU seconds) do not, and are printed beside them. Also writes a side-by-side picture of both
renderers' images of the same doors (``--picture``).
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before numpy loads its BLAS

import concurrent.futures  # noqa: E402
import math  # noqa: E402
import multiprocessing  # noqa: E402
import platform  # noqa: E402
import shutil  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass, replace  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from doors.cli import ArgumentParser, needs_extra, options_parser, run_cli  # noqa: E402
from doors.config_flags import from_flags  # noqa: E402
from doors.errors import DoorError  # noqa: E402
from doors.params import get_preset  # noqa: E402
from doors.urdf import door_urdf  # noqa: E402

with needs_extra(__name__, "data"):
    from doors.data.cameras import sample_views
    from doors.data.generation import door_streams, generate
    from doors.data.store import APPEARANCES, GenerateConfig

FULL_DOORS = GenerateConfig().n + GenerateConfig().n_test


def door_views(config: GenerateConfig, index: int):
    """The generator's training door ``index``: its parameters, image angles and cameras."""
    streams = door_streams(config.seed, "train", index)
    params = get_preset(config.preset).sample(streams["params"])
    angles, cameras = sample_views(streams["views"], params, config.images, config.preset)
    return params, angles, cameras


# Renderers -------------------------------------------------------------------------------------
def render_pyrender(config: GenerateConfig, indices: list[int], lit: bool) -> np.ndarray:
    from doors.data.render import shared_renderer

    renderer = shared_renderer(config.resolution, config.resolution, lit)
    out = []
    for index in indices:
        out.append(renderer.render_views(*door_views(config, index)))
    return np.stack(out)


def render_pybullet(config: GenerateConfig, indices: list[int]) -> np.ndarray:
    import pybullet as p

    global _BULLET_CLIENT
    if _BULLET_CLIENT is None:  # one physics server per process, like one GL context
        _BULLET_CLIENT = p.connect(p.DIRECT)
    client, res = _BULLET_CLIENT, config.resolution
    out = np.empty((len(indices), config.images, res, res, 3), dtype=np.uint8)
    with tempfile.TemporaryDirectory() as tmp:
        for row, index in enumerate(indices):
            params, angles, cameras = door_views(config, index)
            urdf = Path(tmp) / f"door{index}.urdf"
            urdf.write_text(door_urdf(params), encoding="utf-8")
            body = p.loadURDF(str(urdf), useFixedBase=True, physicsClientId=client)
            for k, (angle, camera) in enumerate(zip(angles, cameras, strict=True)):
                p.resetJointState(body, 0, float(angle), physicsClientId=client)
                distance = float(np.linalg.norm(np.subtract(camera.eye, camera.target)))
                view = p.computeViewMatrix(camera.eye, camera.target, (0, 0, 1))
                projection = p.computeProjectionMatrixFOV(
                    np.degrees(camera.yfov), 1.0, 0.02 * distance, 20.0 * distance
                )
                _, _, rgba, _, _ = p.getCameraImage(
                    res,
                    res,
                    view,
                    projection,
                    renderer=p.ER_TINY_RENDERER,
                    flags=p.ER_NO_SEGMENTATION_MASK,
                    physicsClientId=client,
                )
                out[row, k] = np.reshape(rgba, (res, res, 4))[..., :3]
            p.removeBody(body, physicsClientId=client)
    return out


_BULLET_CLIENT = None
BACKENDS = {
    "pyrender flat (doors.data.render)": lambda c, i: render_pyrender(c, i, lit=False),
    "pyrender lit": lambda c, i: render_pyrender(c, i, lit=True),
    "PyBullet TinyRenderer": render_pybullet,
}


def bench_flags(config: GenerateConfig, frames: int = 2000) -> dict[str, float]:
    """CPU ms per frame of one door scene, reused, with pyrender's defaults and with ours."""
    import pyrender

    from doors.data.render import DoorRenderer, DoorScene

    params, angles, cameras = door_views(config, 0)
    res = config.resolution
    stock = pyrender.OffscreenRenderer(res, res)  # reads back and linearises depth too
    ours = DoorRenderer(res, res)
    offscreen = ours._offscreen
    assert offscreen is not None  # None only once closed
    variants = {
        "pyrender lit shader, colour + depth read-back (pyrender's defaults)": (
            DoorScene(params, lit=True),
            lambda s: stock.render(s, pyrender.RenderFlags.NONE),
        ),
        "flat shader, colour + depth read-back": (
            DoorScene(params),
            lambda s: stock.render(s, pyrender.RenderFlags.FLAT),
        ),
        "flat shader, colour only (doors.data.render)": (
            DoorScene(params),
            lambda s: offscreen.render(s, ours.flags),
        ),
    }
    out = {}
    for name, (scene, draw) in variants.items():
        best = math.inf
        for _ in range(3):
            start = time.process_time()
            for i in range(frames):
                scene.set_angle(angles[i % len(angles)])
                scene.set_camera(cameras[i % len(cameras)])
                draw(scene.scene)
            best = min(best, time.process_time() - start)
        out[name] = 1000 * best / frames
    ours.close()
    stock.delete()  # last: pyrender's EGL delete terminates the display for every context
    return out


def _timed(backend: str, config: GenerateConfig, indices: list[int]) -> float:
    """CPU seconds this process spent rendering ``indices`` (after a warm-up door)."""
    BACKENDS[backend](config, indices[:1])  # context creation and first-use costs
    start = time.process_time()
    BACKENDS[backend](config, indices)
    return time.process_time() - start


def bench_rendering(config: GenerateConfig, n_doors: int, workers: int, backend: str):
    """(wall seconds, CPU seconds) to render ``n_doors`` doors split over ``workers``."""
    chunks = [list(c) for c in np.array_split(np.arange(n_doors), workers)]
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(workers, mp_context=context) as pool:
        # Warm the workers up (imports, contexts) before the clock starts.
        list(pool.map(_timed, [backend] * workers, [config] * workers, [[0]] * workers))
        start = time.perf_counter()
        cpu = sum(pool.map(_timed, [backend] * workers, [config] * workers, chunks))
        wall = time.perf_counter() - start
    return wall, cpu


# End to end ------------------------------------------------------------------------------------
def bench_generator(config: GenerateConfig, workers: int) -> tuple[float, float]:
    """(wall seconds, CPU seconds of this process and its workers) of a whole generator run."""
    tmp = Path(tempfile.mkdtemp(prefix="bench_generate_"))
    try:
        before = os.times()
        start = time.perf_counter()
        generate(tmp / "doors", config, workers=workers, progress=False)
        wall = time.perf_counter() - start
        after = os.times()
        cpu = sum(
            getattr(after, f) - getattr(before, f)
            for f in ("user", "system", "children_user", "children_system")
        )
        return wall, cpu
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def bench_digest(config: GenerateConfig, repeats: int = 3) -> tuple[float, float]:
    """(seconds to generate one block, seconds to digest it): the median over ``repeats`` of
    ``generate_block`` of the first training block and of ``block_digest`` of its arrays, in
    this process, so that their ratio is what digests add to generation."""
    from doors.data.generation import generate_block
    from doors.data.integrity import block_digest

    start, stop = config.block_range("train", 0)
    generated, digested = [], []
    for _ in range(repeats):
        began = time.perf_counter()
        arrays = generate_block(config, "train", start, stop)
        generated.append(time.perf_counter() - began)
        began = time.perf_counter()
        block_digest(arrays)
        digested.append(time.perf_counter() - began)
    return float(np.median(generated)), float(np.median(digested))


def write_picture(config: GenerateConfig, path: Path, n_doors: int = 4) -> None:
    """Rows of doors: pyrender's images above PyBullet's, same doors, angles and cameras."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    indices = list(range(n_doors))
    ours = render_pyrender(config, indices, lit=False)
    theirs = render_pybullet(config, indices)
    rows = [
        np.concatenate(list(images), axis=1)
        for pair in zip(ours, theirs, strict=True)
        for images in pair
    ]
    sheet = np.concatenate(rows, axis=0)
    fig, ax = plt.subplots(figsize=(sheet.shape[1] / 64, sheet.shape[0] / 64), dpi=100)
    ax.imshow(sheet, interpolation="nearest")
    ax.set_yticks([config.resolution * (k + 0.5) for k in range(2 * n_doors)])
    ax.set_yticklabels(["pyrender", "PyBullet"] * n_doors, fontsize=7)
    ax.set_xticks([])
    fig.tight_layout(pad=0.2)
    fig.savefig(path)
    plt.close(fig)


@dataclass(frozen=True)
class Options:
    """The flags of ``python -m bench.bench_generate``."""

    doors: int = 300
    """doors in the rendering part"""
    n: int = 8000
    """training doors, generator part"""
    n_test: int = 200
    """test doors, generator part"""
    workers: str = "1,2"
    """comma-separated worker counts"""
    skip_generator: bool = False
    generator_only: bool = False
    """time the whole generator part alone"""
    appearances: str = "fixed"
    """comma-separated looks (GenerateConfig.appearance) of the generator part, each timed with
    the same workers; the first is the ratios' reference"""
    mechanism_sets: str = "door"
    """comma-separated sets of kinds (GenerateConfig.mechanisms, '+' between kinds: door+slider)
    of the generator part, each timed with every look"""
    picture: str = "docs/render_comparison.png"


def build_parser() -> ArgumentParser:
    parser = options_parser(
        Options(),
        description=__doc__.splitlines()[0],
        switches=["skip_generator", "generator_only"],
        described={"generator_only": "False", "picture": ""},
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = from_flags(parser, parser.parse_args(argv), Options)
    unknown = [a for a in args.appearances.split(",") if a not in APPEARANCES]
    if unknown:
        parser.error(f"--appearances: unknown {unknown}; choose from {', '.join(APPEARANCES)}")
    config = GenerateConfig(n=args.n, n_test=args.n_test)
    try:
        variants = [
            (f"{appearance}, {kinds}", replace(config, appearance=appearance,
                                               mechanisms=tuple(kinds.split("+"))))
            for kinds in args.mechanism_sets.split(",")
            for appearance in args.appearances.split(",")
        ]  # fmt: skip
    except DoorError as error:
        parser.error(f"--mechanism-sets: {error}")
    counts = [int(w) for w in args.workers.split(",")]
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
        f"load average {os.getloadavg()[0]:.2f} at start; {config.resolution}x"
        f"{config.resolution}, {config.images} images per door"
    )
    if not args.generator_only:
        print_render_options(config)
        print_rendering(config, args.doors, counts)
        if args.picture:
            write_picture(config, Path(args.picture))
            print(f"\n(pictures of both renderers' images: {args.picture})")
        block, digest = bench_digest(config)
        print(
            f"\nBlock digest (doors.data.integrity): {1000 * digest:.1f} ms per "
            f"{config.block_size}-door block against {block:.2f} s to generate it: "
            f"{100 * digest / block:.2f} %"
        )
    if not args.skip_generator:
        print_generator(config, counts, variants)
        print(f"\nload average {os.getloadavg()[0]:.2f} at the end")
    return 0


def print_render_options(config: GenerateConfig) -> None:
    """The table of :func:`bench_flags`: pyrender's defaults against ours, per frame."""
    print()
    print(
        f"Render options (one door scene reused, {config.resolution}x{config.resolution}, "
        "best of 3 x 2000 frames, one process)"
    )
    print()
    print("| rendering | CPU ms per frame | frames per CPU-second |")
    print("|---|---|---|")
    for name, ms in bench_flags(config).items():
        print(f"| {name} | {ms:.3f} | {1000 / ms:.0f} |")


def print_rendering(config: GenerateConfig, n_doors: int, counts: list[int]) -> None:
    """The table of :func:`bench_rendering`: every renderer with each worker count."""
    images = config.images
    print()
    print(f"Rendering only ({n_doors} doors, scene built once per door, {images} images each)")
    print()
    print("| renderer | workers | doors/s | images/s | images/s per CPU-second |")
    print("|---|---|---|---|---|")
    for backend in BACKENDS:
        for workers in counts:
            wall, cpu = bench_rendering(config, n_doors, workers, backend)
            print(
                f"| {backend} | {workers} | {n_doors / wall:.1f} | "
                f"{n_doors * images / wall:.0f} | {n_doors * images / cpu:.0f} |"
            )


def print_generator(
    config: GenerateConfig, counts: list[int], variants: list[tuple[str, GenerateConfig]]
) -> None:
    """The table of :func:`bench_generator` with each worker count and variant (look and kinds),
    extrapolated to the default dataset; each variant's time also as a ratio to the first's,
    with the same workers (wall-clock and CPU time)."""
    n = config.n + config.n_test
    reference = variants[0][0]
    print()
    print(
        f"Whole generator ({config.n} + {config.n_test} doors; the 8000 + 200 time "
        "extrapolated linearly where fewer)"
    )
    print()
    print(
        "| appearance, kinds | workers | wall [s] | doors/s | images/s | doors per CPU-second | "
        f"8000 + 200 doors [s] | wall / {reference} | CPU / {reference} |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for workers in counts:
        first: tuple[float, float] | None = None
        for label, variant in variants:
            wall, cpu = bench_generator(variant, workers)
            first = first or (wall, cpu)
            print(
                f"| {label} | {workers} | {wall:.1f} | {n / wall:.1f} | "
                f"{n * config.images / wall:.0f} | {n / cpu:.1f} | {wall * FULL_DOORS / n:.0f} | "
                f"{wall / first[0]:.2f} | {cpu / first[1]:.2f} |"
            )


if __name__ == "__main__":
    run_cli(main, "data")
