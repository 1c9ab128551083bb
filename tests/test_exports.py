"""Every exported name of every package resolves (a hand-kept __all__ must not drift)."""

import importlib

import pytest


@pytest.mark.parametrize("package", ["humanobs", "transfer", "robot", "scalegrasp"])
def test_all_names_resolve(package):
    mod = importlib.import_module(package)
    for name in getattr(mod, "__all__", []):
        assert hasattr(mod, name), f"{package}.__all__ lists {name!r} but it does not resolve"
