"""The odometry model of the paper: process model eq. 1, observation model eq. 2, f_β.

State (10): x, y (m), θ (rad, unwrapped), v (m/s), ω (rad/s), β (rad), ε_fl, ε_fr, ε_rl, ε_rr
(rad). Measurement (9): wheel speeds fl, fr, rl, rr (m/s), yaw rate (rad/s), steering angles
fl, fr, rl, rr (rad). Wheel contact points ``r_xy`` (4, 2) m relative to the COG are passed in.

This is the readable numpy version; it broadcasts over leading axes (a state (10,) or sigma
points (k, 10)). ``estimator.ukf`` implements the same arithmetic in a compiled kernel.

Choices beyond the paper, and why:

- **Branches of β and ε.** Eq. 1g's arctan folds ε into ±90°, and β is likewise a direction
  folded into ±90°. At the ±90° steering stop (crab driving) a fold would flip ε by 180°
  between neighbouring sigma points, and with it the sign of the predicted wheel speed (eq. 2a).
  So every direction is taken on the branch (mod π) nearest its previous value:
  ε' = ε + atan(cross / dot) of the new direction against the old one. The state mean folds ε
  back by π only once it is more than ``EPS_FOLD_MARGIN`` beyond ±90°, so ε stays on the
  branch of the wheel's rolling direction.
- **f_β.** The paper uses a lookup table from the four ε_i. Here: a rigid twist with COG
  velocity direction φ and curvature κ = ω/|V| moves contact point i along ε_i exactly when
  sin(ε_i − φ) = κ m_i, m_i = r_xi cos ε_i + r_yi sin ε_i. Eliminating κ by least squares
  leaves min over unit c = (cos φ, sin φ) of cᵀ N c, N = Aᵀ(I − m mᵀ / mᵀm) A with rows
  A_i = (sin ε_i, −cos ε_i): φ is the minor eigenvector of a 2 × 2 matrix, in closed form
  (½ atan2). It is exact on rigid-body kinematics (the residual is then 0), never divides by
  the ICR distance (κ → 0 as the ICR goes to infinity) and returns a direction line, which is
  what β is.
- **Standstill and re-steering.** Eq. 1g has no answer when a contact point is at rest, and on
  sigma points that straddle v = ω = 0 it scatters ε over ±90°, which no Gaussian describes
  (the filter diverges within a few steps of a stop). So ε moves only by the share
  w = |u|² / (|u|² + u₀²) of its eq.-1g step, u being the contact-point speed of the *mean*
  state and u₀ = ``HOLD_SPEED``: at rest ε holds (and follows the steering measurements);
  moving, w → 1 (0.94 at 0.2 m/s, and the lag does not accumulate: eq. 1g is re-evaluated every
  step). Likewise β: wheel directions that fit no rigid motion with V ≠ 0 — wheels
  re-steering at a stop, or rotation on the spot, where V = 0 — leave φ undetermined (f_β's
  two eigenvalues approach each other and φ jumps between sigma points). So β moves by the
  share smoothstep((g − 0.8) / 0.16) of its step, g = (λ₁ − λ₂)/(λ₁ + λ₂) ∈ [0, 1] the
  eigenvalue gap of the mean state's N: g = 1 for a rigid motion, g ≈ 0.99 with a few degrees
  of steering noise, g = 0.48 for this geometry's rotation on the spot.
- **Residuals.** θ is unwrapped and β, ε move continuously, so sigma-point residuals are
  plain differences: then the resampled points' spread is exactly P⁻ and the posterior
  P⁻ − K S Kᵀ stays positive semi-definite by construction. (Wrapping them mod π once a
  spread passes ±90° breaks that and the filter diverges.) Only the innovation of a steering
  angle wraps into ±π/2, since a measured direction line is the same mod π.
"""

import numpy as np

N_STATE = 10
N_MEAS = 9
STATE_NAMES = ("x", "y", "theta", "v", "omega", "beta", "eps_fl", "eps_fr", "eps_rl", "eps_rr")
MEAS_NAMES = (
    "wheel_speed_fl",
    "wheel_speed_fr",
    "wheel_speed_rl",
    "wheel_speed_rr",
    "yaw_rate",
    "steer_fl",
    "steer_fr",
    "steer_rl",
    "steer_rr",
)
V, OMEGA, BETA = 3, 4, 5
EPS = slice(6, 10)
EPS_FOLD_MARGIN = np.pi / 18  # 10°: beyond ±(90° + margin) the mean of ε folds back by π
HOLD_SPEED = 0.05  # m/s, u₀ of the standstill hold of ε
BETA_GAP = (0.8, 0.96)  # f_β eigenvalue gap g below which β holds, above which it moves fully
MM_FLOOR = 1e-12  # m², keeps mᵀm > 0 (m = 0 only for rotation about the COG)


def wrap_half_pi(a):
    """Wrap direction lines into [−π/2, π/2) (rad): a and a ± π are the same line."""
    return a - np.pi * np.floor(a / np.pi + 0.5)


def turn_towards(previous, dir_x, dir_y, share=1.0):
    """``previous`` turned by ``share`` of its angle to the line (dir_x, dir_y), that line taken
    on the branch (mod π) nearest ``previous`` (rad). A zero direction keeps ``previous``."""
    c, s = np.cos(previous), np.sin(previous)
    cross = c * dir_y - s * dir_x
    dot = c * dir_x + s * dir_y
    with np.errstate(divide="ignore", invalid="ignore"):
        step = np.arctan(cross / dot)
    return previous + share * np.where(cross == 0.0, 0.0, step)


