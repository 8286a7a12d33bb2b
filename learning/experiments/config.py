"""What the grid runs: its configuration (:class:`GridConfig`, the named :data:`PAPER` and
:data:`DEMO`), the defaults of its flags, and one run's place in it (:class:`RunSpec`)."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

from doors.config_flags import check_positive
from learning.errors import ConfigError
from learning.registry import adapting_models, grid_models

DEFAULT_FRACTIONS = (0.1, 0.25, 0.5)


DEFAULT_SEEDS = (0, 1, 2)


DEFAULT_IMAGES_PER_DOOR = (1, 2, 5, 10)


GRID_FIELDS = ("model", "data", "labeled", "seed", "out", "images_per_door", "phase_cache")
"""The TrainConfig fields each run's place in the grid sets."""


SHARED_FIELDS = ("epochs", "max_doors", "batch_size", "device")
"""The TrainConfig fields that have flags of their own here (learning.train's), for every run."""


GRID_FLAGS = (
    "data",
    "out",
    "runs_dir",
    "models",
    "fractions",
    "seeds",
    "images_per_door",
    "ablation_seeds",
    "jobs",
)
"""The GridConfig fields whose flags come first in ``--help``; the others sit with the flags
of the command they concern."""


ADAPT_FIELDS = ("steps", "cap")
"""The AdaptConfig fields that have flags here (``--adapt-steps``, ``--adapt-cap``); the others
are learning.adapt's defaults."""


DEMO_GENERATE = "python -m doors.generate --n 1000 --n-test 50 --resolution 32 --out data/demo"
"""The demo's dataset (``make demo`` runs it first); 32 pixels is what the models see anyway."""


@dataclass(frozen=True)
class GridConfig:
    """What the grid runs: the flags of ``python -m learning.experiments`` that are its own
    (``--field-name``). The fields it passes on are the other commands' configurations':
    ``TrainConfig`` (``--epochs``, ``--max-doors``, ``--batch-size``, ``--device``,
    ``--train-args``), ``EvaluateConfig`` and ``AdaptConfig`` (``--adapt-steps``,
    ``--adapt-cap``). :data:`PAPER` and :data:`DEMO` are the named configurations."""

    data: str = "data/doors"
    """Dataset store."""
    out: str = "reports/paper"
    """Report directory."""
    runs_dir: str | None = None
    """Where the runs live; None: OUT/runs."""
    models: tuple[str, ...] | None = None
    """Models of the main grid; None: the registry's grid (learning.registry.grid_models). The
    -geo models need a 64 px store; they and their geometry front-end (trained once per seed,
    into RUNS/frontend_s{seed}) train on DATA's doors in the varied look, which the grid
    generates beside DATA as DATA_varied (``frontend_store``), and are evaluated on DATA."""
    fractions: tuple[float, ...] = DEFAULT_FRACTIONS
    """Labeled fractions of the training doors."""
    seeds: tuple[int, ...] = DEFAULT_SEEDS
    """Seeds of the main grid."""
    images_per_door: tuple[int, ...] = DEFAULT_IMAGES_PER_DOOR
    """SSNP ablation values; the largest the dataset stores is the main grid's."""
    ablation_seeds: tuple[int, ...] | None = None
    """Seeds of the ablation's runs; None: the first of the seeds (its bands are then over
    test doors, as the appendix's figure)."""
    jobs: int = 1
    """Runs trained at once, each in its own process with cores/JOBS torch threads (what two
    jobs gain on a 2-core CPU: docs/benchmarks.md)."""
    epoch_scale: float | None = None
    """Scale each model's default epochs (and the NS finetuning's) by S, keeping their ratios:
    the quick-run knob; None: the defaults. A scaled model trains for its scaled
    ``ModelInfo.epochs`` at every fraction, the SSNP too (its default without a scale is a step
    budget, ``ModelInfo.budget_fraction``). The demo scales by 1: every model at its fixed
    epochs, the SSNP at 12."""
    max_test_doors: int | None = None
    """Evaluate on the first N test doors; None: all."""
    adapt_models: tuple[str, ...] | None = None
    """Models whose lowest-fraction, first-seed run runs learning.adapt (the flag with no
    model: none); None: those of the registry's grid that adapt."""
    adapt_doors: int | None = None
    """Adapt on the first N test doors; None: all."""

    def __post_init__(self) -> None:
        for f in self.fractions:
            if not 0.0 < f <= 1.0:
                raise ConfigError(f"fractions must lie in (0, 1], got {f:g}")
        if any(s < 0 for s in (*self.seeds, *(self.ablation_seeds or ()))):
            raise ConfigError("seeds must be non-negative")
        check_positive(
            self, "images_per_door", "jobs", "max_test_doors", "adapt_doors", error=ConfigError
        )
        if self.epoch_scale is not None and self.epoch_scale <= 0:
            raise ConfigError(f"epoch_scale must be positive, got {self.epoch_scale:g}")

    def main_models(self) -> tuple[str, ...]:
        """The models of the main grid (:attr:`models`, or the registry's grid)."""
        return tuple(grid_models()) if self.models is None else self.models

    def deployed_models(self) -> tuple[str, ...]:
        """The main grid's models the grid deploys (:attr:`adapt_models`, or those of the
        registry's grid that adapt)."""
        chosen = self.adapt_models
        if chosen is None:
            chosen = tuple(m for m in adapting_models() if m in grid_models())
        return tuple(m for m in chosen if m in self.main_models())

    def changes(self) -> dict[str, Any]:
        """The fields that differ from the defaults (:data:`PAPER`): field -> value."""
        return {
            f.name: getattr(self, f.name)
            for f in fields(self)
            if getattr(self, f.name) != getattr(PAPER, f.name)
        }


PAPER = GridConfig()
"""The paper's grid: every model, fraction and seed, at the models' default epochs."""


DEMO = GridConfig(
    data="data/demo",
    out="reports/demo",
    fractions=(0.1,),
    seeds=(0,),
    images_per_door=(1, 10),
    epoch_scale=1.0,
    adapt_doors=20,
)
"""``--demo``: the whole pipeline, every model at its default epochs on 1000 doors
(:data:`DEMO_GENERATE`) at the paper's headline fraction, 10 % labeled, in minutes on a 2-core
CPU (docs/benchmarks.md); flags given with it override its values (``--fractions 0.1 0.5``
adds a fraction)."""


@dataclass(frozen=True)
class RunSpec:
    """One training run of the grid."""

    model: str
    labeled: float
    seed: int
    images_per_door: int

    @property
    def name(self) -> str:
        return f"{self.model}_k{self.labeled:g}_s{self.seed}_m{self.images_per_door}"

    @classmethod
    def from_name(cls, name: str) -> RunSpec:
        """Inverse of :attr:`name`."""
        model, fraction, seed, images = name.split("_")
        return cls(model, float(fraction[1:]), int(seed[1:]), int(images[1:]))
