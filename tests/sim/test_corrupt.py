"""corrupt(): shape and order of eq. 2, determinism, independence, per-repetition streams."""

import dataclasses

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.sensors.corrupt import CHANNELS, corrupt, repetition_seeds
from odobench.sim.sensors.measurements import load_measurements, save_measurements

CFG = SensorConfig.parse("W3-S3-G3")


def test_shape_order_and_dtype(drives):
    _, d = drives["circle"]
    m = corrupt(d, CFG, seed=1, reps=3)
    assert m.shape == (3, len(d.t), 9) and m.dtype == np.float64
    assert CHANNELS[4] == "yaw_rate"
    # each channel follows its own ideal signal (1 s averages: a 480 PPR encoder at 100 Hz
    # resolves only 0.42 m/s per sample)
    ideal = np.concatenate([d.wheel_speed, d.yaw_rate[:, None], d.steer], axis=1)

    def seconds(a):
        n = a.shape[0] // 100 * 100
        return a[:n].reshape(-1, 100, a.shape[-1]).mean(axis=1)

    for k in range(3):
        for i, name in enumerate(CHANNELS):
            r = np.corrcoef(seconds(m[k])[:, i], seconds(ideal)[:, i])[0, 1]
            assert r > 0.95, (name, r)
    assert np.all(np.isfinite(m))


def test_same_seed_same_bytes_other_seed_other_noise(drives):
    _, d = drives["spin"]
    a, b = corrupt(d, CFG, seed=5, reps=2), corrupt(d, CFG, seed=5, reps=2)
    assert a.tobytes() == b.tobytes()
    assert not np.array_equal(a, corrupt(d, CFG, seed=6, reps=2))


def test_repetition_k_does_not_depend_on_how_many_are_drawn(drives):
    _, d = drives["spin"]
    many = corrupt(d, CFG, seed=3, reps=5)
    np.testing.assert_array_equal(corrupt(d, CFG, seed=3, reps=1)[0], many[0])
    alone = corrupt(d, CFG, seeds=repetition_seeds(3, CFG, d.name, reps=1, first=3))
    np.testing.assert_array_equal(alone[0], many[3])


def test_repetitions_are_independent(drives):
    _, d = drives["circle"]
    m = corrupt(d, CFG, seed=0, reps=2)
    steer_noise = m[..., 5:] - d.steer[None]
    r = np.corrcoef(steer_noise[0].ravel(), steer_noise[1].ravel())[0, 1]
    assert abs(r) < 0.05
    gyro_noise = m[..., 4] - d.yaw_rate[None]
    assert abs(np.corrcoef(gyro_noise[0], gyro_noise[1])[0, 1]) < 0.1


def test_streams_differ_by_maneuver_and_config(drives):
    _, d = drives["straight"]
    a = corrupt(d, CFG, seed=0)
    other = SensorConfig.parse("W3-S3-G4")
    assert not np.array_equal(a[..., 5:], corrupt(d, other, seed=0)[..., 5:])


def test_bad_input(drives):
    _, d = drives["spin"]
    with pytest.raises(OdobenchError, match="seed"):
        corrupt(d, CFG, seed=-1)
    with pytest.raises(OdobenchError, match="reps"):
        corrupt(d, CFG, seed=0, reps=0)
    with pytest.raises(OdobenchError, match="exactly one"):
        corrupt(d, CFG)
    with pytest.raises(OdobenchError, match="SensorConfig"):
        corrupt(d, "W5-S2-G4", seed=0)
    with pytest.raises(OdobenchError, match="Drive"):
        corrupt(d.columns(), CFG, seed=0)
    skewed = dataclasses.replace(d, t=d.t * 1.5)
    with pytest.raises(OdobenchError, match="not uniform"):
        corrupt(skewed, CFG, seed=0)


def test_measurement_file_round_trip(drives, tmp_path):
    _, d = drives["spin"]
    m = corrupt(d, CFG, seed=2, reps=3)
    path = save_measurements(tmp_path / "spin.meas.npz", m, d, CFG, seed=2)
    with np.load(path) as f:
        assert f["meas_yaw_rate"].shape == (3, len(d.t))
        assert {f"meas_{c}" for c in CHANNELS} | {"t", "meta"} == set(f.files)
    back, meta = load_measurements(path)
    np.testing.assert_array_equal(back, m)
    assert meta["sensors"] == "W3-S3-G3" and meta["seed"] == 2 and meta["reps"] == 3
    with pytest.raises(OdobenchError, match="shape"):
        save_measurements(tmp_path / "x.npz", m[:, :10], d, CFG, seed=2)


def test_a_segment_cut_while_moving_reads_its_first_wheel_speeds(drives):
    _, d = drives["straight"]
    first = int(np.searchsorted(d.t, d.duration / 2))
    seg = d.segment(first, len(d.t) - 1, "straight-second-half")
    m = corrupt(seg, CFG, seed=0, reps=4)
    pulse_m_s = 2 * np.pi / CFG.wheel.ppr * seg.meta.tyre_radius / seg.meta.sample_time
    assert np.abs(m[:, 0, :4] - seg.wheel_speed[0]).max() < pulse_m_s
    assert np.abs(m[:, 0, :4]).min() > 1.0  # m/s, not the 0 of a sample without interval
