"""The store's views rendered by pyrender (the store's own) and by MuJoCo, side by side, and how
the geometry front-end reads each.

``python -m bench.renderers --data data/doors --frontend runs/frontend_s0 --doors 200 --out DIR``
writes ``DIR/contact_sheet.png`` (the first ``--sheet`` test doors' first four views, pyrender's
row above MuJoCo's) and ``DIR/renderers.json``: for each renderer, the front-end's keypoint error
[px] on the views the labels call visible (median per keypoint) and its error on the handle offset
and the width (RMSE in units of each one's spread over the training doors), on the first
``--doors`` test doors. Without ``--frontend`` only the contact sheet is drawn.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from doors.atomic import save_figure, write_json
from doors.cli import ArgumentParser, needs_extra, reports_errors, run_cli
from doors.errors import DoorError
from learning.errors import LearningError

with needs_extra(__name__, "learning"):
    from doors.data.integrity import read_split
    from doors.data.keypoints import KEYPOINTS
    from doors.data.mujoco_render import render_stored_views
    from doors.data.store import open_store, open_test_split, read_config
    from learning.frontend import GEOMETRY, load_reader

PROG = "python -m bench.renderers"
READ = ("handle_offset", "width")
"""The geometry the report gives for each renderer (the reward hinges on the handle offset)."""


def frontend_errors(
    frontend_dir: str, images: np.ndarray, split: Any, n: int, m: int
) -> dict[str, Any]:
    """The front-end's keypoint error [px] (median per keypoint over the visible labels) and
    geometry error [spread] of ``images`` (n, m, 64, 64, 3) of the first test doors."""
    reader = load_reader(frontend_dir)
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


def contact_sheet(pyrender: np.ndarray, mujoco: np.ndarray, path: Path) -> None:
    """Each door's first four views: pyrender's row, then MuJoCo's."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    doors, views = pyrender.shape[0], min(4, pyrender.shape[1])
    fig, axes = plt.subplots(2 * doors, views, figsize=(1.6 * views, 3.3 * doors))
    for d in range(doors):
        for v in range(views):
            for row, (images, name) in enumerate(((pyrender, "pyrender"), (mujoco, "MuJoCo"))):
                ax = axes[2 * d + row, v]
                ax.imshow(images[d, v])
                ax.set_xticks([])
                ax.set_yticks([])
                if v == 0:
                    ax.set_ylabel(f"door {d}\n{name}", fontsize=8)
    fig.suptitle("The same views: the store's pyrender images and MuJoCo's renders", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", default="data/doors", help="a 64 px store with keypoint labels")
    parser.add_argument("--frontend", help="a trained front-end directory (learning.frontend)")
    parser.add_argument("--doors", type=int, default=200, help="test doors read by the front-end")
    parser.add_argument("--sheet", type=int, default=6, help="test doors on the contact sheet")
    parser.add_argument("--out", default="runs/renderers", help="output directory")
    return parser


@reports_errors(PROG, DoorError, LearningError)
def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    for flag in ("doors", "sheet"):
        if getattr(args, flag) < 1:
            parser.fail(f"--{flag} must be at least 1, got {getattr(args, flag)}")
    config, split = read_config(open_store(args.data)), open_test_split(args.data)
    n = min(args.doors if args.frontend else args.sheet, config.n_test)
    m = config.images
    stored = read_split(split, "images", slice(n))
    rendered = render_stored_views(config, "test", n, m, progress=True)
    out = Path(args.out)
    contact_sheet(stored[: args.sheet], rendered[: args.sheet], out / "contact_sheet.png")
    if args.frontend:
        report = {
            "command": f"{PROG} --data {args.data} --frontend {args.frontend} --doors {n}",
            "doors": n,
            "views_per_door": m,
            "pyrender": frontend_errors(args.frontend, stored, split, n, m),
            "mujoco": frontend_errors(args.frontend, rendered, split, n, m),
        }
        write_json(out / "renderers.json", report)
        for name in ("pyrender", "mujoco"):
            print(name, report[name])
    print(f"-> {out}")
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
