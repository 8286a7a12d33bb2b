"""The classes of the models by name (the names and what each model is: learning/registry.py;
the interface every class implements: learning/interface.py).

A new model is one module (its class, a :class:`~learning.interface.DoorModel`) and one
:class:`~learning.registry.ModelInfo`; :func:`register_model` adds both, and from then on
``learning.train``, ``learning.evaluate``, ``learning.adapt``, ``learning.experiments`` and
``learning.report`` take it by name.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from learning import registry
from learning.config import ModelConfig
from learning.geometric import NSGeo, ProbeGeo, SSNPGeo
from learning.interface import DoorModel
from learning.neural_process import NeuralProcess
from learning.reference import Oracle, Probe
from learning.registry import ModelInfo, info
from learning.ssnp import SSNP
from learning.statistician import NSBaseline

_CLASSES: dict[str, type[DoorModel]] = {
    cls.name: cls
    for cls in (SSNP, NeuralProcess, NSBaseline, Oracle, Probe, SSNPGeo, NSGeo, ProbeGeo)
}


def model_class(name: str) -> type[DoorModel]:
    """The class of the model called ``name`` (a KeyError for an unknown one)."""
    return _CLASSES[name]


def register_model(model: ModelInfo, cls: type[DoorModel]) -> None:
    """Add a model: its registry entry and its class (whose ``name`` must be the entry's)."""
    if cls.name != model.name:
        raise ValueError(f"class {cls.__name__} is called {cls.name!r}, the entry {model.name!r}")
    registry.register(model)
    _CLASSES[model.name] = cls


def unregister_model(name: str) -> None:
    """Remove a model added by :func:`register_model`."""
    registry.unregister(name)
    _CLASSES.pop(name, None)


@contextmanager
def registered_model(model: ModelInfo, cls: type[DoorModel]) -> Iterator[None]:
    """The model registered for the duration of a ``with`` block (tests, experiments)."""
    register_model(model, cls)
    try:
        yield
    finally:
        unregister_model(model.name)


def build_model(name: str, cfg: ModelConfig, feature_dim: int, param_dim: int = 0) -> DoorModel:
    """A freshly initialised model of the given name; ``param_dim`` is the width of what the
    models that read a door's description take: its parameters (``ModelInfo.params``) or the
    geometry front-end's reading (``ModelInfo.frontend``; 0: ``GEOMETRY``'s width)."""
    about = info(name)
    if about.params or (about.frontend and param_dim):
        return _CLASSES[name](cfg, feature_dim, param_dim)
    return _CLASSES[name](cfg, feature_dim)
