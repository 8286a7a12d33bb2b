"""The deployment on a run and a store: the test doors read, the run opened, the files written.

:func:`adapt_run_dir` is what ``python -m learning.adapt`` does: open the run on the store's
test split (:func:`learning.driver.open_run`), meet the test doors in the simulator
(:func:`learning.adapt.record.adapt_run`), and write ``adapt.json``, ``adapt.png`` and
``adapt.md``, each atomically (``doors.atomic``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from functools import partial
from pathlib import Path
from typing import Any, cast

import numpy as np
import zarr

import planning
from doors import DoorParams
from doors.atomic import write_json, write_text
from doors.cli import needs_extra
from doors.data.store import GenerateConfig, open_store, read_config
from doors.engine import Engine
from learning.adapt.config import DEFAULTS, AdaptConfig
from learning.adapt.loop import Doors, Simulator
from learning.adapt.optima import EXECUTED, SCREENED, engine_optima
from learning.adapt.record import adapt_run
from learning.driver import open_run
from learning.errors import EvaluationError
from learning.held_out import n_test_doors, read_doors
from learning.report.adapt import adapt_markdown, plot_strategies
from learning.strategies import STRATEGIES
from planning.executors import make_executor
from planning.presets import infer_preset

with needs_extra(__name__, "learning"):
    from tqdm import tqdm

DEFAULT_OPTIMUM_CACHE = "runs/optima"
"""Where the engines' per-door optima are cached (``--optimum-cache``)."""


def load_test_doors(
    split: zarr.Group,
    images_per_door: int,
    max_doors: int | None = None,
    rendered_by: GenerateConfig | None = None,
    progress: bool = False,
) -> Doors:
    """The first ``max_doors`` test doors (:func:`learning.held_out.read_doors`), with their
    ``doors.DoorParams`` for the simulator; given the store's ``rendered_by`` configuration,
    their images rendered afresh by MuJoCo (``doors.data.mujoco_render.render_stored_views``)
    instead of the stored ones."""
    doors = slice(n_test_doors(split, max_doors))
    batch = read_doors(split, doors, images_per_door, door_params=True)
    images = batch.images
    if rendered_by is not None:
        from doors.data.mujoco_render import render_stored_views  # [physics], named if missing

        images = render_stored_views(rendered_by, "test", len(images), images_per_door, progress)
    return Doors(
        images=images,
        params=list(batch.door_params or ()),
        optimal_reward=batch.optimal_reward.astype(np.float64),
    )


def failed_doors(result: dict[str, Any], params: Sequence[DoorParams]) -> list[dict[str, Any]]:
    """The doors an engine failed on under any strategy, with the strategies and their whole
    parameters: reported, never counted as solved or unsolved."""
    failed: dict[int, list[str]] = {}
    for name, strategy in result["strategies"].items():
        for door in strategy["failed"]:
            failed.setdefault(door, []).append(name)
    return [
        {"door": door, "strategies": names, "params": params[door].to_dict()}
        for door, names in sorted(failed.items())
    ]


def doors_preset(params: Sequence[DoorParams]) -> str:
    """The preset of the doors (as ``planning.rewards`` infers it), which must be shared."""
    presets = sorted({infer_preset(p) for p in params})
    if len(presets) != 1:
        raise EvaluationError(f"the test doors mix presets {presets}; pass --preset")
    return presets[0]


def adapt_run_dir(
    run_dir: str | Path,
    data_dir: str | Path,
    out: str | Path,
    strategies: Sequence[str] = STRATEGIES,
    config: AdaptConfig = DEFAULTS,
    *,
    preset: str | None = None,
    max_doors: int | None = None,
    images_per_door: int | None = None,
    optimum_cache: str | Path = DEFAULT_OPTIMUM_CACHE,
    progress: bool = False,
    engine: Engine | None = None,
) -> dict[str, Any]:
    """Load a run, adapt on the dataset's test doors with ``config.executor`` executing the
    tries, write JSON, PNG, MD. Under an engine each door's optimum comes from a sweep in it,
    cached in ``optimum_cache`` (learning.adapt.optima), the doors swept on ``engine``'s
    workers (``doors.engine``, entered by the caller) when it has any."""
    opened = open_run(run_dir, data_dir, images_per_door)
    rendered_by = read_config(open_store(data_dir)) if config.renderer == "mujoco" else None
    doors = load_test_doors(opened.split, opened.images_per_door, max_doors, rendered_by, progress)
    preset = preset or doors_preset(doors.params)
    stored = read_config(open_store(data_dir))
    space = planning.ActionSpace(preset, primitives=stored.action_space().primitives)
    with make_executor(config.executor, preset) as executor:
        optimum: dict[str, Any] = {"source": "the store's test/optimal_reward (analytic)"}
        if config.executor != "analytic":
            wrap = partial(tqdm, desc="optima", unit="door", leave=False, disable=not progress)
            found = engine_optima(executor, doors.params, preset, optimum_cache, wrap, engine)
            doors = dataclasses.replace(doors, optimal_reward=found)
            optimum = {
                "source": f"the best of a sweep in {config.executor} (learning.adapt.optima)",
                "screened": SCREENED,
                "executed": EXECUTED + 1,
            }
        simulate = cast(Simulator, executor.rewards)
        result = adapt_run(
            opened.model, doors, strategies, simulate, space.sample, config, progress=progress
        )
    # The store as given (a path relative to where the command ran), no machine's absolute path.
    result = {"run": str(opened.run), "data": opened.data, **result, "optimum": optimum}
    result["failed_doors"] = failed_doors(result, doors.params)
    out = Path(out)
    write_json(out / "adapt.json", result)
    plot_strategies(result, out / "adapt.png")
    write_text(out / "adapt.md", adapt_markdown(result, "adapt.png") + "\n")
    return result
