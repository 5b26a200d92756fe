"""Fixtures for the simulated-world tests: the default world, read once, and variants."""

from __future__ import annotations

from dataclasses import replace

import pytest

from smtplan.sim.layout import WorldConfig
from smtplan.sim.worldfile import load_world_config


@pytest.fixture(scope="session")
def hospital() -> WorldConfig:
    """The default world file, read once."""
    return load_world_config()


@pytest.fixture
def still_tom(hospital: WorldConfig) -> WorldConfig:
    """The default world with a Tom who stays at his start until he is told to come."""
    return replace(hospital, tom=replace(hospital.tom, pause_ms=(10**9, 10**9)))
