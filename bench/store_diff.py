"""How far a store's images are from what the generator renders now: the first doors of a split
re-rendered at the store's own configuration (``doors.data.generation.render_door``) and
compared with the stored images, pixel by pixel.

    .venv/bin/python -m bench.store_diff data/doors_varied --doors 320

Prints the doors and images compared, how many images differ, and how many pixels (positions
whose colour differs in any channel). The generator is deterministic, so a store that the code
it is compared with generated differs in nothing; one generated before a change of the renderer
or of the look shows how much that change moved its images. About a tenth of a second of one
core per door of ten 64 px images.
"""

from __future__ import annotations

from dataclasses import dataclass

from doors.cli import needs_extra, options_parser, reports_errors, run_cli
from doors.config_flags import check_positive, from_flags
from doors.errors import DatasetError

with needs_extra(__name__, "data"):
    from doors.data.generation import render_door
    from doors.data.render import shared_renderer
    from doors.data.store import open_store, read_config, store_array, store_group

PROG = "python -m bench.store_diff"


@dataclass(frozen=True)
class Options:
    """The flags of ``python -m bench.store_diff`` (beside the store's directory)."""

    doors: int = 100
    """doors to compare"""
    split: str = "train"
    """the store's split"""

    def __post_init__(self) -> None:
        check_positive(self, "doors")


def differences(path: str, split: str, doors: int) -> tuple[int, int, int, int]:
    """The doors and images compared, the images that differ and the pixels that differ."""
    root = open_store(path)
    config = read_config(root)
    stored = store_array(store_group(root, split), "images")
    n = min(doors, config.n_doors(split))
    renderer = shared_renderer(config.resolution, config.resolution, config.shading == "lit")
    images = pixels = 0
    for index in range(n):
        *_, views = render_door(config, split, index, renderer)
        changed = (views["rgb"] != stored[index]).any(axis=-1)  # (m, H, W)
        images += int(changed.any(axis=(1, 2)).sum())
        pixels += int(changed.sum())
    return n, n * config.images, images, pixels


@reports_errors(PROG, DatasetError)
def main(argv: list[str] | None = None) -> int:
    parser = options_parser(
        Options(),
        prog=PROG,
        description="Re-render a store's first doors and count the images and pixels that"
        " differ from the stored ones.",
        choices={"split": ("train", "test")},
    )
    parser.add_argument("store", help="the store's directory (doors.generate's --out)")
    args = parser.parse_args(argv)
    options = from_flags(parser, args, Options)
    n, compared, images, pixels = differences(args.store, options.split, options.doors)
    print(
        f"{args.store} ({options.split}, first {n} doors, {compared} images): {images} images"
        f" differ, {pixels} pixels in all"
    )
    return 0


if __name__ == "__main__":
    run_cli(main, "data")
