"""The world: its file, its fleet of calibrations, its physics, and what it does to odometry.

Known answers: each calibration draw has its documented spread and its own stream; compliance
steer is the aligning torque over the linkage's stiffness; the ideal world's plant is the
MJCF's to the last bit; in the realistic world dead reckoning from measured signals with the
nominal geometry does not close, by far more than in the ideal world.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.sim.drive import simulate
from odobench.sim.library import maneuver_by_name
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.sensors.corrupt import corrupt, fleet
from odobench.sim.tyre import GRAVITY
from odobench.sim.world import NAMED, SOURCES, World, load_world, parse_world

REALISTIC = load_world("realistic")


@pytest.fixture(scope="module")
def circles():
    """The circle in the ideal and the realistic world."""
    m = maneuver_by_name("circle")
    return {w: simulate(m, world=load_world(w)).drive for w in ("ideal", "realistic")}


def test_named_worlds_load_and_differ():
    worlds = [load_world(n) for n in NAMED]
    assert len({w.content_hash for w in worlds}) == 3
    assert load_world("paper").sources_on() == []
    assert load_world("ideal").sources_on() == ["gyro_rrw"]
    assert set(REALISTIC.sources_on()) == set(SOURCES) - {"low_mu"}


def test_a_world_file_names_the_bad_key(tmp_path):
    bad = tmp_path / "w.toml"
    bad.write_text('name = "w"\n[calibration]\nrolling_radius = 0.1\n')
    with pytest.raises(
        OdobenchError, match=r"w.toml.*\[calibration\] unknown key 'rolling_radius'"
    ):
        load_world(bad)
    bad.write_text('name = "w"\n[physics]\nbacklash_deg = 0.1\n')
    with pytest.raises(
        OdobenchError, match="backlash and pneumatic_trail need a steering_stiffness"
    ):
        load_world(bad)
    bad.write_text('name = "w"\n[latency.wheel]\nbase_ms = -1\n')
    with pytest.raises(
        OdobenchError, match=r"\[latency.wheel\] base_ms must be a finite number >= 0"
    ):
        load_world(bad)
    with pytest.raises(OdobenchError, match="--world: 'nowhere' is neither"):
        load_world("nowhere")


def test_the_hash_is_the_content():
    doc = {"name": "mine", "gyro": {"rate_random_walk": True}}
    assert parse_world(doc, "x").content_hash == load_world("ideal").content_hash


def test_each_source_switches_alone():
    for source in REALISTIC.sources_on():
        alone, rest = REALISTIC.only(source), REALISTIC.without(source)
        assert alone.sources_on() == [source]
        assert set(rest.sources_on()) == set(REALISTIC.sources_on()) - {source}
    # the steering linkage comes with compliance or backlash, never alone
    assert REALISTIC.only("latency").steering_stiffness == 0
    assert REALISTIC.only("backlash").steering_stiffness == REALISTIC.steering_stiffness


def test_the_fleet_has_the_documented_spreads(circles):
    d = circles["realistic"]
    config = SensorConfig.parse("real-um7")
    f = fleet(d, config, seed=3, reps=4000)
    assert f.radius_scale.std() == pytest.approx(REALISTIC.rolling_radius_sd, rel=0.05)
    assert f.wheel_offset.std() == pytest.approx(REALISTIC.wheel_position_sd, rel=0.05)
    assert f.steer_offset.std() == pytest.approx(REALISTIC.steering_offset_sd, rel=0.05)
    assert f.gyro_bias.std() == pytest.approx(config.gyro.bias_sd, rel=0.05)
    # the gain: a scale error of σ scale_sd times cos of two tilts of σ tilt_sd
    expected = 1 - REALISTIC.gyro_tilt_sd**2  # E[cos a cos b] to second order
    assert f.gyro_gain.mean() == pytest.approx(expected, abs=4 * config.gyro.scale_sd / 63)
    assert f.gyro_gain.std() == pytest.approx(config.gyro.scale_sd, rel=0.06)
    lat = REALISTIC.wheel
    assert f.delay_wheel.min() >= lat.base and f.delay_wheel.max() <= lat.base + lat.phase
    assert f.delay_wheel.mean() == pytest.approx(lat.base + lat.phase / 2, rel=0.02)


def test_a_source_switched_off_leaves_the_other_draws(circles):
    d = circles["realistic"]
    config = SensorConfig.parse("W5-S2-G4")
    full = fleet(d, config, seed=1, reps=6)
    no_radius = fleet(replace_world(d, REALISTIC.without("rolling_radius")), config, seed=1, reps=6)
    assert np.all(no_radius.radius_scale == 1.0)
    np.testing.assert_array_equal(no_radius.steer_offset, full.steer_offset)
    np.testing.assert_array_equal(no_radius.wheel_offset, full.wheel_offset)
    # repetition k is the same whether 2 or 6 are drawn
    np.testing.assert_array_equal(
        fleet(d, config, seed=1, reps=2).radius_scale, full.radius_scale[:2]
    )


def replace_world(drive, world: World):
    return replace(drive, meta=replace(drive.meta, world=world.record()))


def test_the_ideal_worlds_plant_is_the_mjcf(circles, drives):
    _, plain = drives["circle"]
    ideal = circles["ideal"]
    for name in ("x", "y", "yaw", "wheel_angle", "steer", "eps", "yaw_rate"):
        np.testing.assert_array_equal(getattr(ideal, name), getattr(plain, name), err_msg=name)
    assert np.all(ideal.steer_deflection == 0)


def test_compliance_steer_is_the_aligning_torque_over_the_stiffness(circles):
    """On the steady circle each road wheel deflects by t_p F_y / k from its steering joint,
    F_y = −C_α tan α of the tyre at its load; the sensor reads the joint."""
    d = circles["realistic"]
    w = REALISTIC
    steady = (d.t > 8) & (d.t < 30)
    alpha = d.slip_angle[steady].mean(axis=0)
    load = 1540.0 * GRAVITY / 4  # the wheel load at rest, ±10 % on the circle
    fy = -10.0 * load * np.tan(alpha)  # C_α = 10 F_z /rad (models/vehicle.xml)
    expected = -w.pneumatic_trail * fy / w.steering_stiffness
    # the spring holds the torque beyond the play: |q| = b / 2 + |M_z| / k
    with_play = np.sign(expected) * (w.backlash / 2 + np.abs(expected))
    deflection = d.steer_deflection[steady].mean(axis=0)
    np.testing.assert_allclose(deflection, with_play, rtol=0.25)
    assert np.all(np.abs(deflection) > math.radians(0.02))


def _dead_reckoned_end(drive, meas, r_xy) -> np.ndarray:
    """End position error (reps,) m of dead reckoning from the measured wheel speeds and
    steering angles (reps, T, 9) alone, with the nominal wheel positions: the twist
    (v_x, v_y, ω) of each sample is the least-squares fit of the rigid-body relation
    u_i = (v_x − ω r_y,i, v_y + ω r_x,i) to the four wheels' velocities (what the encoders
    tell the filter about the heading)."""
    dt = drive.meta.sample_time
    speed, steer = meas[..., 0:4], meas[..., 5:9]
    u = np.concatenate([speed * np.cos(steer), speed * np.sin(steer)], axis=-1)  # (reps, T, 8)
    design = np.zeros((8, 3))
    design[:4, 0], design[4:, 1] = 1.0, 1.0
    design[:4, 2], design[4:, 2] = -r_xy[:, 1], r_xy[:, 0]
    vx, vy, w = np.moveaxis(u @ np.linalg.pinv(design).T, -1, 0)
    yaw = drive.yaw[0] + np.cumsum(w, axis=1) * dt
    x = drive.x[0] + np.cumsum(np.cos(yaw) * vx - np.sin(yaw) * vy, axis=1) * dt
    y = drive.y[0] + np.cumsum(np.sin(yaw) * vx + np.cos(yaw) * vy, axis=1) * dt
    return np.hypot(x[:, -1] - drive.x[-1], y[:, -1] - drive.y[-1])


def test_dead_reckoning_does_not_close_in_the_realistic_world(circles, vehicle):
    config = SensorConfig.parse("W5-S5-G8")  # the finest sensors: what is left is the world's
    r_xy = vehicle.geometry.r_xy
    ends = {
        w: np.median(_dead_reckoned_end(d, corrupt(d, config, seed=2, reps=16), r_xy))
        for w, d in circles.items()
    }
    assert ends["ideal"] < 0.05
    assert ends["realistic"] > 3 * ends["ideal"]


def test_measurements_follow_the_drives_world(circles):
    d = circles["ideal"]
    config = SensorConfig.parse("W5-S2-G4")
    assert np.array_equal(corrupt(d, config, seed=0, reps=2), corrupt(d, config, seed=0, reps=2))
    moved = corrupt(replace_world(d, REALISTIC), config, seed=0, reps=2)
    assert not np.array_equal(moved, corrupt(d, config, seed=0, reps=2))


def test_the_rolling_radius_follows_the_load_transfer(vehicle):
    """Accelerating, the load moves rearwards by m a h / L (over two wheels each axle); a soft
    tyre's rear wheels then roll on a smaller radius, r = r₀ − (1/3) ΔF_z / c_z, and turn
    faster against the front ones than with a rigid radius, by 2 (1/3) ΔF_z / (c_z r₀)."""
    m = maneuver_by_name("straight")
    paper = load_world("paper")
    soft = replace(paper, name="soft", vertical_stiffness=2e4)
    rigid, loaded = (simulate(m, world=w).drive for w in (paper, soft))
    accel = np.gradient(rigid.v, rigid.t)
    speeding_up = (accel > 0.3) & (rigid.v > 0.2)
    assert speeding_up.sum() > 100

    def rear_over_front(d):
        w = d.wheel_speed[speeding_up]
        return w[:, 2:].mean(axis=1) / w[:, :2].mean(axis=1)

    measured = np.median(rear_over_front(loaded) / rear_over_front(rigid)) - 1
    g = vehicle.geometry
    # 1540 kg, COG 0.53 m above the ground (models/README.md); N per wheel
    transfer = 1540.0 * accel[speeding_up].mean() * 0.53 / (2 * g.wheelbase)
    expected = 2 * transfer / 3 / 2e4 / g.tyre_radius
    assert measured == pytest.approx(expected, rel=0.25)
