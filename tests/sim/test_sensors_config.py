"""Sensor classes, names, presets and their validation."""

import math

import pytest

from odobench.errors import OdobenchError
from odobench.sim.sensors.config import (
    GYRO_CLASSES,
    STEERING_DATASHEETS,
    GyroSpec,
    SensorConfig,
    SteeringSpec,
    WheelSpeedSpec,
    bis_from_arw,
    deg_per_h,
    deg_per_sqrt_h,
)


def test_class_name_round_trip():
    c = SensorConfig.parse("W5-S2-G4")
    assert str(c) == "W5-S2-G4" and c.classes == (5, 2, 4)
    assert c.wheel.ppr == 3840
    assert math.degrees(c.steering.accuracy) == pytest.approx(2.0)
    assert math.degrees(c.steering.resolution) == pytest.approx(0.1)
    assert c.gyro.arw == pytest.approx(deg_per_sqrt_h(1.0))
    assert c.gyro.bis == pytest.approx(deg_per_h(17.0))
    assert SensorConfig.parse(str(c)) == c


def test_unit_conversions():
    assert deg_per_sqrt_h(60.0) == pytest.approx(math.radians(1.0))  # 60 °/√h = 1 °/√s
    assert deg_per_h(3600.0) == pytest.approx(math.radians(1.0))


def test_bis_from_arw_hits_table_4_and_interpolates():
    for arw, bis, _ in GYRO_CLASSES.values():
        assert bis_from_arw(arw) == pytest.approx(bis)
    um7 = bis_from_arw(0.3)
    assert 3.6 < um7 < 10.0  # between classes 6 and 5


def test_real_presets_follow_table_6():
    um7, bno = SensorConfig.parse("real-um7"), SensorConfig.parse("real-bno055")
    for c in (um7, bno):
        assert c.wheel.ppr == 3840
        assert math.degrees(c.steering.accuracy) == pytest.approx(2.5)
        assert math.degrees(c.steering.resolution) == pytest.approx(0.1)
    assert um7.gyro.arw == pytest.approx(deg_per_sqrt_h(0.3))
    assert bno.gyro.arw == pytest.approx(deg_per_sqrt_h(1.0))
    assert bno.gyro.bis == pytest.approx(deg_per_h(17.0))
    assert um7.gyro.bis < bno.gyro.bis


def test_datasheet_catalogue_is_kept():
    lws = next(d for d in STEERING_DATASHEETS if d.model == "LWS")
    assert (lws.manufacturer, lws.accuracy_deg, lws.resolution_deg) == ("Bosch", 2.5, 0.1)
    assert len(STEERING_DATASHEETS) == 7


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("W9-S1-G1", "wheel class must be 1..5"),
        ("W1-S0-G1", "steering class must be 1..5"),
        ("W1-S1-G9", "gyro class must be 1..8"),
        ("W5S2G4", "expected W<1-5>"),
        ("real-xyz", "expected W<1-5>"),
        ("", "expected W<1-5>"),
    ],
)
def test_bad_names(text, match):
    with pytest.raises(OdobenchError, match=match):
        SensorConfig.parse(text)


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: WheelSpeedSpec(0), "ppr"),
        (lambda: WheelSpeedSpec(96.5), "ppr"),
        (lambda: SteeringSpec(-1.0, 0.001), "accuracy"),
        (lambda: SteeringSpec(0.01, 0.0), "resolution"),
        (lambda: GyroSpec(math.nan, 0, 0, 0), "arw"),
        (lambda: GyroSpec(0, -1.0, 0, 0), "bis"),
        (lambda: GyroSpec(0, 0, math.inf, 0), "rrw"),
        (lambda: GyroSpec(0, 0, 0, 0, bias=math.nan), "bias"),
        (lambda: GyroSpec.from_datasheet(-1.0, 1.0, 0.01), "arw_deg_per_sqrt_h"),
    ],
)
def test_bad_parameters_name_the_field(make, field):
    with pytest.raises(OdobenchError, match=field):
        make()
