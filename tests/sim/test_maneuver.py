"""Maneuver profiles: start and end at rest, bounded acceleration, validated input."""

import math

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.sim.library import REFERENCE, maneuver_by_name
from odobench.sim.maneuver import Hold, Maneuver, PieceKind, Stop


@pytest.mark.parametrize("name", list(REFERENCE))
def test_profile_starts_and_ends_at_rest_with_bounded_acceleration(name):
    m = maneuver_by_name(name)
    t = np.arange(0, m.duration + 0.5, 1e-3)
    vx, vy, omega = m.twist(t)
    for a in (vx, vy, omega):
        assert a[0] == 0 and a[-1] == 0
    accel = np.hypot(np.diff(vx), np.diff(vy)) / 1e-3
    assert accel.max() <= m.accel_max * 1.001
    assert (np.abs(np.diff(omega)) / 1e-3).max() <= m.yaw_accel_max * 1.001


@pytest.mark.parametrize(
    ("name", "distance"), [("straight", 10), ("crab90", 10), ("reverse", 10), ("diagonal45", 10)]
)
def test_target_profile_covers_the_stated_distance(name, distance):
    m = maneuver_by_name(name)
    t = np.arange(0, m.duration, 1e-3)
    vx, vy, _ = m.twist(t)
    assert np.hypot(vx, vy).sum() * 1e-3 == pytest.approx(distance, rel=1e-3)


def test_spin_targets_half_a_turn_with_stops_around_it():
    m = maneuver_by_name("spin")
    t = np.arange(0, m.duration, 1e-3)
    assert m.twist(t)[2].sum() * 1e-3 == pytest.approx(math.pi, rel=1e-3)
    kinds = [p.kind for p in m.pieces]
    assert kinds[0] is PieceKind.STOP and kinds[-1] is PieceKind.STOP


def test_unknown_maneuver_name_lists_the_known_ones():
    with pytest.raises(OdobenchError, match=r"unknown name 'nope'.*straight"):
        maneuver_by_name("nope")


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        (dict(v=1.0, beta=math.radians(91), omega=0.0, duration=1.0), "beta"),
        (dict(v=math.nan, beta=0.0, omega=0.0, duration=1.0), "v"),
        (dict(v=1.0, beta=0.0, omega=math.inf, duration=1.0), "omega"),
        (dict(v=1.0, beta=0.0, omega=0.0, duration=-1.0), "duration"),
        (dict(v=0.0, beta=0.0, omega=0.0, duration=1.0), "Stop"),
    ],
)
def test_bad_hold_names_the_field(kwargs, field):
    with pytest.raises(OdobenchError, match=field):
        Hold(**kwargs)


def test_bad_stop_and_maneuver():
    with pytest.raises(OdobenchError, match="duration"):
        Stop(0.0)
    with pytest.raises(OdobenchError, match="steps"):
        Maneuver("empty", ())
    with pytest.raises(OdobenchError, match="accel_max"):
        Maneuver("m", (Hold(1.0, 0.0, 0.0, 1.0),), accel_max=0.0)
