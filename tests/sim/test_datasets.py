"""DSA and DSE: feasibility, known ends, totals near Table 5, coverage, cache, CLI."""

import itertools
import json
import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.sim.coverage import coverage
from odobench.sim.datasets import Dataset, load_dataset
from odobench.sim.dsa import SCENARIOS, dsa_maneuvers
from odobench.sim.dse import DSEParams, dse_maneuver, split_segments
from odobench.sim.feasible import FeasibleSet, feasible_set_for
from odobench.sim.maneuver import Hold, planned_path

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def feasible(vehicle):
    return feasible_set_for(vehicle.geometry.r_xy)


def test_feasibility_matches_an_independent_icr_computation(feasible):
    rng = np.random.default_rng(0)
    v = rng.uniform(-2.2, 2.2, 20000)
    beta = rng.uniform(-1.7, 1.7, 20000)
    omega = rng.uniform(-1.0, 1.0, 20000)
    # ICR of the twist: the point of the vehicle plane at rest, p = (−v_y, v_x) / ω; its y:
    vx = v * np.cos(beta)
    with np.errstate(divide="ignore", invalid="ignore"):
        icr_y = np.where(omega != 0, vx / omega, np.inf)
    outside_wheel_lines = np.abs(icr_y) >= 0.8
    lateral_ok = np.abs(v * omega) <= 0.5
    expected = (
        (np.abs(v) <= 7 / 3.6) & (np.abs(beta) <= np.pi / 2) & outside_wheel_lines & lateral_ok
    )
    np.testing.assert_array_equal(feasible.contains(v, omega, beta, tol=0.0), expected)
    assert expected.sum() > 1000 and (~expected).sum() > 1000


def test_feasible_boundary_is_on_the_bound(feasible):
    v, beta, w = feasible.boundary(9, 7)
    assert np.all(feasible.contains(v, w, beta))
    assert not np.any(feasible.contains(v, w * 1.01 + np.sign(w) * 1e-6, beta) & (w != 0))
    assert feasible.omega_max == pytest.approx(math.sqrt(0.5 / 0.8))


def test_dsa_has_35_maneuvers_from_8_scenarios_near_table_5(datasets):
    dsa = datasets["DSA"].cases
    assert len(dsa) == 35
    assert len(SCENARIOS) == 8
    assert min(Counter(m.scenario for m in dsa_maneuvers_of(dsa)).values()) >= 4
    assert sum(d.distance for d in dsa) == pytest.approx(515, rel=0.2)
    assert sum(d.duration for d in dsa) == pytest.approx(603, rel=0.2)


def dsa_maneuvers_of(drives):
    from odobench.sim.drive import default_vehicle

    maneuvers = dsa_maneuvers(default_vehicle().geometry)
    assert [m.name for m in maneuvers] == [d.name for d in drives]
    return maneuvers


def test_every_dsa_maneuver_ends_in_its_parking_space(datasets):
    for m, d in zip(dsa_maneuvers_of(datasets["DSA"].cases), datasets["DSA"].cases, strict=True):
        _, plan = planned_path(m.maneuver)
        assert math.hypot(d.x[-1] - plan[-1, 0], d.y[-1] - plan[-1, 1]) < 0.20, m.name
        assert abs(math.degrees(d.yaw[-1] - plan[-1, 2])) < 2.0, m.name
        assert abs(d.v[-1]) < 0.01, f"{m.name} ends at rest"


def test_dse_states_are_feasible_and_totals_near_table_5(datasets, vehicle, feasible):
    maneuver, states = dse_maneuver(vehicle.geometry, feasible)
    assert np.all(feasible.contains(states[:, 0], states[:, 1], states[:, 2]))
    holds = [s for s in maneuver.steps if isinstance(s, Hold)]
    assert len(holds) == len(states) > 20
    assert all(h.duration == 5.0 and h.ramp == 3.0 for h in holds)
    dse = datasets["DSE"]
    assert sum(d.distance for d in dse.cases) == pytest.approx(219, rel=0.2)
    assert sum(d.duration for d in dse.cases) == pytest.approx(264, rel=0.2)


def test_dse_segments(datasets):
    segs = datasets["DSE"].cases
    assert all(25.0 <= s.distance <= 25.05 for s in segs[:-1])  # 25 m, plus under a sample
    assert 0 < segs[-1].distance <= 25.05
    source = datasets["DSE"].sources[0]
    for a, b in itertools.pairwise(segs):  # each starts where the last ended
        assert (a.x[-1], a.y[-1], a.yaw[-1]) == (b.x[0], b.y[0], b.yaw[0])
        assert b.t[0] == 0.0 and b.dist[0] == 0.0
    assert segs[-1].x[-1] == source.x[-1]


def test_dse_covers_more_and_more_evenly_than_dsa(datasets, feasible):
    dsa = coverage(datasets["DSA"].cases, feasible)
    dse = coverage(datasets["DSE"].cases, feasible)
    assert dse.coverage > dsa.coverage
    assert dse.homogeneity_cv < dsa.homogeneity_cv


def test_generation_is_deterministic(vehicle, feasible):
    a, sa = dse_maneuver(vehicle.geometry, feasible)
    b, sb = dse_maneuver(vehicle.geometry, feasible)
    assert a == b and np.array_equal(sa, sb)
    assert dsa_maneuvers(vehicle.geometry) == dsa_maneuvers(vehicle.geometry)


def test_second_load_comes_from_the_cache(datasets, drive_cache):
    again = load_dataset("DSE", cache=drive_cache, world="ideal")
    assert again.cached == 1
    # a world of other calibrations, same physics: the same file, the world it was asked for
    paper = load_dataset("DSE", cache=drive_cache, world="paper")
    assert paper.cached == 1 and paper.sources[0].meta.world["name"] == "paper"
    for a, b in zip(again.cases, datasets["DSE"].cases, strict=True):
        np.testing.assert_array_equal(a.x, b.x)


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: DSEParams(states_per_axis=-3), "states_per_axis"),
        (lambda: DSEParams(hold_s=0.0), "hold_s"),
        (lambda: DSEParams(transition_s=math.nan), "transition_s"),
        (lambda: DSEParams(segment_m=-1.0), "segment_m"),
        (lambda: FeasibleSet(r_y=0.8, a_y_max=0.0), "a_y_max"),
        (lambda: FeasibleSet(r_y=0.8, a_y_max=-1.0), "a_y_max"),
        (lambda: Dataset.parse("DSX"), "DSA or DSE"),
    ],
)
def test_bad_parameters(make, field):
    with pytest.raises(OdobenchError, match=field):
        make()


def test_bad_segment_length(datasets):
    with pytest.raises(OdobenchError, match="segment_m"):
        split_segments(datasets["DSE"].sources[0], 0.0)


def test_make_datasets_cli(tmp_path, drive_cache, datasets, odobench_cli):
    out = tmp_path / "ds"
    r = odobench_cli("datasets", "--out", out, "--json", "--cache", drive_cache, "--world", "ideal")
    assert r.returncode == 0, r.stderr
    table = json.loads(r.stdout)
    assert table["DSA"]["maneuvers"] == 35 and table["DSE"]["maneuvers"] == len(
        datasets["DSE"].cases
    )
    assert {"distance_m", "duration_s", "coverage"} <= set(table["DSE"])
    assert table["DSA"]["cached"] == 35  # everything came from the cache
    for name in ("state_coverage.png", "dse_path.png", "dsa_gallery.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert (out / name).stat().st_size > 20000
    assert json.loads((out / "datasets.json").read_text())["DSE"] == table["DSE"]
