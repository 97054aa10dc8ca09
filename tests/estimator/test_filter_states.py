"""The filter in each driving state, against the truth of a simulated Drive (Table 1 σ's).

Noise-free signals are the Drive's ideal ones in the order of ``sim.sensors.corrupt.CHANNELS``;
"gyro noise" replaces the yaw rate by the UM7 gyro's (wheels and steering stay perfect).
"""

import math

import numpy as np
import pytest

from odobench.estimator.noise import TABLE1
from odobench.estimator.ukf import run_filters
from odobench.sim.drive import simulate
from odobench.sim.maneuver import Hold, Maneuver, Stop
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.sensors.corrupt import corrupt

HALF_PI = math.pi / 2
MANEUVERS = {
    "stand-resteer": (Hold(1.0, 0.0, 0.0, 1.0), Stop(10.0), Hold(0.0, 0.0, 0.5, 2.0)),
    "spin-reverse": (Stop(), Hold(0.0, 0.0, 0.5, 4.0), Stop(), Hold(-0.8, 0.0, 0.0, 4.0)),
    "crab-both": (Stop(), Hold(1.0, HALF_PI, 0.0, 3.0), Stop(2.5), Hold(1.0, -HALF_PI, 0.0, 3.0)),
    "long-arc": (Hold(1.2, 0.0, 0.15, 12.0),),
}


@pytest.fixture(scope="module")
def states_drives():
    return {n: simulate(Maneuver(n, steps, 0.5, 0.5)).drive for n, steps in MANEUVERS.items()}


def ideal(d):
    return np.concatenate([d.wheel_speed, d.yaw_rate[:, None], d.steer], axis=1)


def with_um7_gyro(d, reps=4):
    m = corrupt(d, SensorConfig.parse("real-um7"), seed=3, reps=reps)
    m[..., :4], m[..., 5:] = d.wheel_speed, d.steer
    return m


def filter_states(d, meas, vehicle, start=0, noise=TABLE1):
    """Whole states (reps, T − start, 10) of filters (Table 1 σ's) from sample ``start`` on."""
    meas = np.atleast_3d(meas)[:, start:] if meas.ndim == 3 else meas[None, start:]
    n = len(meas)
    twist = np.stack([d.v, d.omega, d.beta], axis=1)[start:]
    return run_filters(
        meas,
        rows=np.arange(n),
        q_diag=np.tile(noise.q_diag(), (n, 1)),
        r_diag=np.tile(noise.r_diag(), (n, 1)),
        start_poses=np.tile([d.x[start], d.y[start], d.yaw[start]], (n, 1)),
        r_xy=vehicle.geometry.r_xy,
        dt=d.meta.sample_time,
        full_state=True,
        truth=np.broadcast_to(twist, (n, *twist.shape)),
    )


def end_error(d, states):
    """End position (m) and heading (°) errors (reps,)."""
    e = states[:, -1]
    pos = np.hypot(e[:, 0] - d.x[-1], e[:, 1] - d.y[-1])
    yaw = np.degrees(np.abs((e[:, 2] - d.yaw[-1] + np.pi) % (2 * np.pi) - np.pi))
    return pos, yaw


def test_standing_while_the_wheels_resteer_keeps_v_at_zero(states_drives, vehicle):
    d = states_drives["stand-resteer"]
    still = np.all(np.abs(d.wheel_speed) < 1e-3, axis=1) & (d.t > 2.0)
    assert still.sum() * d.meta.sample_time > 8.0
    still &= d.t > d.t[still][0] + 1.0  # after the filter's v has caught up with the stop
    assert np.ptp(d.steer[still], axis=0).max() > math.radians(40)  # the wheels re-steer
    for meas in (ideal(d), with_um7_gyro(d)):
        res = filter_states(d, meas, vehicle)
        assert not res.failed_at.max() >= 0
        assert np.abs(res.poses[:, still, 3]).max() < 1e-3


