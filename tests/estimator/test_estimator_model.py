"""Model identities: sigma points, f_β on rigid kinematics, eq. 1g/2a agreement with sim."""

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.estimator import model
from odobench.estimator.fastmath import atan2 as fast_atan2
from odobench.estimator.fastmath import sincos
from odobench.estimator.noise import TABLE1, TUNED, NoiseParams, noise_diagonals
from odobench.estimator.sigma_points import regularized_sqrt, sigma_points, weights
from odobench.sim.kinematics import contact_velocity, velocity_from_twist, wheel_velocity_angles

R_XY = np.array([[1.25, 0.8], [1.25, -0.8], [-1.45, 0.8], [-1.45, -0.8]])


def random_covariance(rng, n=10):
    a = rng.normal(size=(n, n))
    return a @ a.T / n + 1e-3 * np.eye(n)


def test_sigma_points_reproduce_mean_and_covariance():
    rng = np.random.default_rng(0)
    wm, wc, scale = weights(10)
    assert wm.sum() == pytest.approx(1.0, abs=1e-15)
    assert np.all(wc >= 0), "all covariance weights are non-negative"
    for _ in range(20):
        x, p = rng.normal(size=10), random_covariance(rng)
        pts = sigma_points(x, p, scale)
        np.testing.assert_allclose(wm @ pts, x, atol=1e-12)
        dev = pts - x
        np.testing.assert_allclose((dev * wc[:, None]).T @ dev, p, atol=1e-12)


def test_square_root_floors_only_tiny_direction_variances():
    p = np.diag([1.0] * 5 + [1e-20] * 5)
    u = regularized_sqrt(10 * p, 10)
    np.testing.assert_allclose(np.diag(u.T @ u)[5:], 10 * 1e-8)
    np.testing.assert_allclose(np.diag(u.T @ u)[:5], 10.0)


def test_square_root_is_the_upper_factor():
    """Row k of the offsets (column k of U, U Uᵀ = A) is non-zero in its first k + 1 entries:
    the points along the first three move the pose alone (estimator.ukf relies on it)."""
    a = 10 * random_covariance(np.random.default_rng(2))
    u = regularized_sqrt(a.copy(), 10)
    np.testing.assert_array_equal(np.triu(u, 1), 0)
    np.testing.assert_allclose(u.T @ u, a, atol=1e-12)


def random_twists(rng, n):
    v = rng.uniform(-2, 2, n)
    beta = rng.uniform(-np.pi / 2, np.pi / 2, n)
    omega = rng.uniform(-0.5, 0.5, n)
    # the edge cases: crab at ±90°, translation without rotation
    beta[:4] = [np.pi / 2, -np.pi / 2, np.pi / 2, 0.0]
    omega[:4] = [0.0, 0.0, 0.3, 0.0]
    return v, beta, omega


def test_f_beta_is_exact_on_rigid_body_kinematics():
    rng = np.random.default_rng(1)
    v, beta, omega = random_twists(rng, 2000)
    v[np.abs(v) < 0.05] = 0.5  # β needs a COG velocity
    eps = wheel_velocity_angles(v, beta, omega, R_XY)
    recovered = model.f_beta(eps, R_XY, beta)
    np.testing.assert_allclose(model.wrap_half_pi(recovered - beta), 0, atol=1e-9)
    _, gap = model.rigid_direction(eps, R_XY)
    np.testing.assert_allclose(gap, 1.0, atol=1e-9)


def test_f_beta_follows_the_branch_of_the_previous_beta():
    eps = np.full(4, np.pi / 2)  # crab to the left: the line of β is ±90°
    assert model.f_beta(eps, R_XY, 1.5) == pytest.approx(np.pi / 2)
    assert model.f_beta(eps, R_XY, -1.5) == pytest.approx(-np.pi / 2)


def test_process_eps_is_eq_1g_and_observe_is_eq_2a():
    rng = np.random.default_rng(2)
    v, beta, omega = random_twists(rng, 500)
    v = np.where(np.abs(v) < 0.05, 0.5, v)
    eps_1g = wheel_velocity_angles(v, beta, omega, R_XY)
    state = np.zeros((500, 10))
    state[:, 3], state[:, 4], state[:, 5] = v, omega, beta
    state[:, 6:] = eps_1g + rng.normal(0, 0.05, (500, 4))  # previous ε near the new one
    nxt = model.process(state, 0.01, R_XY, model.Holds(1.0, np.ones(4), state[..., 5]))
    # each point's ε takes the share |u|² / (|u|² + u₀²) of its eq.-1g step (the hold)
    ux, uy = contact_velocity(*velocity_from_twist(v, beta), omega, R_XY)
    share = (ux**2 + uy**2) / (ux**2 + uy**2 + model.HOLD_SPEED**2)
    step = model.wrap_half_pi(eps_1g - state[:, 6:])
    np.testing.assert_allclose(nxt[:, 6:] - state[:, 6:], share * step, atol=1e-12)
    state[:, 6:] = eps_1g
    z = model.observe(state, R_XY)
    ux, uy = contact_velocity(*velocity_from_twist(v, beta), omega, R_XY)
    along = ux * np.cos(state[:, 6:]) + uy * np.sin(state[:, 6:])
    np.testing.assert_allclose(z[:, :4], along, atol=1e-12)
    np.testing.assert_allclose(z[:, 4], omega)


