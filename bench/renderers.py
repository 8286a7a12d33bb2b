"""How the geometry front-end reads images it was not trained on: the store's views rendered by
pyrender (the store's own), by MuJoCo, and the store's views under common corruptions.

``python -m bench.renderers --data data/doors --frontend runs/frontend_s0 --doors 200 --out DIR``
writes ``DIR/contact_sheet.png`` (the first ``--sheet`` test doors' first four views: pyrender's
row, MuJoCo's, then each corruption's at the middle severity) and ``DIR/renderers.json`` and
``DIR/renderers.md``: for the store's images, MuJoCo's renders and each corruption of
:mod:`bench.corruptions` at each of its three severities, the front-end's keypoint error [px] on
the views the labels call visible (median per keypoint) and its error on the handle offset and
the width (RMSE in units of each one's spread over the training doors), on the first ``--doors``
test doors. Without ``--frontend`` only the contact sheet is drawn; ``--corruptions`` names
fewer corruptions (``none``: no corruption).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bench.corruptions import CORRUPTIONS, SEVERITIES, corrupt
from doors.atomic import save_figure, write_json, write_text
from doors.cli import ArgumentParser, needs_extra, options_parser, reports_errors, run_cli
from doors.config_flags import check_positive, from_flags
from doors.errors import DoorError
from learning.errors import LearningError

with needs_extra(__name__, "learning"):
    from doors.data.integrity import read_split
    from doors.data.keypoints import KEYPOINTS
    from doors.data.mujoco_render import render_stored_views
    from doors.data.store import open_store, open_test_split, read_config
    from learning.frontend import GEOMETRY, GeometryReader, load_reader

PROG = "python -m bench.renderers"
READ = ("handle_offset", "width")
"""The geometry the report gives for each renderer (the reward hinges on the handle offset)."""


def frontend_errors(
    reader: GeometryReader, images: np.ndarray, split: Any, n: int, m: int
) -> dict[str, Any]:
    """The front-end's keypoint error [px] (median per keypoint over the visible labels) and
    geometry error [spread] of ``images`` (n, m, 64, 64, 3) of the first test doors."""
    reading = reader.read(images)
    labels = read_split(split, "keypoints", slice(n))[:, :m]
    seen = read_split(split, "keypoint_visible", slice(n))[:, :m]
    distance = np.sqrt(np.square(reading.keypoints - labels).sum(-1))
    spread = np.asarray(reader.frontend.scale.std)
    names = list(GEOMETRY)
    geometry = {}
    for name in READ:
        truth = read_split(split, f"params/{name}", slice(n))
        error = reading.geometry[name] - truth
        geometry[name] = float(np.sqrt(np.mean(error**2)) / spread[names.index(name)])
    return {
        "keypoint_median_px": {
            name: float(np.median(distance[..., k][seen[..., k]]))
            for k, name in enumerate(KEYPOINTS)
        },
        "geometry_error_spread": geometry,
    }


def contact_sheet(rows: dict[str, np.ndarray], path: Path) -> None:
    """Each door's first four views, a row per kind of images (``rows``: name -> (doors, m, H,
    W, 3), the same doors)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    first = next(iter(rows.values()))
    doors, views, kinds = first.shape[0], min(4, first.shape[1]), len(rows)
    fig, axes = plt.subplots(
        kinds * doors, views, figsize=(1.6 * views, 1.65 * kinds * doors), squeeze=False
    )
    for d in range(doors):
        for v in range(views):
            for row, (name, images) in enumerate(rows.items()):
                ax = axes[kinds * d + row, v]
                ax.imshow(images[d, v])
                ax.set_xticks([])
                ax.set_yticks([])
                if v == 0:
                    ax.set_ylabel(f"door {d}\n{name}", fontsize=7)
    fig.suptitle("The same views: the store's, MuJoCo's and corrupted", fontsize=9)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - 0.35 / fig.get_figheight()))  # room for the title
    save_figure(fig, path, dpi=60)  # noisy corrupted views compress badly: a smaller file


def markdown_table(report: dict[str, Any]) -> str:
    """The report as a table: a row per kind of images."""
    lines = [
        f"Front-end `{report['frontend']}` on the first {report['doors']} test doors of "
        f"`{report['data']}` ({report['views_per_door']} views each); `{report['command']}`.",
        "",
        "| images | keypoint median error [px] (" + ", ".join(KEYPOINTS) + ") | "
        "handle offset error [spread] | width error [spread] |",
        "|---|---|---|---|",
    ]
    for name, errors in report["images"].items():
        keypoints = ", ".join(f"{v:.2f}" for v in errors["keypoint_median_px"].values())
        geometry = errors["geometry_error_spread"]
        lines.append(
            f"| {name} | {keypoints} | {geometry['handle_offset']:.3f} | {geometry['width']:.3f} |"
        )
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class Options:
    """The flags of ``python -m bench.renderers``."""

    data: str = "data/doors"
    """a 64 px store with keypoint labels"""
    frontend: str | None = None
    """a trained front-end directory (learning.frontend)"""
    doors: int = 200
    """test doors read by the front-end"""
    sheet: int = 6
    """test doors on the contact sheet"""
    corruptions: tuple[str, ...] = tuple(CORRUPTIONS)
    """the corruptions of the store's images to measure (default: all; none: none)"""
    out: str = "runs/renderers"
    """output directory"""

    def __post_init__(self) -> None:
        check_positive(self, "doors", "sheet")


def build_parser() -> ArgumentParser:
    parser = options_parser(
        Options(),
        prog=PROG,
        description=__doc__.split("\n\n")[0],
        choices={"corruptions": [*CORRUPTIONS, "none"]},
        described={"frontend": "None", "corruptions": str(list(CORRUPTIONS))},
    )
    return parser


@reports_errors(PROG, DoorError, LearningError)
def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = from_flags(parser, parser.parse_args(argv), Options)
    corruptions = [name for name in args.corruptions if name != "none"]
    config, split = read_config(open_store(args.data)), open_test_split(args.data)
    n = min(args.doors if args.frontend else args.sheet, config.n_test)
    m = config.images
    stored = read_split(split, "images", slice(n))
    images = {"store": stored, "mujoco": render_stored_views(config, "test", n, m, progress=True)}
    for name in corruptions:
        for severity in SEVERITIES:
            images[f"{name} {severity}"] = corrupt(stored, name, severity)
    out = Path(args.out)
    sheet = {"pyrender": stored, "MuJoCo": images["mujoco"]}
    middle = SEVERITIES[len(SEVERITIES) // 2]
    sheet.update({f"{name} {middle}": images[f"{name} {middle}"] for name in corruptions})
    contact_sheet({k: v[: args.sheet] for k, v in sheet.items()}, out / "contact_sheet.png")
    if args.frontend:
        reader = load_reader(args.frontend)
        command = f"{PROG} --data {args.data} --frontend {args.frontend} --doors {n}"
        if corruptions != list(CORRUPTIONS):
            command += f" --corruptions {' '.join(corruptions or ['none'])}"
        report = {
            "command": command,
            "data": args.data,
            "frontend": args.frontend,
            "doors": n,
            "views_per_door": m,
            "images": {
                name: frontend_errors(reader, views, split, n, m) for name, views in images.items()
            },
        }
        write_json(out / "renderers.json", report)
        table = markdown_table(report)
        write_text(out / "renderers.md", table)
        print(table, end="")
    print(f"-> {out}")
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