def test_spin_follows_the_gyro_and_the_reversal_after_it_ends_on_the_truth(states_drives, vehicle):
    d = states_drives["spin-reverse"]
    meas = with_um7_gyro(d)
    res = filter_states(d, meas, vehicle)
    spinning = (np.abs(d.omega) > 0.45) & (np.abs(d.v) < 1e-3)
    assert spinning.sum() > 200
    np.testing.assert_allclose(res.poses[:, spinning, 4], meas[:, spinning, 4], atol=0.01)
    assert np.abs(res.poses[:, spinning, 3]).max() < 0.05
    pos, yaw = end_error(d, res.poses)
    assert pos.max() < 0.02 + 0.005 * d.distance and yaw.max() < 0.1
    assert np.all(res.nees_count > 0) and np.all(res.nis_count == len(d.t) - 1)


def test_crab_at_plus_and_minus_90_degrees(states_drives, vehicle):
    d = states_drives["crab-both"]
    res = filter_states(d, ideal(d), vehicle)
    s = res.poses[0]
    crab = np.abs(d.v) > 0.9
    # (v, β) and (−v, β ± π) are one motion: compare the velocity vectors
    vel = np.stack([s[:, 3] * np.cos(s[:, 5]), s[:, 3] * np.sin(s[:, 5])], axis=1)
    true = np.stack([d.v * np.cos(d.beta), d.v * np.sin(d.beta)], axis=1)
    # the branch is right (no reversed velocity); the tolerance is the ~0.06 m/s the contact
    # model's wheel speeds lag the chassis by (models/README.md)
    assert np.all(np.sum(vel[crab] * true[crab], axis=1) > 0.5)  # reversed: −0.8
    assert np.abs(vel[crab] - true[crab]).max() < 0.08
    pos, yaw = end_error(d, res.poses)
    assert pos.max() < 0.02 + 0.005 * d.distance and yaw.max() < 0.1


def test_crab_with_steering_readings_beyond_90_degrees_keeps_its_branch(states_drives, vehicle):
    """Noisy steering readings past ±90° (a crab at the stop) and a filter that trusts them
    (σ_steer 0.15°, as tuned ones do): ε is the wheel's angle, never folded by π, so β and the
    direction of travel stay right in every repetition."""
    from odobench.estimator.noise import NoiseParams

    d = states_drives["crab-both"]
    rng = np.random.default_rng(7)
    meas = np.repeat(ideal(d)[None], 8, axis=0)
    meas[..., 5:] += rng.normal(0.0, math.radians(3.0), meas[..., 5:].shape)
    tuned_like = NoiseParams(3e-2, 3e-4, 1e-3, 2e-2, 4e-4, 3e-4, math.radians(0.15))
    n = len(meas)
    res = run_filters(
        meas,
        rows=np.arange(n),
        q_diag=np.tile(tuned_like.q_diag(), (n, 1)),
        r_diag=np.tile(tuned_like.r_diag(), (n, 1)),
        start_poses=np.tile([d.x[0], d.y[0], d.yaw[0]], (n, 1)),
        r_xy=vehicle.geometry.r_xy,
        dt=d.meta.sample_time,
    )
    assert np.degrees(np.abs(d.steer)).max() > 89.9  # the wheels reach the stop
    pos, _ = end_error(d, res.poses)
    assert pos.max() < 0.05, pos


def test_a_start_while_moving_does_not_rest_on_the_first_wheel_sample(states_drives, vehicle):
    d = states_drives["long-arc"]
    start = int(np.argmax(d.v > 1.1))
    meas = ideal(d)
    untrusted = meas.copy()
    untrusted[start, :4] = 0.0  # a first sample without its interval reads 0
    ends = []
    for m in (meas, untrusted):
        res = filter_states(d, m, vehicle, start)
        pos, yaw = end_error(d, res.poses)
        dist = d.dist[-1] - d.dist[start]
        # yaw: 0.1° is the goal; the wheel lag of the contact model (models/README.md) costs
        # ~0.2° on this arc with perfectly consistent filter arithmetic
        assert pos.max() < 0.02 + 0.005 * dist and yaw.max() < 0.3
        ends.append(pos.max())
    assert ends[1] < ends[0] + 0.01  # a 0 first sample costs at most 1 cm