def rigid_direction(eps, r_xy):
    """f_β's core: the COG velocity direction line φ (rad, mod π) that best fits the wheel
    directions eps (..., 4) rad to a rigid motion, and the eigenvalue gap g ∈ [0, 1]."""
    c, s = np.cos(eps), np.sin(eps)
    m = r_xy[:, 0] * c + r_xy[:, 1] * s
    mm = np.sum(m * m, axis=-1) + MM_FLOOR
    am_x, am_y = np.sum(s * m, axis=-1), -np.sum(c * m, axis=-1)
    a = np.sum(s * s, axis=-1) - am_x * am_x / mm
    b = -np.sum(s * c, axis=-1) - am_x * am_y / mm
    d = np.sum(c * c, axis=-1) - am_y * am_y / mm
    major = 0.5 * np.arctan2(2 * b, a - d)
    gap = np.sqrt((a - d) ** 2 + 4 * b * b) / (a + d)
    return major + np.pi / 2, gap


def f_beta(eps, r_xy, beta_previous, share=1.0):
    """β from the four wheel directions (eq. 1f), on the branch nearest ``beta_previous``."""
    phi, _ = rigid_direction(eps, r_xy)
    return beta_previous + share * wrap_half_pi(phi - beta_previous)


def hold_shares(state, r_xy):
    """Shares of their eq.-1f/1g steps that β and ε take, from the mean state (10,):
    (β share (), ε shares (4,))."""
    v, omega, beta = state[V], state[OMEGA], state[BETA]
    ux = v * np.cos(beta) - r_xy[:, 1] * omega
    uy = v * np.sin(beta) + r_xy[:, 0] * omega
    speed2 = ux * ux + uy * uy
    _, gap = rigid_direction(state[EPS], r_xy)
    lo, hi = BETA_GAP
    g = np.clip((gap - lo) / (hi - lo), 0.0, 1.0)
    return g * g * (3 - 2 * g), speed2 / (speed2 + HOLD_SPEED**2)


def process(state, dt: float, r_xy, shares):
    """Eq. 1: state (..., 10) at step k -> (..., 10) at k + 1 (dt s); shares: the holds of β
    and ε (``hold_shares`` of the mean state)."""
    beta_share, eps_share = shares
    x, y, theta, v, omega, beta = (state[..., i] for i in range(6))
    eps = state[..., EPS]
    heading = beta + theta + omega * dt / 2
    out = np.empty_like(state)
    out[..., 0] = x + v * dt * np.cos(heading)
    out[..., 1] = y + v * dt * np.sin(heading)
    out[..., 2] = theta + omega * dt
    out[..., 3] = v
    out[..., 4] = omega
    out[..., 5] = f_beta(eps, r_xy, beta, beta_share)
    v_, beta_, omega_ = v[..., None], beta[..., None], omega[..., None]
    num = v_ * np.sin(beta_) + r_xy[:, 0] * omega_  # eq. 1g, lateral
    den = v_ * np.cos(beta_) - r_xy[:, 1] * omega_  # eq. 1g, longitudinal
    out[..., EPS] = turn_towards(eps, den, num, eps_share)
    return out


def observe(state, r_xy):
    """Eq. 2: state (..., 10) -> predicted measurement (..., 9)."""
    v, omega, beta = state[..., V, None], state[..., OMEGA, None], state[..., BETA, None]
    eps = state[..., EPS]
    out = np.empty((*state.shape[:-1], N_MEAS))
    out[..., 0:4] = v * np.cos(eps - beta) + omega * (
        r_xy[:, 0] * np.sin(eps) - r_xy[:, 1] * np.cos(eps)
    )
    out[..., 4] = state[..., OMEGA]
    out[..., 5:9] = eps
    return out


def innovation(z, z_predicted):
    """Measurement z (9,) minus prediction, steering angles wrapped into ±π/2."""
    d = z - z_predicted
    d[..., 5:9] = wrap_half_pi(d[..., 5:9])
    return d


def fold_eps(state):
    """Fold ε components lying beyond ±(π/2 + margin) back by π (in place; returns state)."""
    eps = state[..., EPS]
    beyond = np.abs(eps) > np.pi / 2 + EPS_FOLD_MARGIN
    state[..., EPS] = np.where(beyond, wrap_half_pi(eps), eps)
    return state


def mean_x(sigmas, wm):
    """Weighted mean of sigma points (k, 10) -> (10,), ε folded to its rolling branch."""
    return fold_eps(np.dot(wm, sigmas))


def add_x(x, dx):
    """x + dx with ε folded to its rolling branch."""
    return fold_eps(x + dx)


def initial_state(start_pose, first_measurement, r_xy):
    """The state that starts the odometry (10,).

    Pose: the known start pose (x, y, θ). ε: the first steering measurements. β: f_β of
    those (branch nearest 0). ω: the first yaw-rate measurement. v: the least-squares speed
    that explains the first wheel speeds through eq. 2a given ε, β and ω.
    """
    z = np.asarray(first_measurement, dtype=float)
    eps = z[5:9].copy()
    beta = f_beta(eps, r_xy, 0.0)
    omega = z[4]
    a = np.cos(eps - beta)
    b = omega * (r_xy[:, 0] * np.sin(eps) - r_xy[:, 1] * np.cos(eps))
    v = np.dot(a, z[0:4] - b) / np.dot(a, a)
    return np.concatenate([np.asarray(start_pose, dtype=float), [v, omega, beta], eps])


def initial_covariance(q_diag, r_diag):
    """P0 (10, 10): the motion-model variances for the known pose; σ_wheel-speed² / 4 for v
    (four wheels), σ_yaw-rate² for ω, σ_steer² for β and each ε (they come from measurements)."""
    q, r = np.asarray(q_diag), np.asarray(r_diag)
    return np.diag(np.concatenate([q[0:3], [r[0] / 4, r[4], r[5]], r[5:9]]))
