"""Shared tiny fixtures."""

import warnings

import numpy as np
import pytest

warnings.filterwarnings("ignore", message=".*settotalmass.*")


@pytest.fixture
def rng():
    """A seeded generator (seed 1234)."""
    return np.random.default_rng(1234)
