"""Shared fixtures."""

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def oodsim_cmd():
    """The installed console script (same interpreter as the tests)."""
    return [str(Path(sys.executable).parent / "oodsim")]
