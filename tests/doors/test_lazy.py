"""doors.lazy: names imported on first access, kept, and unknown names refused."""

from __future__ import annotations

import sys
import types

import pytest

from doors.lazy import lazy_getattr


def test_a_lazy_name_is_imported_on_first_access_and_kept(monkeypatch):
    package = types.ModuleType("fake_package")
    monkeypatch.setitem(sys.modules, "fake_package", package)
    package.__getattr__ = lazy_getattr("fake_package", {"dumps": "json"})
    assert "dumps" not in vars(package)
    import json

    assert package.dumps is json.dumps
    assert vars(package)["dumps"] is json.dumps  # kept: __getattr__ is not asked again
    with pytest.raises(AttributeError, match="module 'fake_package' has no attribute 'loads'"):
        _ = package.loads
