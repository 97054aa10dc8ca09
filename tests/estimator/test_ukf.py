"""The batched UKF against its readable reference and filterpy; batching, robustness, accuracy."""

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.estimator.noise import TABLE1, noise_diagonals
from odobench.estimator.oracle import filterpy_ukf
from odobench.estimator.oracle import step as oracle_step
from odobench.estimator.reference import run_reference
from odobench.estimator.ukf import run_filters
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.sensors.corrupt import corrupt

DT = 0.01
STEPS = 2000


@pytest.fixture(scope="module")
def circle_meas(drives):
    """(drive, 4 noisy repetitions (4, 2000, 9)) of the circle with the real-um7 sensors."""
    _, d = drives["circle"]
    return d, corrupt(d, SensorConfig.parse("real-um7"), seed=11, reps=4)[:, :STEPS]


def run(meas, q, r, r_xy, **kw):
    n = len(q)
    return run_filters(
        meas,
        rows=kw.pop("rows", np.zeros(n, int)),
        q_diag=q,
        r_diag=r,
        start_poses=kw.pop("start_poses", np.zeros((len(meas), 3))),
        r_xy=r_xy,
        dt=DT,
        **kw,
    )


def filterpy_run(meas, q, r, r_xy):
    """filterpy 2.0's UKF with the same model functions, sigma points and square root."""
    ukf = filterpy_ukf(q, r, r_xy, DT, (0, 0, 0), meas[0])
    states = [ukf.x.copy()]
    for z in meas[1:]:
        oracle_step(ukf, z, q, r_xy)
        states.append(ukf.x.copy())
    return np.array(states)


def test_agrees_with_filterpy_and_the_reference_in_every_state(circle_meas, vehicle):
    _, meas = circle_meas
    r_xy = vehicle.geometry.r_xy
    q, r = TABLE1.q_diag(), TABLE1.r_diag()
    fast = run(meas[:1], q[None], r[None], r_xy, full_state=True)
    assert not fast.diverged.any()
    oracle = filterpy_run(meas[0], q, r, r_xy)
    np.testing.assert_allclose(fast.poses[0], oracle, atol=1e-8, rtol=0)
    poses, diverged_at = run_reference(meas[0], q, r, (0, 0, 0), r_xy, DT)
    assert diverged_at == -1
    np.testing.assert_allclose(fast.poses[0, :, :3], poses, atol=1e-8, rtol=0)
    # the run is not trivial: the filter moved 15 m and turned
    assert np.hypot(*oracle[-1, :2]) > 10 and abs(oracle[-1, 2]) > 1


@pytest.fixture(scope="module")
def crab_meas():
    """(drive, 1 noisy repetition) of crab at β = +90° and then −90°, the steering stop."""
    from odobench.sim.drive import simulate
    from odobench.sim.maneuver import Hold, Maneuver, Stop

    half_pi = np.pi / 2
    steps = (Stop(), Hold(1.0, half_pi, 0.0, 3.0), Stop(2.5), Hold(1.0, -half_pi, 0.0, 3.0))
    d = simulate(Maneuver("crab-both", steps, 0.5, 0.5)).drive
    return d, corrupt(d, SensorConfig.parse("real-um7"), seed=5, reps=1)


def test_agrees_with_filterpy_and_the_reference_in_crab_at_the_90_degree_stop(crab_meas, vehicle):
    """The steering innovation near ±90° (readings beyond the stop) goes through the model's
    own innovation in all three implementations."""
    _, meas = crab_meas
    steer = np.degrees(meas[0, :, 5:])
    assert steer.max() > 90 and steer.min() < -90  # noisy readings past the stop, both ways
    r_xy = vehicle.geometry.r_xy
    q, r = TABLE1.q_diag(), TABLE1.r_diag()
    fast = run(meas, q[None], r[None], r_xy, full_state=True)
    assert not fast.diverged.any()
    oracle = filterpy_run(meas[0], q, r, r_xy)
    np.testing.assert_allclose(fast.poses[0], oracle, atol=1e-8, rtol=0)
    poses, diverged_at = run_reference(meas[0], q, r, (0, 0, 0), r_xy, DT)
    assert diverged_at == -1
    np.testing.assert_allclose(fast.poses[0, :, :3], poses, atol=1e-8, rtol=0)
    assert abs(oracle[-1, 1]) < 0.1 and np.ptp(oracle[:, 1]) > 2  # out 3 m and back