def _cases(drives, datasets):
    return {
        "reference": [d for _, d in drives.values()],
        "DSA": datasets["DSA"].cases,
        "DSE": datasets["DSE"].cases,
    }


# Orientation bound reached with noise-free signals (°): 0.1 on the reference maneuvers and DSA
# (worst 0.04); DSE's segments end up to 0.33° off, which is the tyre slip angle eq. 2c does not
# model (with the true contact directions as steering readings they end ≤ 0.11°).
YAW_BOUND = {"reference": 0.1, "DSA": 0.1, "DSE": 0.35}


def end_errors_of_cases(cases, vehicle, noise=TABLE1, gyro_noise=False):
    """End position (m) and heading (°) errors (n,) of filters on the cases' ideal signals, or
    (n, 4) with the UM7 gyro's noise in 4 repetitions; all in one batched call (padded series
    with their own lengths)."""
    series = [with_um7_gyro(d) if gyro_noise else ideal(d)[None] for d in cases]
    reps = len(series[0])
    n, t_max = len(cases) * reps, max(len(d.t) for d in cases)
    meas = np.zeros((n, t_max, 9))
    for k, m in enumerate(series):
        meas[k * reps : (k + 1) * reps, : m.shape[1]] = m
    ends = np.repeat([len(d.t) - 1 for d in cases], reps)
    res = run_filters(
        meas,
        rows=np.arange(n),
        q_diag=np.tile(noise.q_diag(), (n, 1)),
        r_diag=np.tile(noise.r_diag(), (n, 1)),
        start_poses=np.repeat([[d.x[0], d.y[0], d.yaw[0]] for d in cases], reps, axis=0),
        r_xy=vehicle.geometry.r_xy,
        dt=cases[0].meta.sample_time,
        lengths=ends + 1,
        record_at=ends[:, None],
    )
    e = res.poses[:, 0]
    truth = np.repeat([[d.x[-1], d.y[-1], d.yaw[-1]] for d in cases], reps, axis=0)
    pos = np.hypot(e[:, 0] - truth[:, 0], e[:, 1] - truth[:, 1])
    yaw = np.degrees(np.abs((e[:, 2] - truth[:, 2] + np.pi) % (2 * np.pi) - np.pi))
    shape = (len(cases), reps) if gyro_noise else (len(cases),)
    return pos.reshape(shape), yaw.reshape(shape)


def test_batched_end_errors_are_each_filter_alone(datasets, vehicle):
    cases = datasets["DSE"].cases[:3]
    pos, yaw = end_errors_of_cases(cases, vehicle)
    for k, d in enumerate(cases):
        alone = end_error(d, filter_states(d, ideal(d), vehicle).poses)
        assert (pos[k], yaw[k]) == (alone[0][0], alone[1][0])


def test_noise_free_signals_end_on_the_truth_on_every_case(drives, datasets, vehicle):
    for group, cases in _cases(drives, datasets).items():
        pos, yaw = end_errors_of_cases(cases, vehicle)
        for d, p, y in zip(cases, pos, yaw, strict=True):
            assert p < 0.02 + 0.005 * d.distance, (group, d.name, p)
            assert y < YAW_BOUND[group], (group, d.name, y)


@pytest.mark.parametrize("dataset", ["DSA", "DSE"])
def test_um7_gyro_noise_alone_no_case_exceeds_three_medians(datasets, vehicle, dataset):
    """Each test case's mean end error over 4 repetitions of the UM7 gyro's noise (wheels and
    steering perfect) is at most 3 × the median over the dataset's cases (estimator/model.py,
    "What Table 1 leaves"; the upper square-root factor is what keeps it so)."""
    pos, _ = end_errors_of_cases(datasets[dataset].cases, vehicle, gyro_noise=True)
    means = pos.mean(axis=1)
    assert means.max() <= 3 * np.median(means), datasets[dataset].cases[int(means.argmax())].name
