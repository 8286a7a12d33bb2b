"""How much room a dataset store takes: the whole store and each array, on disk.

    .venv/bin/python -m bench.store_size data/doors

Walks the store (``python -m doors.generate``'s output) and sums, per array name over the
splits (``train/keypoints`` and ``test/keypoints`` are ``keypoints``), the space its files and
folders take on disk (allocated blocks, as ``du`` counts them) and their sizes (``du
--apparent-size``), in MB of 10^6 bytes. The keypoint labels are ``keypoints`` and
``keypoint_visible`` together. A measurement of this filesystem: its block size adds to each
of the store's many small files.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

from doors.cli import ArgumentParser, needs_extra, reports_errors, run_cli
from doors.errors import DatasetError

with needs_extra(__name__, "data"):
    from doors.data.store import open_store

PROG = "python -m bench.store_size"

KEYPOINT_LABELS = ("keypoints", "keypoint_visible")


def sizes(store: Path) -> tuple[Counter[str], Counter[str], int]:
    """Bytes on disk and apparent bytes per array name (the store's own metadata and folders
    under ``""``), and the number of files, folders included (the store's own as ``du``)."""
    disk: Counter[str] = Counter()
    content: Counter[str] = Counter()
    files = 0
    for path in [store, *store.rglob("*")]:
        if path.is_symlink() or not (path.is_file() or path.is_dir()):
            continue
        parts = path.relative_to(store).parts
        name = parts[1] if len(parts) > 2 else ""  # split/array/...: that array's
        stat = path.stat()
        disk[name] += stat.st_blocks * 512
        content[name] += stat.st_size
        files += 1
    return disk, content, files


def megabytes(n: int) -> str:
    return f"{n / 1e6:.1f} MB"


@reports_errors(PROG, DatasetError)
def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(
        prog=PROG,
        description="Print a dataset store's size on disk, whole and per array.",
    )
    parser.add_argument("store", help="the store's directory (doors.generate's --out)")
    args = parser.parse_args(argv)
    store = Path(args.store)
    open_store(store)  # a DatasetError, in one line, for what is not a store
    disk, content, files = sizes(store)
    print(
        f"{store}: {megabytes(sum(disk.values()))} on disk"
        f" ({megabytes(sum(content.values()))} apparent, {files} files and folders)"
    )
    for name, used in disk.most_common():
        shown = name or "(the rest)"
        print(f"  {shown:20} {megabytes(used):>10} on disk, {megabytes(content[name])} apparent")
    labels = [disk[name] for name in KEYPOINT_LABELS], [content[name] for name in KEYPOINT_LABELS]
    print(
        f"keypoint labels ({', '.join(KEYPOINT_LABELS)}): {megabytes(sum(labels[0]))} on disk"
        f" ({megabytes(sum(labels[1]))} apparent)"
    )
    return 0


if __name__ == "__main__":
    run_cli(main, "data")
