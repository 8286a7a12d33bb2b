"""What a trained model's door context holds: a linear read-out of it, frozen.

``python -m bench.readout --run runs/ssnp_k0.1_s0 --data data/doors``

The model's context of each door (``Predictor.model.context(images)``: the SSNP's and the NS's
c = E[q(c | X)], a -geo model's (c, g), the probe's parameter estimates) is computed, without
gradients, for the first ``--doors`` training doors and every test door. A ridge regression
(closed form, ``--ridge`` times the identity, on standardised contexts) fitted on the training
doors then reads each door parameter from it; the printout and ``--out`` (JSON) give each
parameter's RMSE on the test doors in units of its spread over the training doors (0 exact, 1
no better than the mean), as ``learning.evaluate``'s ``param_error``. Whether the unsupervised
autoencoding of the paper's SSNP carries the door's geometry at all is what this answers.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass

import numpy as np

from doors.atomic import write_json
from doors.cli import ArgumentParser, needs_extra, run_cli
from doors.config_flags import add_flags, from_flags
from doors.errors import DoorError

with needs_extra(__name__, "learning"):
    import torch

    import learning
    from bench.probe_encoders import load_split
    from learning.errors import LearningError
    from learning.interface import DoorModel

SHOWN = ("handle_offset", "width", "hinge_side", "handle_height", "opening_limit")
_CHUNK = 100


def _context(model: DoorModel, images: torch.Tensor) -> torch.Tensor:
    context = model.context(images)
    if context is None:
        raise LearningError(f"{model.name} reads no door context: nothing to read out")
    return context


@torch.no_grad()
def contexts(model: DoorModel, images: np.ndarray) -> np.ndarray:
    """The model's context of every door of ``images`` (N, m, H, W, 3), float64 (N, D)."""
    model.eval()
    parts = [
        _context(model, torch.from_numpy(images[i : i + _CHUNK])).double().numpy()
        for i in range(0, len(images), _CHUNK)
    ]
    return np.concatenate(parts)


def linear_readout(
    train: tuple[np.ndarray, np.ndarray],
    test: tuple[np.ndarray, np.ndarray],
    names: list[str],
    ridge: float,
) -> dict[str, float]:
    """Test RMSE per parameter (in training spreads) of a ridge regression from context to
    the standardised parameters, fitted on ``train`` (contexts (N, D), parameters (N, P))."""
    x_mean, x_std = train[0].mean(0), train[0].std(0)
    x_std[x_std == 0] = 1.0
    y_mean, y_std = train[1].mean(0), train[1].std(0)
    y_std[y_std == 0] = 1.0

    def design(x):
        return np.concatenate([(x - x_mean) / x_std, np.ones((len(x), 1))], 1)

    a = design(train[0])
    penalty = ridge * len(a) * np.eye(a.shape[1])
    penalty[-1, -1] = 0.0  # the intercept is not shrunk
    weights = np.linalg.solve(a.T @ a + penalty, a.T @ ((train[1] - y_mean) / y_std))
    error = np.sqrt((((design(test[0]) @ weights) - (test[1] - y_mean) / y_std) ** 2).mean(0))
    return {name: float(e) for name, e in zip(names, error, strict=True)}


@dataclass(frozen=True)
class Options:
    """The flags of ``python -m bench.readout`` besides ``--run``."""

    data: str = "data/doors"
    """door store"""
    doors: int = 8000
    """training doors (default: all)"""
    ridge: float = 1e-3
    """ridge penalty per door"""
    threads: int = 2
    """torch CPU threads"""
    out: str | None = None
    """also write the errors to this JSON file"""


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="python -m bench.readout",
        description="Fit a linear read-out of a trained model's door context to the door "
        "parameters on training doors; print its per-parameter test error (in spreads).",
        formatter_class=argparse.HelpFormatter,  # the help strings name their defaults
    )
    parser.add_argument(
        "--run", required=True, help="run directory written by learning.train (default: None)"
    )
    add_flags(parser, Options(), described={"out": "None"})
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    options = from_flags(parser, args, Options)
    torch.set_num_threads(options.threads)
    try:
        predictor = learning.load(args.run)
        if not predictor.model.uses_images:
            parser.fail(f"{predictor.model_name} reads no images: it has no image context")
        train_images, train_params, names = load_split(options.data, "train", options.doors)
        test_images, test_params, _ = load_split(options.data, "test", None)
        train = (contexts(predictor.model, train_images), train_params)
        test = (contexts(predictor.model, test_images), test_params)
    except (LearningError, DoorError) as exc:
        parser.fail(str(exc))
    errors = linear_readout(train, test, names, options.ridge)
    result = {
        "run": args.run,
        "data": options.data,
        "model": predictor.model_name,
        "context_dim": int(train[0].shape[1]),
        "train_doors": len(train[0]),
        "test_doors": len(test[0]),
        "ridge": options.ridge,
        "test_error": errors,
    }
    print(json.dumps({k: v for k, v in result.items() if k != "test_error"}))
    print("  ".join(f"{name} {errors[name]:.3f}" for name in SHOWN))
    if options.out:
        write_json(options.out, result)
    return 0


if __name__ == "__main__":
    run_cli(main)
