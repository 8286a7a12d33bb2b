"""The models by name and what the rest of the package needs to know about each: the one list.

The paper's ``ssnp``, ``np`` and ``ns``, the references ``oracle`` and ``probe`` that see the
doors' true parameters in training (learning/reference.py), and the models built on the geometry
front-end, ``ssnp-geo``, ``ns-geo`` and ``probe-geo`` (learning/geometric.py). Training reads
how each trains (its schedule, its default epochs), ``learning.experiments`` which ones adapt
and which make its default grid, the report their labels, colours and which are references.
Pure data: reading it needs no torch. The classes that implement the models are in
:mod:`learning.models`, the interface they share in :mod:`learning.interface`.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ModelInfo:
    """One model of the package."""

    name: str
    """What ``--model`` and every run directory call it."""
    label: str
    """Its name in figures and tables."""
    color: str
    """Its matplotlib colour in figures."""
    epochs: int
    """Default training epochs (of the first phase), over the doors that phase trains on:
    every training door for the SSNP and the pretraining phases, only the labeled ones for
    the others, which therefore need more (but much cheaper) epochs."""
    pretrains: bool = False
    """It trains in two phases: an image part on every training door, then, with that part
    frozen, a reward part on the labeled doors (``TrainConfig.finetune_epochs``)."""
    reference: bool = False
    """It sees the doors' true parameters in training: a reference, not a competitor (drawn
    dashed without bands, left out of the paper's claims)."""
    adapts: bool = True
    """Its prediction follows the door's interactions (a latent over reward functions), so
    ``learning.experiments`` runs the adaptive deployment with it by default."""
    labeled_steps: int | None = None
    """Default of ``TrainConfig.labeled_steps``: the most optimiser steps of its phase on the
    labeled doors (None: no cap). The references' cost would otherwise grow with the labeled
    fraction (epochs over a growing set); capped, it stays near the 10 % cost."""
    joint: bool = False
    """It trains in one phase over every training door, the image loss on all of them and
    the reward loss on the labeled ones, with ``TrainConfig.action_steps`` steps of the action
    model alone after each step (the SSNP's schedule). A model neither ``joint`` nor
    ``pretrains`` trains in one phase on the labeled doors only."""
    budget_fraction: float | None = None
    """For a ``joint`` model: its default schedule is a step budget, the optimiser steps that
    ``budget_epochs`` epochs take at this labeled fraction on the run's store, at every fraction
    (``TrainConfig.step_budget`` resolved by learning.train; an explicit ``epochs`` or
    ``step_budget`` overrides it). The SSNP's epoch holds every door plus the labeled ones
    repeated, so it shrinks as the fraction grows; on the default store equal steps keep its
    published regret at every fraction for two thirds of the 10 % steps
    (docs/results/ssnp_8_epochs/). None: train for ``epochs`` at every fraction."""
    budget_epochs: int | None = None
    """The epochs at ``budget_fraction`` that make the step budget. ``epochs`` stays the model's
    fixed schedule, which ``learning.experiments --epoch-scale`` scales and the demo trains by:
    on the demo's 1000 doors 8 epochs at 10 % are too few steps (docs/benchmarks.md)."""
    frontend: bool = False
    """It reads the geometry front-end (learning/frontend/, trained on the renderer's labels:
    simulator knowledge), loaded from ``TrainConfig.frontend`` when training starts."""
    params: bool = False
    """It reads the doors' true parameters in training (the store's ``params/<field>``): as
    its context (``oracle``) or as its reader's targets (``probe``)."""
    estimates_params: bool = False
    """Its context is an estimate of the door's standardised parameters
    (``Predictor.estimate_params``), so ``learning.evaluate`` reports their errors."""
    grid: bool = True
    """It is one of ``learning.experiments``' default models (``make reproduce``, the demo)."""
    main: bool = False
    """The paper's main model: the one the images-per-door ablation trains
    (``learning.experiments --images-per-door``) and the report's ablation figure draws. One
    model of the registry is."""
    implementation: str | None = None
    """``module:Class`` of its :class:`~learning.interface.DoorModel`, imported on first use
    (:func:`learning.models.model_class`); None for a model whose class is handed to
    :func:`learning.models.register_model` (a plugin's, a test's)."""


