"""The deployment on a run and a store: the test doors read, the run opened, the files written.

:func:`adapt_run_dir` is what ``python -m learning.adapt`` does: open the run on the store's
test split (:func:`learning.driver.open_run`), meet the test doors in the simulator
(:func:`learning.adapt.loop.adapt_run`), and write ``adapt.json``, ``adapt.png`` and
``adapt.md``, each atomically (``doors.atomic``).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, cast

import numpy as np
import zarr

import planning
from doors import DoorParams
from doors.atomic import write_json, write_text
from learning.adapt.config import DEFAULTS, STRATEGIES, AdaptConfig
from learning.adapt.loop import Doors, Simulator, adapt_run
from learning.driver import open_run
from learning.errors import EvaluationError
from learning.report.adapt import adapt_markdown, plot_strategies
from learning.test_doors import n_test_doors, read_doors
from planning.presets import infer_preset


def load_test_doors(split: zarr.Group, images_per_door: int, max_doors: int | None = None) -> Doors:
    """The first ``max_doors`` test doors (:func:`learning.test_doors.read_doors`), with their
    ``doors.DoorParams`` for the simulator."""
    doors = slice(n_test_doors(split, max_doors))
    batch = read_doors(split, doors, images_per_door, door_params=True)
    return Doors(
        images=batch.images,
        params=list(batch.door_params or ()),
        optimal_reward=batch.optimal_reward.astype(np.float64),
    )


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
    progress: bool = False,
) -> dict[str, Any]:
    """Load a run, adapt on the dataset's test doors in the simulator, write JSON, PNG, MD."""
    opened = open_run(run_dir, data_dir, images_per_door)
    doors = load_test_doors(opened.split, opened.images_per_door, max_doors)
    space = planning.ActionSpace(preset or doors_preset(doors.params))
    simulate = cast(Simulator, planning.rewards)  # rewards only: its outcomes=False
    result = adapt_run(
        opened.model, doors, strategies, simulate, space.sample, config, progress=progress
    )
    # The store as given (a path relative to where the command ran), no machine's absolute path.
    result = {"run": str(opened.run), "data": opened.data, **result}
    out = Path(out)
    write_json(out / "adapt.json", result)
    plot_strategies(result, out / "adapt.png")
    write_text(out / "adapt.md", adapt_markdown(result, "adapt.png") + "\n")
    return result
