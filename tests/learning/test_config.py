"""learning.config: every run configuration committed under docs/results loads as it was saved."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from learning.config import TrainConfig
from learning.errors import ConfigError

RESULTS = Path(__file__).resolve().parents[2] / "docs" / "results"


ADDED_SINCE = {"frontend": None, "phase_cache": None, "step_budget": None}
"""Fields added after some committed runs, with the value those runs were trained with (their
default): ``frontend`` is read only by the -geo models; ``phase_cache`` changes no value. The
committed files are left as their runs wrote them."""


def test_every_committed_run_config_loads_and_names_every_field():
    paths = sorted(RESULTS.glob("**/runs/*/config.json"))
    assert paths, f"no run configurations under {RESULTS}"
    for path in paths:
        saved = json.loads(path.read_text())
        loaded = TrainConfig.from_dict(saved).to_dict()
        for name, value in ADDED_SINCE.items():
            if name not in saved:
                assert loaded.pop(name) == value, (path, name)
        # Every other field is written down: none of these runs depends on a default that may
        # change.
        assert loaded == saved, path


def test_unknown_keys_are_refused_and_missing_ones_take_the_defaults():
    with pytest.raises(ConfigError, match="unknown TrainConfig keys: bogus"):
        TrainConfig.from_dict({"bogus": 1})
    with pytest.raises(ConfigError, match="unknown ModelConfig keys: wide"):
        TrainConfig.from_dict({"model_config": {"wide": True}})
    saved = {"model": "np", "model_config": {"channels": [8, 16]}}
    cfg = TrainConfig.from_dict(saved)
    assert cfg.model == "np" and cfg.model_config.channels == (8, 16) and cfg.lr == TrainConfig.lr
    assert saved == {"model": "np", "model_config": {"channels": [8, 16]}}  # left as it was
