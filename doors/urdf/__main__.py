"""``python -m doors.urdf``: write the URDF (or MJCF) of a sampled or given door.

python -m doors.urdf --preset busybox --seed 3 -o door.urdf
python -m doors.urdf --seed 3 --format mjcf -o door.xml   # MuJoCo's MJCF (the physics extra)
python -m doors.urdf --params params.json            # a door from a JSON parameter file
python -m doors.urdf --seed 3 --print-params         # the sampled parameters as JSON
"""

from __future__ import annotations

import json
import sys

import numpy as np

from doors.atomic import write_text
from doors.cli import ArgumentParser, run_cli
from doors.errors import DoorError
from doors.mjcf import door_mjcf
from doors.params import PRESETS, DoorParams
from doors.urdf import door_urdf, load_params_file

FORMATS = {"urdf": door_urdf, "mjcf": door_mjcf}


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="python -m doors.urdf",
        description="Generate the URDF (or MJCF) of a procedural door: sampled from a preset and "
        "a seed, or read from a JSON parameter file. Writes to stdout unless -o is given.",
    )
    parser.add_argument("--preset", default="busybox", help=f"one of {', '.join(PRESETS)}")
    parser.add_argument("--seed", type=int, default=0, help="random seed of the door")
    parser.add_argument("--params", metavar="JSON", help="build this door instead of sampling")
    parser.add_argument("-o", "--output", metavar="FILE", help="write the file here (atomically)")
    parser.add_argument(
        "--print-params",
        action="store_true",
        help="print the door's parameters as JSON on stdout (the URDF or MJCF then goes "
        "only to -o, if given)",
    )
    parser.add_argument("--name", default="door", help="the URDF robot (MJCF model) name")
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
    try:
        if args.params:
            params = load_params_file(args.params)
        else:
            params = DoorParams.sample(np.random.default_rng(args.seed), args.preset)
        text = FORMATS[args.format](params, args.name)
        if args.output:
            write_text(args.output, text)
    except (DoorError, OSError) as error:
        parser.fail(str(error))
    if args.print_params:
        print(json.dumps(params.to_dict(), indent=2))
    elif not args.output:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    run_cli(main)
