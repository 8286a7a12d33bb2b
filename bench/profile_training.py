"""Where a training step's time goes: the SSNP's step and the NS's pretraining step, part by part.

    python -m bench.profile_training --data data/doors                # 1 and 2 threads
    python -m bench.profile_training --data data/doors --ops          # also torch.profiler's ops

Each part is timed on its own, on a real batch of the store (the loader's first batches of a
10 %-labeled SSNP epoch), at the shapes the step gives it; the median of ``--repeats`` calls:

- ``load``: the next batch from the door loader (store read, decode, collate) and its tensors;
- ``prepare``: uint8 images (B, m, H, W, 3) -> float (B·m, 3, s, s) (``prepare_images``);
- ``encoder`` / ``decoder``: the image encoder's and decoder's forward and backward;
- ``reward loss``: the action model's L_a on the batch's labeled doors, forward and backward;
- ``optimiser``: gradient clipping and the Adam step;
- ``action steps``: the SSNP's ``action_steps`` steps of its action model alone (each forward,
  backward, clip and Adam);
- ``rest``: the whole step, timed end to end, less the parts above that it contains (the
  statistician's latents, likelihood and KLs, and Python's own overhead);
- ``per epoch``: validation and the epoch-start encoding of the labeled doors, divided by the
  epoch's steps.

Parts timed alone do not sum exactly to a step (caches are warmer, allocations differ); the
``step`` row is the step itself. Writes ``--out`` (JSON) and prints a Markdown table.
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from doors.atomic import write_json
from doors.cli import needs_extra, options_parser, run_cli
from doors.config_flags import from_flags

with needs_extra(__name__, "learning"):
    import torch

    from learning.config import TrainConfig
    from learning.data import Featurizer
    from learning.modules import prepare_images
    from learning.training.loop import PhaseTraining, context_batches, start_run
    from learning.training.plan import prepare
    from learning.training.schedule import phases
    from learning.training.validation import contexts

PARTS = ("load", "prepare", "encoder", "decoder", "reward loss", "optimiser", "action steps")


def median_ms(function: Callable[[], Any], repeats: int) -> float:
    """Median wall milliseconds of ``function()`` over ``repeats`` calls after two warm-ups."""
    for _ in range(2):
        function()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def _backward(output: torch.Tensor) -> None:
    output.backward(torch.ones_like(output))


def first_phase(model_name: str, data: str, threads: int, out: Path):
    """learning.train's first phase of ``model_name`` at the defaults, 10 % labeled, run
    directory ``out``: (the run, the phase, its training, a generator, the first batch and
    the loader's iterator of the following ones)."""
    torch.set_num_threads(threads)
    cfg = TrainConfig(model=model_name, data=data, out=str(out), device="cpu", threads=threads)
    plan = prepare(cfg, overwrite=True)
    torch.manual_seed(0)
    run = start_run(plan, Featurizer(plan.dataset.preset, plan.dataset.primitives))
    phase = phases(run.model, plan.cfg)[0]
    training = PhaseTraining(run, phase, 0, None)
    generator = torch.Generator().manual_seed(0)
    loader = iter(training._batches(0, generator))
    return run, phase, training, generator, next(loader), loader


def profile_model(model_name: str, data: str, threads: int, repeats: int) -> dict[str, Any]:
    """Milliseconds per training step of each part (see the module docstring) of the first
    phase of ``model_name`` ('ssnp' or 'ns') at the defaults, 10 % labeled."""
    with tempfile.TemporaryDirectory(prefix="profile-") as out:
        run, phase, training, generator, batch, loader = first_phase(
            model_name, data, threads, Path(out)
        )
        return _profile(run, phase, training, generator, batch, loader, repeats)


def _profile(run, phase, training, generator, batch, loader, repeats: int) -> dict[str, Any]:
    cfg = run.plan.cfg
    model, stat = run.model, run.model.statistician
    model.train()
    size = stat.image_size
    x = prepare_images(batch.images, size).flatten(0, 1)
    latent = torch.randn(x.shape[0], stat.decoder.net[0].in_features, requires_grad=True)
    parts: dict[str, float] = {}
    parts["load"] = median_ms(lambda: next(loader), repeats)
    parts["prepare"] = median_ms(lambda: prepare_images(batch.images, size), repeats)
    parts["encoder"] = median_ms(lambda: _backward(stat.encoder(x)), repeats)
    parts["decoder"] = median_ms(lambda: _backward(stat.decoder(latent)), repeats)
    optimizer = training.optimizer

    def clip_and_step() -> None:
        torch.nn.utils.clip_grad_norm_(phase.parameters, cfg.grad_clip)
        optimizer.step()

    parts["optimiser"] = median_ms(clip_and_step, repeats)

    def step() -> None:
        loss, _ = phase.loss(batch, 1.0, generator)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        clip_and_step()

    parts["step"] = median_ms(step, repeats)
    steps = training.steps_per_epoch
    if phase.action_steps:
        labeled = batch.select(torch.nonzero(batch.labeled).flatten())
        context = contexts(model, labeled)
        model.train()
        parts["reward loss"] = median_ms(
            lambda: _backward(
                model.actions.loss(labeled.features, labeled.rewards, context, 1.0, generator)[
                    0
                ].sum()
            ),
            repeats,
        )
        action_batches = context_batches(model, training.action_doors, cfg.batch_size, generator)
        model.train()

        def action_steps() -> None:
            for _ in range(phase.action_steps):
                loss, _ = model.action_loss(next(action_batches), 1.0, generator)
                optimizer.zero_grad(set_to_none=True)
                loss.backward()
                clip_and_step()

        parts["action steps"] = median_ms(action_steps, repeats)
        encode = median_ms(lambda: contexts(model, training.action_doors), 3)
    else:
        parts["reward loss"] = parts["action steps"] = encode = 0.0
    validate = median_ms(training.validate, 3) if phase.predicts else 0.0
    parts["per epoch"] = (validate + encode) / steps
    inside = ("prepare", "encoder", "decoder", "reward loss", "optimiser")
    parts["rest"] = parts["step"] - sum(parts[p] for p in inside)
    parts["total"] = parts["load"] + parts["step"] + parts["action steps"] + parts["per epoch"]
    return {
        "model": cfg.model,
        "threads": cfg.threads,
        "steps_per_epoch": steps,
        "images_per_step": batch.n_images,
        "images_per_second": 1e3 * batch.n_images / parts["total"],
        "ms": parts,
    }


def op_table(data: str, threads: int, steps: int = 5) -> str:
    """torch.profiler's table of the SSNP step's most expensive ops (self CPU time)."""
    from torch.profiler import ProfilerActivity, profile

    with tempfile.TemporaryDirectory(prefix="profile-") as out:
        _, phase, training, generator, batch, _ = first_phase("ssnp", data, threads, Path(out))
        training.run.model.train()

        def step() -> None:
            loss, _ = phase.loss(batch, 1.0, generator)
            training.optimizer.zero_grad(set_to_none=True)
            loss.backward()
            training.optimizer.step()

        step()
        with profile(activities=[ProfilerActivity.CPU], record_shapes=True) as prof:
            for _ in range(steps):
                step()
    return prof.key_averages(group_by_input_shape=True).table(
        sort_by="self_cpu_time_total", row_limit=15, max_name_column_width=32
    )


def markdown(results: list[dict[str, Any]]) -> str:
    """One column per (model, threads), one row per part: ms per step (share of the total)."""
    head = [f"{r['model']}, {r['threads']} thread{'s' * (r['threads'] > 1)}" for r in results]
    lines = [
        "| part | " + " | ".join(head) + " |",
        "|---|" + "---|" * len(results),
    ]
    for part in (*PARTS, "rest", "per epoch", "step", "total"):
        cells = []
        for r in results:
            ms = r["ms"][part]
            share = "" if part in ("step", "total") else f" ({100 * ms / r['ms']['total']:.0f} %)"
            cells.append(f"{ms:.1f}{share}")
        lines.append(f"| {part} | " + " | ".join(cells) + " |")
    lines.append(
        "| images per second | "
        + " | ".join(f"{r['images_per_second']:,.0f}" for r in results)
        + " |"
    )
    return "\n".join(lines)


@dataclass(frozen=True)
class Options:
    """The flags of ``python -m bench.profile_training``."""

    data: str = "data/doors"
    """the door store"""
    threads: tuple[int, ...] = (1, 2)
    """torch threads"""
    models: tuple[str, ...] = ("ssnp", "ns")
    repeats: int = 10
    """timed calls per part"""
    ops: bool = False
    """also print torch.profiler's ops"""
    out: str | None = None
    """write the figures here (JSON)"""


def main(argv: list[str] | None = None) -> int:
    parser = options_parser(
        Options(),
        prog="python -m bench.profile_training",
        description=__doc__.splitlines()[0],
        choices={"models": ["ssnp", "ns"]},
        switches=["ops"],
        described={"threads": "[1, 2]", "models": "", "ops": "False", "out": "None"},
    )
    args = from_flags(parser, parser.parse_args(argv), Options)
    if not Path(args.data, "zarr.json").is_file():
        parser.error(f"--data {args.data} is not a door store (python -m doors.generate)")
    results = [
        profile_model(model, args.data, threads, args.repeats)
        for threads in args.threads
        for model in args.models
    ]
    print(markdown(results))
    if args.ops:
        for threads in args.threads:
            print(f"\nSSNP step, {threads} thread(s), ops by self CPU time:")
            print(op_table(args.data, threads))
    if args.out:
        write_json(Path(args.out), {"load_average": os.getloadavg()[0], "results": results})
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
