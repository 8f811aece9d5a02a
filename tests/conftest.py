"""Shared fixtures. `SHARED` is ../shared beside the repository (override: POLINAV_SHARED)."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("POLINAV_SHARED", ROOT.parent / "shared"))
DATA = ROOT / "data"


@pytest.fixture
def shared_data() -> Path:
    """The ../shared/data folder, or a skip saying why it is needed."""
    path = SHARED / "data"
    if not path.is_dir():
        pytest.skip(f"needs ../shared test data (not part of the repository); not found at {path}")
    return path