def reference_steps(meas, q, r, start, r_xy, offset):
    """The reference UKF over meas (T, 9) step by step: its states (T, 10), and per step
    1 … T − 1 its NIS (T − 1,) (from S, the sums over the sigma points: the measurement
    moments), the NEES (T − 1,) of its own (v, ω, β) less ``offset`` (3,) against its
    posterior P (the process and update moments), and the smallest ε variance of its prior P
    and posterior P (T − 1,) (whether the square root's floor is active)."""
    from odobench.estimator import model
    from odobench.estimator.reference import ReferenceUKF
    from odobench.estimator.sigma_points import sigma_points

    f = ReferenceUKF.start(r_xy, DT, q, r, start, meas[0])
    states, nis, nees, eps_var = [f.x.copy()], [], [], []
    for z in meas[1:]:
        f.predict(z)
        prior_eps = np.diag(f.p)[6:].min()
        zs = model.observe(sigma_points(f.x, f.p, f.scale), r_xy)
        dz = zs - f.wm @ zs
        y = model.innovation(z, f.wm @ zs)
        nis.append(y @ np.linalg.solve((dz * f.wc[:, None]).T @ dz + f.r, y))
        f.update(z)
        states.append(f.x.copy())
        nees.append(offset @ np.linalg.solve(f.p[3:6, 3:6], offset))
        eps_var.append(min(prior_eps, np.diag(f.p)[6:].min()))
    return np.array(states), np.array(nis), np.array(nees), np.array(eps_var)


def per_step_kernel(meas, q, r, start, r_xy, truth):
    """The kernel's NIS and NEES at every step 1 … T − 1 of one filter over meas (T, 9): the
    differences of the sums of T − 1 filters over the series cut to 2 … T samples."""
    t = len(meas)
    cut = np.arange(2, t + 1)
    res = run_filters(
        np.repeat(meas[None], t - 1, axis=0),
        rows=np.arange(t - 1),
        q_diag=np.tile(q, (t - 1, 1)),
        r_diag=np.tile(r, (t - 1, 1)),
        start_poses=np.tile(start, (t - 1, 1)),
        r_xy=r_xy,
        dt=DT,
        lengths=cut,
        record_at=np.zeros((t - 1, 1), np.int64),
        truth=np.repeat(truth[None], t - 1, axis=0),
    )
    assert (res.failed_at < 0).all()
    np.testing.assert_array_equal(res.nis_count, cut - 1)
    return np.diff(res.nis_sum, prepend=0.0), np.diff(res.nees_sum, prepend=0.0)


FLOORED_STEERING = "floored ε variances"
GATED_RANDOM = "random σ's"


@pytest.mark.parametrize("case", [FLOORED_STEERING, GATED_RANDOM])
def test_every_step_agrees_with_the_reference_in_state_nis_and_nees(crab_meas, vehicle, case):
    """The kernel sums only the wheel speeds over the sigma points and takes the other
    measurement rows' and v's and ω's moments from the covariance (``linear_rows``,
    ``_process_moments``): step by step over the crab drive (standstill, the hold gate's
    u₀ crossed both ways, the 90° stop), its states, its NIS (the measurement moments S) and
    its NEES against a truth off its own (v, ω, β) by a known offset (the posterior P) equal
    the reference UKF's, which sums everything over the points. Floored: steering read exactly
    and σ_ε tiny, so that the ε variances lie below the square root's floor (P̃ ≠ P) at every
    step; random: σ's off Table 1 by up to 10× each (a draw whose track stays in bounds), a
    start pose away from the origin. The tolerances fail a reference whose covariance weights
    are off by 1e-7 or mean weights by 1e-8."""
    from odobench.estimator import model
    from odobench.estimator.sigma_points import DIRECTION_VARIANCE_FLOOR

    drive, noisy = crab_meas
    r_xy = vehicle.geometry.r_xy
    meas = noisy[0, :600].copy()
    if case == FLOORED_STEERING:
        q, r = TABLE1.q_diag(), TABLE1.r_diag()
        q[model.EPS], r[5:] = 1e-12, 1e-10
        meas[:, 5:] = drive.steer[:600]
        start = np.zeros(3)
    else:
        sigmas = TABLE1.tuned() * 10 ** np.random.default_rng(3).uniform(-1, 1, 7)
        (q,), (r,) = noise_diagonals(sigmas[None])
        start = np.array([3.0, -2.0, 0.7])
    offset = np.array([0.01, 0.002, 0.003])
    states, nis, nees, eps_var = reference_steps(meas, q, r, start, r_xy, offset)
    # the reference's own track stays within the physical bounds (a lost filter has no poses
    # from its loss on: the kernel and the reference flag it alike, a draw like that compares
    # only up to it)
    assert not any(
        model.out_of_bounds(states[t], states[t - 1], meas[t], DT) for t in range(1, len(meas))
    )
    floored = eps_var < DIRECTION_VARIANCE_FLOOR
    assert floored.all() if case == FLOORED_STEERING else not floored.any()
    holds = [model.standstill_gate(z) for z in meas[1:]]
    assert min(holds) < 0.05 and max(holds) > 0.95 and np.sum(np.abs(np.diff(holds))) > 1.5
    truth = states[:, 3:6] - offset
    fast = run(meas[None], q[None], r[None], r_xy, full_state=True, truth=truth[None],
               start_poses=start[None])  # fmt: skip
    np.testing.assert_allclose(fast.poses[0], states, rtol=0, atol=1e-10)
    kernel_nis, kernel_nees = per_step_kernel(meas, q, r, start, r_xy, truth)
    np.testing.assert_allclose(kernel_nis, nis, rtol=1e-8, atol=3e-9)
    moving = np.abs(truth[1:, 0]) >= model.HOLD_SPEED  # the kernel's NEES counts these steps
    assert 200 < moving.sum() < len(moving)
    np.testing.assert_allclose(kernel_nees[moving], nees[moving], rtol=1e-8)
    np.testing.assert_array_equal(kernel_nees[~moving], 0.0)


