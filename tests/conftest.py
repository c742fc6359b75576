"""Shared fixtures: a per-session cache folder and the data folders the tests read."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: test-only data (tests/data/README.md)
TEST_DATA = Path(__file__).resolve().parent / "data"

os.environ.setdefault("WAGON_ENV_CACHE", str(REPO / ".cache" / "wagon_env"))


@pytest.fixture(scope="session")
def data_dir() -> Path:
    """The reference data shipped with the package (wagon_env/data/README.md)."""
    from wagon_env.resources import data_dir

    return data_dir()


@pytest.fixture(scope="session")
def test_data_dir() -> Path:
    """The test-only data (tests/data/README.md)."""
    return TEST_DATA
