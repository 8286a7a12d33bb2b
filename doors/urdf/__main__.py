"""``python -m doors.urdf``: write the URDF (or MJCF) of a sampled or given door or slider.

python -m doors.urdf --preset busybox --seed 3 -o door.urdf
python -m doors.urdf --mechanism slider --seed 3 -o slider.urdf   # a prismatic slider
python -m doors.urdf --seed 3 --format mjcf -o door.xml   # MuJoCo's MJCF (the physics extra)
python -m doors.urdf --params params.json            # a door from a JSON parameter file
python -m doors.urdf --seed 3 --print-params         # the sampled parameters as JSON

Without ``-o`` (or with ``-o -``) the file goes to stdout. Bad input is one line on stderr and
exit status 2: a negative seed, a name that is not an XML name, ``--params`` with ``--preset`` or
``--seed`` (which only choose a sampled door), ``-o`` into a folder that does not exist, an
unknown ``--mechanism``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from doors.atomic import write_text
from doors.cli import ArgumentParser, random_seed, run_cli
from doors.errors import DoorError
from doors.mechanism import MECHANISM_PRESETS, MECHANISMS, sample_mechanism
from doors.mjcf import mechanism_mjcf
from doors.urdf import load_params_file, mechanism_urdf

FORMATS = {"urdf": mechanism_urdf, "mjcf": mechanism_mjcf}
DEFAULT_MECHANISM = "door"
DEFAULT_PRESET = "busybox"
DEFAULT_SEED = 0
STDOUT = "-"
"""``-o -``: write to stdout, as without ``-o``."""


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="python -m doors.urdf",
        description="Generate the URDF (or MJCF) of a procedural door or slider: sampled from a "
        "preset and a seed, or read from a JSON parameter file. Writes to stdout unless -o is "
        "given.",
    )
    parser.add_argument(
        "--mechanism",
        choices=MECHANISMS,
        default=DEFAULT_MECHANISM,
        help="door (revolute, the default) or slider (prismatic)",
    )
    presets = sorted({name for names in MECHANISM_PRESETS.values() for name in names})
    parser.add_argument(
        "--preset", help=f"one of {', '.join(presets)} ({DEFAULT_PRESET} if not given)"
    )
    parser.add_argument(
        "--seed",
        type=random_seed,
        help=f"random seed of the door (or slider), a non-negative integer ({DEFAULT_SEED} if not "
        "given)",
    )
    parser.add_argument(
        "--params", metavar="JSON", help="build this door (or slider) instead of sampling one"
    )
    parser.add_argument(
        "-o",
        "--output",
        metavar="FILE",
        help="write the file here (atomically, into an existing folder); '-' is stdout",
    )
    parser.add_argument(
        "--print-params",
        action="store_true",
        help="print the parameters as JSON on stdout (the URDF or MJCF then goes only to -o, "
        "if given)",
    )
    parser.add_argument(
        "--name", help="the URDF robot (MJCF model) name, an XML name (default: the mechanism)"
    )
    parser.add_argument(
        "--format",
        choices=sorted(FORMATS),
        default="urdf",
        help="urdf, or mjcf: MuJoCo's compilation of the URDF (needs the physics extra)",
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.params is not None and (args.preset is not None or args.seed is not None):
        parser.fail("--params gives the door: --preset and --seed only choose a sampled one")
    to_file = args.output not in (None, STDOUT)
    if args.output == STDOUT and args.print_params:
        parser.fail("-o - and --print-params would both write to stdout: give -o a file")
    if to_file and not Path(args.output).parent.is_dir():
        parser.fail(f"cannot write {args.output}: folder {Path(args.output).parent} does not exist")
    try:
        if args.params is not None:
            params = load_params_file(args.params, args.mechanism)
        else:
            rng = np.random.default_rng(DEFAULT_SEED if args.seed is None else args.seed)
            params = sample_mechanism(args.mechanism, rng, args.preset or DEFAULT_PRESET)
        text = FORMATS[args.format](params, args.name)
        if to_file:
            write_text(args.output, text)
    except (DoorError, OSError) as error:
        parser.fail(str(error))
    if args.print_params:
        print(json.dumps(params.to_dict(), indent=2))
    elif not to_file:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    run_cli(main)
