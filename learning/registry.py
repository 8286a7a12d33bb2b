"""The models by name and what the rest of the package needs to know about each: the one list.

The paper's ``ssnp``, ``np`` and ``ns``, and the references ``oracle`` and ``probe`` that see the
doors' true parameters in training (learning/reference.py). Training reads how each trains
(its default epochs, whether it pretrains), ``learning.experiments`` which ones adapt, the report
their labels, colours and which are references. Pure data: reading it needs no torch. The
classes that implement the models are in :mod:`learning.models`.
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


REGISTRY: tuple[ModelInfo, ...] = (
    ModelInfo("ssnp", "SSNP", "C0", epochs=12),
    ModelInfo("np", "NP", "C1", epochs=200),
    ModelInfo("ns", "NS (finetuned)", "C2", epochs=12, pretrains=True, adapts=False),
    ModelInfo(
        "oracle", "oracle (true params)", "C3", epochs=200, reference=True, labeled_steps=7000
    ),
    ModelInfo(
        "probe",
        "probe (params from images)",
        "C7",
        epochs=8,
        pretrains=True,
        reference=True,
        labeled_steps=7000,
    ),
)
"""Every model, in the order of figures and tables."""

MODELS = tuple(m.name for m in REGISTRY)
ADAPTING_MODELS = tuple(m.name for m in REGISTRY if m.adapts)
_BY_NAME = {m.name: m for m in REGISTRY}


def info(name: str) -> ModelInfo:
    """The model called ``name`` (one of :data:`MODELS`; anything else is a KeyError)."""
    return _BY_NAME[name]
