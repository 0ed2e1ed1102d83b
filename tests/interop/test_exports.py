"""matpg.interop names its exports as the other sub-packages do (tests/test_layout.py)."""

import importlib

import pytest


def test_every_export_resolves():
    module = importlib.import_module("matpg.interop")
    for name in module.__all__:
        assert getattr(module, name) is not None, name
    with pytest.raises(AttributeError, match="has no attribute"):
        module.no_such_name  # noqa: B018