def test_each_filter_of_a_batch_gets_exactly_its_solo_result(circle_meas, vehicle):
    _, meas = circle_meas
    r_xy = vehicle.geometry.r_xy
    rng = np.random.default_rng(5)
    tuned = TABLE1.tuned() * 10 ** rng.uniform(-1, 1, (70, 7))  # 70 filters: two chunks
    q, r = noise_diagonals(tuned)
    rows = np.arange(70) % 4
    batch = run(meas, q, r, r_xy, rows=rows)
    for k in (0, 3, 63, 64, 69):
        solo = run(meas[rows[k] : rows[k] + 1], q[k : k + 1], r[k : k + 1], r_xy)
        np.testing.assert_array_equal(batch.poses[k], solo.poses[0])


def test_a_lane_freed_early_takes_a_waiting_filter_which_gets_its_solo_result(circle_meas, vehicle):
    """Lanes free up mid-chunk (a filter lost within steps, series of 1 and 300 samples among
    ones of 2000) and take the filters waiting: every filter still gets exactly its solo
    bits and stats, and the filter-steps count only what the filters ran."""
    _, meas = circle_meas
    r_xy = vehicle.geometry.r_xy
    rng = np.random.default_rng(9)
    tuned = TABLE1.tuned() * 10 ** rng.uniform(-1, 1, (150, 7))
    tuned[::2] = 10 ** rng.uniform(-5, 0, (75, 7))  # a tuner's first particles: some get lost
    q, r = noise_diagonals(tuned)
    rows = np.arange(150) % 4
    lengths = np.array([STEPS, 1, 300, STEPS])
    batch = run(meas, q, r, r_xy, rows=rows, lengths=lengths)
    ended = np.minimum(lengths[rows], np.where(batch.lost_at >= 0, batch.lost_at + 3, STEPS))
    assert (batch.lost_at >= 0).sum() >= 3 and (ended < STEPS // 2).sum() > 64
    solo_steps = 0
    for k in range(0, 150, 3):
        solo = run(meas[rows[k] : rows[k] + 1], q[k : k + 1], r[k : k + 1], r_xy,
                   lengths=lengths[rows[k] : rows[k] + 1])  # fmt: skip
        np.testing.assert_array_equal(batch.poses[k], solo.poses[0])
        for key in ("lost_at", "diverged_at", "nis_sum", "nis_count"):
            assert getattr(batch, key)[k] == getattr(solo, key)[0], (k, key)
        solo_steps += solo.filter_steps
    by_three = run(meas, q[::3], r[::3], r_xy, rows=rows[::3], lengths=lengths)
    assert by_three.filter_steps == solo_steps


def test_threads_take_the_longest_filters_first_in_blocks_dealt_round_robin():
    """thread_shares: every filter once; each share longest first; blocks of C alternate."""
    from odobench.estimator.lane_algebra import C
    from odobench.estimator.ukf import thread_shares

    lengths = np.repeat([300, 2000, 1, 1400], [70, 100, 30, 60])  # 260 filters: 5 blocks
    shares = thread_shares(lengths, 2)
    np.testing.assert_array_equal(np.sort(np.concatenate(shares)), np.arange(lengths.size))
    for share in shares:
        assert np.all(np.diff(lengths[share]) <= 0)
    assert [s.size for s in shares] == [2 * C + 4, 2 * C]  # blocks 0, 2, 4 and 1, 3
    np.testing.assert_array_equal(shares[0][:C], np.arange(70, 70 + C))  # stable: given order
    assert lengths[shares[1][0]] == 2000 and lengths[shares[1][-1]] == 1
    (alone,) = thread_shares(lengths, 1)
    np.testing.assert_array_equal(lengths[alone], np.sort(lengths)[::-1])


def test_threads_change_nothing_and_one_signature_serves_every_call(circle_meas, vehicle):
    """Chunks on 1 or 2 threads give the same bits (lanes never mix, chunks write their own
    rows); read-only inputs and compile_kernel's tiny call reuse the one compiled signature."""
    import numba

    from odobench.estimator import ukf

    _, meas = circle_meas
    r_xy = vehicle.geometry.r_xy
    tuned = TABLE1.tuned() * 10 ** np.random.default_rng(8).uniform(-1, 1, (130, 7))
    q, r = noise_diagonals(tuned)  # 130 filters: three chunks
    rows = np.arange(130) % 4
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        serial = run(meas[:, :400], q, r, r_xy, rows=rows)
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        frozen = meas[:, :400].copy()
        frozen.flags.writeable = False
        threaded = run(frozen, q, r, r_xy, rows=rows)
    finally:
        numba.set_num_threads(threads)
    np.testing.assert_array_equal(serial.poses, threaded.poses)
    np.testing.assert_array_equal(serial.diverged_at, threaded.diverged_at)
    assert serial.filter_steps == threaded.filter_steps
    ukf.compile_kernel()
    assert len(ukf.compiled_signatures()) == 1


def test_shared_measurements_through_rows(circle_meas, vehicle):
    """Particles × repetitions read repetition series by index: the same as copying them."""
    _, meas = circle_meas
    r_xy = vehicle.geometry.r_xy
    q, r = noise_diagonals(np.tile(TABLE1.tuned(), (8, 1)))
    rows = np.array([0, 1, 2, 3, 0, 1, 2, 3])
    shared = run(meas, q, r, r_xy, rows=rows)
    copied = run(meas[rows], q, r, r_xy, rows=np.arange(8))
    np.testing.assert_array_equal(shared.poses, copied.poses)
    np.testing.assert_array_equal(shared.poses[0], shared.poses[4])


def test_absurd_noise_and_nan_are_flagged_and_leave_the_others_untouched(circle_meas, vehicle):
    _, meas = circle_meas
    r_xy = vehicle.geometry.r_xy
    tuned = np.tile(TABLE1.tuned(), (6, 1))
    tuned[1] = 1e-12
    tuned[2] = 1e6
    tuned[3, 4:] = 1e6  # measurements ignored: dead reckoning on nothing
    q, r = noise_diagonals(tuned)
    bad = meas.copy()
    bad[1, 700, 4] = np.nan
    rows = np.array([0, 0, 0, 0, 1, 2])  # filter 4 reads the series with the NaN
    res = run(bad, q, r, r_xy, rows=rows)
    assert res.diverged_at[4] == 700
    assert np.all(np.isnan(res.poses[4, 700:])) and np.all(np.isfinite(res.poses[4, :700]))
    for k in (1, 2, 3):  # absurd: flagged where it broke or got lost, else finite throughout
        failed = res.failed_at[k]
        assert failed >= 0 or np.all(np.isfinite(res.poses[k])), k
        if failed >= 0:
            assert np.all(np.isnan(res.poses[k, failed:])), k
    clean = run(meas, q[[0, 5]], r[[0, 5]], r_xy, rows=np.array([0, 2]))
    np.testing.assert_array_equal(res.poses[0], clean.poses[0])
    np.testing.assert_array_equal(res.poses[5], clean.poses[1])
    assert not res.diverged[[0, 5]].any()


@pytest.mark.parametrize("name", ["straight", "crab90", "circle"])
def test_table1_filter_on_ideal_signals_ends_within_one_percent(drives, vehicle, name):
    _, d = drives[name]
    ideal = np.concatenate([d.wheel_speed, d.yaw_rate[:, None], d.steer], axis=1)[None]
    res = run_filters(
        ideal,
        rows=np.zeros(1, int),
        q_diag=TABLE1.q_diag()[None],
        r_diag=TABLE1.r_diag()[None],
        start_poses=[[d.x[0], d.y[0], d.yaw[0]]],
        r_xy=vehicle.geometry.r_xy,
        dt=DT,
    )
    end = res.poses[0, -1]
    assert np.hypot(end[0] - d.x[-1], end[1] - d.y[-1]) < 0.01 * d.distance


def test_distance_grid_recording_and_padding(circle_meas, vehicle):
    """Poses only at requested samples; a shorter series stops and pads with NaN."""
    _, meas = circle_meas
    r_xy = vehicle.geometry.r_xy
    q, r = TABLE1.q_diag()[None].repeat(2, 0), TABLE1.r_diag()[None].repeat(2, 0)
    grid = np.array([[0, 100, 500, 1999], [0, 100, 500, 1999]])
    full = run(meas[:2], q, r, r_xy, rows=np.array([0, 1]))
    part = run(
        meas[:2], q, r, r_xy, rows=np.array([0, 1]), record_at=grid, lengths=np.array([2000, 600])
    )
    np.testing.assert_array_equal(part.poses[0], full.poses[0, grid[0]])
    np.testing.assert_array_equal(part.poses[1, :3], full.poses[1, grid[1, :3]])
    assert np.all(np.isnan(part.poses[1, 3]))
    assert part.filter_steps == 1999 + 599


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (dict(q_diag=-np.ones((1, 10))), "q_diag"),
        (dict(r_diag=np.ones((1, 8))), "r_diag"),
        (dict(rows=np.array([5])), "rows"),
        (dict(measurements=np.ones((1, 10, 8))), "measurements"),
        (dict(start_poses=np.zeros((2, 3))), "start_poses"),
        (dict(record_at=np.array([[5, 3]])), "ascending"),
        (dict(lengths=np.array([0])), "lengths"),
        (dict(dt=0.0), "dt"),
    ],
)
def test_bad_input_is_refused(vehicle, change, match):
    kw = dict(
        measurements=np.ones((1, 10, 9)),
        rows=np.zeros(1, int),
        q_diag=np.ones((1, 10)),
        r_diag=np.ones((1, 9)),
        start_poses=np.zeros((1, 3)),
        r_xy=vehicle.geometry.r_xy,
        dt=DT,
    )
    kw.update(change)
    with pytest.raises(OdobenchError, match=match):
        run_filters(**kw)


