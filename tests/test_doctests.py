"""The Examples sections of the public API's docstrings run as tests (they are the API's first documentation)."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "cagekit.kinematics.handfile",
    "cagekit.geometry.shapes",
    "cagekit.energy.reference",
    "cagekit.energy.fast",
    "cagekit.energy.field",
    "cagekit.metrics.ball",
    "cagekit.metrics.scores",
    "cagekit.caging.cage",
    "cagekit.design.topologies",
    "cagekit.spatial.handfile",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    flags = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
    result = doctest.testmod(importlib.import_module(name), optionflags=flags)
    assert result.attempted > 0, f"{name} has no docstring examples"
    assert result.failed == 0