REGISTRY: tuple[ModelInfo, ...] = (
    ModelInfo(
        "ssnp",
        "SSNP",
        "C0",
        epochs=12,
        joint=True,
        budget_fraction=0.1,
        budget_epochs=8,
        main=True,
        implementation="learning.ssnp:SSNP",
    ),
    ModelInfo("np", "NP", "C1", epochs=200, implementation="learning.neural_process:NeuralProcess"),
    ModelInfo(
        "ns",
        "NS (finetuned)",
        "C2",
        epochs=12,
        pretrains=True,
        adapts=False,
        implementation="learning.statistician:NSBaseline",
    ),
    ModelInfo(
        "oracle",
        "oracle (true params)",
        "C3",
        epochs=200,
        reference=True,
        labeled_steps=7000,
        params=True,
        implementation="learning.reference:Oracle",
    ),
    ModelInfo(
        "probe",
        "probe (params from images)",
        "C7",
        epochs=8,
        pretrains=True,
        reference=True,
        labeled_steps=7000,
        params=True,
        estimates_params=True,
        implementation="learning.reference:Probe",
    ),
    # Built on the geometry front-end (simulator supervision; 64 px stores): not in the
    # default grid, whose record (docs/results/) is of the paper's models and references.
    ModelInfo(
        "ssnp-geo",
        "SSNP-geo",
        "C4",
        epochs=12,
        joint=True,
        frontend=True,
        grid=False,
        implementation="learning.geometric:SSNPGeo",
    ),
    ModelInfo(
        "ns-geo",
        "NS-geo (finetuned)",
        "C5",
        epochs=12,
        pretrains=True,
        adapts=False,
        frontend=True,
        grid=False,
        implementation="learning.geometric:NSGeo",
    ),
    ModelInfo(
        "probe-geo",
        "probe-geo (front-end geometry)",
        "C8",
        epochs=200,
        reference=True,
        labeled_steps=7000,
        frontend=True,
        grid=False,
        implementation="learning.geometric:ProbeGeo",
    ),
)
"""The package's own models, in the order of figures and tables."""

_MODELS: dict[str, ModelInfo] = {m.name: m for m in REGISTRY}
"""Every model known now: the package's, then those added by :func:`register`, in order."""


def register(model: ModelInfo) -> None:
    """Add a model to the registry (a plugin's or a test's); its class goes to
    :func:`learning.models.register_model`, which calls this. A taken name is a ValueError."""
    if model.name in _MODELS:
        raise ValueError(f"a model called {model.name!r} is registered already")
    _MODELS[model.name] = model


def unregister(name: str) -> None:
    """Remove a model added by :func:`register` (the package's own cannot be removed)."""
    if any(m.name == name for m in REGISTRY):
        raise ValueError(f"{name!r} is one of the package's own models")
    _MODELS.pop(name, None)


def models() -> tuple[str, ...]:
    """Every model's name, in the order of figures and tables."""
    return tuple(_MODELS)


def adapting_models() -> tuple[str, ...]:
    """The models whose prediction follows a door's interactions (:attr:`ModelInfo.adapts`)."""
    return tuple(name for name, m in _MODELS.items() if m.adapts)


def grid_models() -> tuple[str, ...]:
    """The models of ``learning.experiments``' default grid (:attr:`ModelInfo.grid`)."""
    return tuple(name for name, m in _MODELS.items() if m.grid)


def main_model() -> str:
    """The paper's main model (:attr:`ModelInfo.main`)."""
    return next(name for name, m in _MODELS.items() if m.main)


def info(name: str) -> ModelInfo:
    """The model called ``name`` (one of :func:`models`; anything else is a KeyError)."""
    return _MODELS[name]