@pytest.mark.slow
def test_a_freshly_compiled_kernel_and_a_cached_one_give_the_same_bits(tmp_path):
    """The first run (numba compiling) and a later one (numba's cache) of the same evaluation
    agree to the last bit: a cold start must reproduce a warm one; and so does a kernel
    compiled anew with its helpers from other modules (fastmath) loaded from the cache, as after
    a change to ukf.py alone (numba links their cached bitcode)."""
    import subprocess
    import sys

    code = (
        "import hashlib, numpy as np\n"
        "from odobench.estimator.noise import TABLE1\n"
        "from odobench.estimator.ukf import run_filters\n"
        "from odobench.sim.drive import default_vehicle, simulate\n"
        "from odobench.sim.library import maneuver_by_name\n"
        "from odobench.sim.sensors.config import SensorConfig\n"
        "from odobench.sim.sensors.corrupt import corrupt\n"
        "d = simulate(maneuver_by_name('circle')).drive\n"
        "m = corrupt(d, SensorConfig.parse('real-um7'), seed=1, reps=3)\n"
        "r = run_filters(m, rows=np.arange(3), q_diag=np.tile(TABLE1.q_diag(), (3, 1)),\n"
        "    r_diag=np.tile(TABLE1.r_diag(), (3, 1)), start_poses=np.zeros((3, 3)),\n"
        "    r_xy=default_vehicle().geometry.r_xy, dt=d.meta.sample_time, full_state=True)\n"
        "print(hashlib.sha1(np.ascontiguousarray(r.poses).tobytes()).hexdigest())\n"
    )
    env = {**__import__("os").environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}

    def run() -> str:
        return subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
        ).stdout

    cold, warm = run(), run()
    assert any((tmp_path / "numba").rglob("*.nbi"))  # the second run read the first's cache
    for cached in (tmp_path / "numba").rglob("ukf.*.nb*"):
        cached.unlink()  # fastmath's stay
    assert any((tmp_path / "numba").rglob("fastmath.*.nbi"))
    recompiled = run()
    assert cold == warm == recompiled
