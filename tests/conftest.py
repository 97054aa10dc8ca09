"""Shared fixtures: each reference maneuver is simulated once per test session."""

import pytest

from sim.drive import default_vehicle, simulate
from sim.library import REFERENCE, maneuver_by_name


@pytest.fixture(scope="session")
def vehicle():
    return default_vehicle()


@pytest.fixture(scope="session")
def drives():
    """name -> (Maneuver, Drive) for every reference maneuver."""
    out = {}
    for name in REFERENCE:
        m = maneuver_by_name(name)
        out[name] = (m, simulate(m).drive)
    return out
