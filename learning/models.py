"""The classes of the models by name (the names and what each model is: learning/registry.py;
the interface every class implements: learning/interface.py).

A new model is one module (its class, a :class:`~learning.interface.DoorModel`) and one
:class:`~learning.registry.ModelInfo`. A built-in model's entry names its class
(``ModelInfo.implementation``), imported on first use; a plugin hands its class to
:func:`register_model` with its entry. From then on ``learning.train``, ``learning.evaluate``,
``learning.adapt``, ``learning.experiments`` and ``learning.report`` take it by name.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator
from contextlib import contextmanager

from learning import registry
from learning.config import ModelConfig
from learning.interface import DoorModel
from learning.registry import ModelInfo, info

_HANDED: dict[str, type[DoorModel]] = {}
"""The classes handed to :func:`register_model`, by name."""


def model_class(name: str) -> type[DoorModel]:
    """The class of the model called ``name`` (a KeyError for an unknown one)."""
    if name in _HANDED:
        return _HANDED[name]
    implementation = info(name).implementation
    if implementation is None:
        raise KeyError(f"{name!r} names no class; register it with learning.models.register_model")
    module, _, attribute = implementation.partition(":")
    cls: type[DoorModel] = getattr(importlib.import_module(module), attribute)
    return cls


def register_model(model: ModelInfo, cls: type[DoorModel]) -> None:
    """Add a model: its registry entry and its class (whose ``name`` must be the entry's)."""
    if cls.name != model.name:
        raise ValueError(f"class {cls.__name__} is called {cls.name!r}, the entry {model.name!r}")
    registry.register(model)
    _HANDED[model.name] = cls


def unregister_model(name: str) -> None:
    """Remove a model added by :func:`register_model`."""
    registry.unregister(name)
    _HANDED.pop(name, None)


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
    cls = model_class(name)
    if about.params or (about.frontend and param_dim):
        return cls(cfg, feature_dim, param_dim)
    return cls(cfg, feature_dim)
