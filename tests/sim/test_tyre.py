"""The tyre on its test rig: physical signs, linear-range stiffnesses within ±20 % of the
parameters, the friction limit, the relaxation length; and its parameters' validation."""

import math

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.sim.tyre import TyreParams
from odobench.sim.tyre_rig import TyreRig, measure
from odobench.sim.vehicle import Vehicle


@pytest.fixture(scope="module")
def rig_result():
    return measure(Vehicle().tyre)


def test_lateral_force_opposes_the_slip_angle(rig_result):
    lateral = rig_result["curves"]["lateral"]
    moving = lateral.slip != 0
    assert np.all(np.sign(lateral.force[moving]) == -np.sign(lateral.slip[moving]))
    np.testing.assert_allclose(lateral.measured_slip, lateral.slip, atol=math.radians(0.01))


def test_a_driving_wheel_turns_faster_than_the_ground(rig_result):
    """Positive slip ratio (wheel surface faster than the ground) pushes the wheel forwards."""
    longitudinal = rig_result["curves"]["longitudinal"]
    small = np.abs(longitudinal.slip) >= 0.001
    assert np.all(np.sign(longitudinal.force[small]) == np.sign(longitudinal.slip[small]))
    assert np.all(np.sign(longitudinal.measured_slip[small]) == np.sign(longitudinal.slip[small]))


def test_stiffnesses_and_limit_match_the_parameters(rig_result):
    p, got = rig_result["params"], rig_result["measured"]
    for key in ("cornering_stiffness_per_load", "slip_stiffness_per_load"):
        assert got[key] == pytest.approx(p[key], rel=0.2), key
    assert got["friction_limit"] == pytest.approx(p["friction"], rel=0.02)
    assert got["relaxation_lateral_m"] == pytest.approx(p["relaxation_lateral_m"], rel=0.2)
    # the rig carries the vehicle's static front wheel load
    assert got["wheel_load_n"] == pytest.approx(1540 * 9.81 * 1.45 / 2.70 / 2, rel=0.02)


def test_the_rig_measures_what_the_parameters_say():
    """A changed tyre gives the changed stiffness: the rig measures, it does not echo."""
    tyre = TyreParams(cornering_stiffness=14.0, slip_stiffness=22.0, friction=0.6)
    rig = TyreRig(tyre)
    alpha = np.radians([-0.5, -0.25, 0.25, 0.5])
    kappa = np.array([-0.004, -0.002, 0.002, 0.004])
    lat = rig.lateral_curve(alpha)
    lon = rig.longitudinal_curve(kappa)
    assert -lat.stiffness_per_load(math.radians(1)) == pytest.approx(14.0, rel=0.2)
    assert lon.stiffness_per_load(0.005) == pytest.approx(22.0, rel=0.2)
    sliding = rig.lateral_curve(np.radians([15.0]))
    assert abs(sliding.force[0]) / sliding.load[0] == pytest.approx(0.6, rel=0.02)


def test_the_vehicle_reads_its_tyre_from_the_model():
    assert Vehicle().tyre == TyreParams()  # models/vehicle.xml holds the documented defaults


@pytest.mark.parametrize(
    ("field", "value"),
    [("cornering_stiffness", 0.0), ("friction", math.nan), ("relaxation_lateral", -1.0),
     ("slip_stiffness", True), ("damping_ratio", 5.0)],
)  # fmt: skip
def test_bad_tyre_parameters_are_refused(field, value):
    with pytest.raises(OdobenchError, match=field):
        TyreParams(**{field: value})
