"""Shared fixtures: each reference maneuver is simulated once per test session."""

import pytest
from odobench.sim.drive import default_vehicle, simulate
from odobench.sim.library import REFERENCE, maneuver_by_name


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


@pytest.fixture(scope="session")
def drive_cache(tmp_path_factory):
    """A Drive cache of this test session only."""
    return tmp_path_factory.mktemp("drive-cache")


@pytest.fixture(scope="session")
def datasets(drive_cache):
    """DSA and DSE simulated once per session: name -> DatasetDrives."""
    from odobench.sim.datasets import load_dataset

    return {name: load_dataset(name, cache=drive_cache) for name in ("DSA", "DSE")}
