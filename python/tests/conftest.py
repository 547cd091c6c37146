"""Shared fixtures: the repository's scene files."""

from pathlib import Path

import pytest

SCENES = Path(__file__).resolve().parents[2] / "scenes"


@pytest.fixture
def scenes() -> Path:
    return SCENES