def test_motion_model_integrates_a_straight_line():
    state = np.zeros(10)
    state[3] = 1.0
    for _ in range(100):
        state = model.process(state, 0.01, R_XY, model.Holds(1.0, np.ones(4), state[..., 5]))
    np.testing.assert_allclose(state[:3], [1.0, 0.0, 0.0], atol=1e-12)


def test_standstill_holds_eps():
    state = np.zeros(10)
    state[6:] = [0.3, -0.2, 0.1, 0.4]
    shares = model.hold_shares(state, R_XY, np.zeros(4))
    np.testing.assert_array_equal(shares[1], 0.0)
    nxt = model.process(state, 0.01, R_XY, shares)
    np.testing.assert_array_equal(nxt[6:], state[6:])


def test_fast_math_matches_libm():
    rng = np.random.default_rng(3)
    x = np.concatenate([rng.uniform(-10, 10, 20000), rng.uniform(-1e4, 1e4, 2000), [0.0, np.pi]])
    s, c = np.array([sincos(v) for v in x]).T
    np.testing.assert_allclose(s, np.sin(x), atol=1e-15)
    np.testing.assert_allclose(c, np.cos(x), atol=1e-15)
    y, xx = rng.normal(size=5000), rng.normal(size=5000)
    y[:3], xx[:3] = [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]
    a = np.array([fast_atan2(p, q) for p, q in zip(y, xx, strict=True)])
    np.testing.assert_allclose(a, np.arctan2(y, xx), atol=1e-15)


def test_noise_parameters_map_to_q_and_r():
    q, r = TABLE1.q_diag(), TABLE1.r_diag()
    np.testing.assert_allclose(q, [1e-12] * 3 + [1e-4] * 7)
    np.testing.assert_allclose(r, [0.04] * 4 + [6.4e-5] + [1.6e-5] * 4)
    qb, rb = noise_diagonals(np.stack([TABLE1.tuned(), 2 * TABLE1.tuned()]))
    np.testing.assert_allclose(qb[0], q)
    np.testing.assert_allclose(rb[1], 4 * r)
    assert NoiseParams.from_tuned(TABLE1.tuned()) == TABLE1
    assert len(TUNED) == 7


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: NoiseParams.from_tuned([1e-2] * 6 + [-1.0]), "sigma_steer"),
        (lambda: NoiseParams.from_tuned([1e-2] * 6), "7 tuned"),
        (lambda: NoiseParams(*[np.nan] + [1e-2] * 6), "sigma_v"),
        (lambda: noise_diagonals(np.ones((2, 6))), "shape"),
        (lambda: noise_diagonals(np.array([[1.0] * 6 + [0.0]])), "sigma_steer"),
    ],
)
def test_bad_noise_parameters_name_the_field(make, field):
    with pytest.raises(OdobenchError, match=field):
        make()


def test_encoders_at_rest_hold_eps_even_when_the_state_moves():
    """The standstill gate: a state that believes it moves (a lagging v) holds ε while every
    wheel reads 0, and moves it fully once they turn."""
    state = np.zeros(10)
    state[3] = 0.13
    assert np.all(model.hold_shares(state, R_XY, np.zeros(4)).eps == 0.0)
    assert np.all(model.hold_shares(state, R_XY, np.full(4, 0.3)).eps > 0.85)


def test_f_beta_takes_the_branch_of_the_mean_for_every_sigma_point():
    """A sigma point whose β lies π from the mean's lands on the mean's branch, not its own."""
    eps = np.zeros(4)  # straight ahead: the line of β is 0 (mod π)
    assert model.f_beta(eps, R_XY, 0.0, beta_previous=np.pi) == pytest.approx(0.0)
    assert model.f_beta(eps, R_XY, 0.0, beta_previous=0.2, share=0.0) == pytest.approx(0.2)


def test_out_of_bounds_catches_speeds_rates_and_jumps():
    z = np.array([0.8, 0.8, 0.8, 0.8, 0.5, 0, 0, 0, 0])
    state = np.zeros(10)
    assert not model.out_of_bounds(state, state, z, 0.01)
    fast = state.copy()
    fast[3] = 3.7  # the spin that explained its wheels with v = 3.7 m/s
    assert model.out_of_bounds(fast, state, z, 0.01)
    jumped = state.copy()
    jumped[0] = 3.7
    assert model.out_of_bounds(jumped, state, z, 0.01)
