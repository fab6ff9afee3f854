"""Shared test settings: a fixed-seed generator and the shipped CASPR sample models."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

# MoorPy calls breakpoint() on some error paths; make that a no-op in the tests.
os.environ.setdefault("PYTHONBREAKPOINT", "0")

# Beside the checkout, or beside the folder of its git worktrees.
SHARED_MODELS = next(
    (
        p / "shared" / "data" / "caspr-models"
        for p in Path(__file__).resolve().parents[2:4]
        if (p / "shared" / "data" / "caspr-models").is_dir()
    ),
    Path(__file__).resolve().parents[2] / "shared" / "data" / "caspr-models",
)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20131103)


@pytest.fixture(scope="session")
def caspr_models() -> Path:
    """Folder of the CASPR sample models (CoGiRo, FAST, IPAnema 2) beside the checkout."""
    if not SHARED_MODELS.is_dir():
        pytest.skip(f"CASPR sample models not found at {SHARED_MODELS}")
    return SHARED_MODELS


@pytest.fixture(scope="session")
def cogiro_measurements() -> Path:
    """The laser-tracker measurements of the paper's Table I shared beside the checkout."""
    path = SHARED_MODELS.parent / "cogiro-measurements" / "table1-odd-poses.csv"
    if not path.is_file():
        pytest.skip(f"shared measurements not found at {path}")
    return path
