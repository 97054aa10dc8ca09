"""The odometry model of the paper: process model eq. 1, observation model eq. 2, f_β.

State (10): x, y (m), θ (rad, unwrapped), v (m/s), ω (rad/s), β (rad), ε_fl, ε_fr, ε_rl, ε_rr
(rad). Measurement (9): wheel speeds fl, fr, rl, rr (m/s), yaw rate (rad/s), steering angles
fl, fr, rl, rr (rad). Wheel contact points ``r_xy`` (4, 2) m relative to the COG are passed in.

This is the readable numpy version; it broadcasts over leading axes (a state (10,) or sigma
points (k, 10)). ``estimator.ukf`` implements the same arithmetic in a compiled kernel.

Choices beyond the paper, and why (what each measurably changes: the table of deviations in
docs/method.md):

- **Branches of β and ε.** Eq. 1g's arctan folds ε into ±90°, and β is likewise a direction
  folded into ±90°. At the ±90° steering stop (crab driving) a fold would flip ε by 180°
  between neighbouring sigma points, and with it the sign of the predicted wheel speed (eq. 2a).
  So every direction is taken on the branch (mod π) nearest its previous value:
  ε' = ε + atan(cross / dot) of the new direction against the old one. ε therefore stays on
  the branch of the steering angle δ it starts from and is measured by — the wheel's own
  angle, within ±90° but for slip and sensor noise — and is never folded.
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
  w = |u|² / (|u|² + u₀²) · z²/(z² + u₀²) of its eq.-1g step, u being the contact-point speed
  of *each sigma point itself*, z the largest |wheel speed| of the sample being filtered (the
  encoders count over exactly the interval the step predicts) and u₀ = ``HOLD_SPEED``
  (0.1 m/s). The encoder gate is needed because v̂ lags a stop by ~0.1 s with Table 1's σ's
  (see "What Table 1 leaves" below): with the state's u alone, ε keeps taking most of a step
  towards straight ahead while the wheels re-steer at rest, far off the steering readings;
  those innovations, through the v–ε covariance, hold v̂ above 0 with every wheel reading 0,
  and the spin that follows settles on a wrong v̂, ω̂ and ε.
  *Per sigma point, not from the mean state:* w(u)·∠u is a smooth function of (v, β, ω) whose
  slope in u is bounded by ~1/u₀, whereas the direction ∠u alone turns by 1/|u| per m/s; with
  one share from the mean for all points, every sigma point near rest gets that 1/|u| slope.
  Pulling away from a stop onto a preset arc, v̂ lags the speed ramp while ω̂ follows the gyro,
  so the mean state's ICR is far off for the first moments; sigma points a little apart in v
  then predict ε degrees apart, and the steering channels' corrections, through that nonlinear
  ε–(x, v, ω, θ) covariance, move the position and θ and push ω̂ below the gyro. The smooth
  share per point keeps those corrections small.
  β moves by the share smoothstep((g − 0.8) / 0.16) of its step, g = (λ₁ − λ₂)/(λ₁ + λ₂) ∈
  [0, 1] the eigenvalue gap of the mean state's N: g = 1 for a rigid motion, ≈ 0.99 with a few
  degrees of steering noise, 0.48 for rotation on the spot (φ undetermined). A held β does not
  spread: σ_β² enters Q by the same share (``process_noise``), since Q_β models the error of an
  f_β step that is not taken.
- **One branch of β for all sigma points.** (v, β) and (−v, β ± π) are one motion. Taking each
  sigma point's f_β line on the branch nearest its *own* β keeps any π-offset among them:
  through stops and a spin on the spot σ_β grows unobserved until its sigma points
  (±√10 σ_β) lie π apart, and they stay so once moving, predicting opposite wheel speeds; v̂
  then follows a reversal from the wrong side. The line is taken on the branch nearest the
  *mean* β (``Holds.beta_branch``), so a moving filter's β spread is that of f_β(ε) alone.
- **Start.** x, y, θ: the known start pose; ε: the first steering readings; β: f_β of them; ω:
  the first yaw rate; v: the least-squares speed of the first wheel speeds. That wheel sample
  may have no interval of its own (an encoder's first sample, a segment cut from a drive), so
  v starts with the variance σ_wheel-speed²/4 + ``START_SPEED_SD``² (1 m/s): the first
  updates, not the first sample, set v (``tests/estimator/test_filter_states.py`` checks what
  a first sample of 0 costs on a start at speed).
- **What Table 1 leaves, and the square root.** With σ_v = 0.01 m/s per step against
  σ_wheel-speed = 0.2 m/s (four wheels: 0.1), v's gain is ≈ 0.1 per step: v̂ lags a speed ramp
  by ~0.1 s while ω̂ follows the gyro. The lag alone is harmless (a scalar Kalman filter on v
  with the same q and r, integrated along the true heading, ends a parallel pull-away
  practically on the truth), but eq. 1g predicts ε from the lagging v̂ and the current ω̂, so
  pulling away onto a preset arc the steering innovations grow to degrees. How the filter
  spreads them onto x depends on the sigma points' square root
  (``sigma_points.regularized_sqrt``). With the lower Cholesky factor (x, y, θ first) the
  points of the pose columns also carry v, ω, β, ε by their correlations, so the steering
  channels correct x through them and every parallel pull-away adds to the position error.
  With the upper factor (P = U Uᵀ, U upper triangular) the points of U's first three columns
  move the pose only, and the steering channels move x far less.
  ``tests/estimator/test_filter_states.py`` checks what is left with the UM7 gyro's noise
  alone: on DSA and on DSE no case's mean end error exceeds 3 × the median. The reference
  maneuvers are not held to that: there the gyro-only dead reckoning itself exceeds it (the
  circle is five times longer than the rest), and the filter ends the circle closer than dead
  reckoning does. The upper factor also lets
  the kernel skip those six points' propagation of the non-pose states.
- **Lost filters** (``out_of_bounds``, applied by ``estimator.ukf``): a filter whose state stays
  finite but leaves what its own measurements allow physically for ``LOST_STEPS`` steps in a
  row is lost from the first of them: |v| above twice the largest wheel speed + 0.5 m/s, |ω|
  above twice the gyro + 0.5 rad/s, or a 10 cm position jump in one step. A windowed NIS
  against its χ² bound is not used: tuned σ's are not honest covariances (Table 1's
  σ_wheel-speed of 0.2 m/s is far above a 3840-PPR encoder's noise, so NIS sits far below 9 on
  a filter that tracks well, and far above it on overconfident swarm particles that still
  track), so such a bound flags by tuning, not by track. NIS and NEES are reported instead.
- **Residuals.** θ is unwrapped and β, ε move continuously, so sigma-point residuals are
  plain differences: then the resampled points' spread is exactly P⁻ and the posterior
  P⁻ − K S Kᵀ stays positive semi-definite by construction. (Wrapping them mod π once a
  spread passes ±90° breaks that and the filter diverges.) The steering innovation is a plain
  difference too: a steering sensor measures the joint angle δ, not a line mod π — δ = +89°
  and −91° point the wheel, rolling forwards, in opposite directions, and eq. 2a's wheel
  speed changes sign between them. Wrapping it into ±90° (or folding ε back by π beyond
  ±100°) would let a filter in crab at β = 90° take a noisy reading just past 90° for one just
  past −90°: ε and then β swing to −90° with v̂ still positive, and the filter drives the other
  way (``tests/estimator/test_filter_states.py`` crabs with readings past ±90°).
"""

from typing import NamedTuple

import numpy as np

from odobench.conventions import MEAS_NAMES, WHEELS

N_STATE = 10
N_MEAS = len(MEAS_NAMES)  # 9, in the order of odobench.conventions.MEAS_NAMES
STATE_NAMES = ("x", "y", "theta", "v", "omega", "beta", *(f"eps_{w}" for w in WHEELS))
V, OMEGA, BETA = 3, 4, 5
EPS = slice(6, 10)
HOLD_SPEED = 0.1  # m/s, u₀ of the standstill hold of ε (per sigma point and encoder gate)
BETA_GAP = (0.8, 0.96)  # f_β eigenvalue gap g below which β holds, above which it moves fully
MM_FLOOR = 1e-12  # m², keeps mᵀm > 0 (m = 0 only for rotation about the COG)
# A filter is lost once its state leaves these bounds for LOST_STEPS steps in a row (see
# ``out_of_bounds``): |v| > LOST_FACTOR · max|wheel speed| + LOST_SPEED, |ω| > LOST_FACTOR ·
# |gyro| + LOST_RATE, or one step's position change > that speed bound · Δt + LOST_JUMP.
START_SPEED_SD = 1.0  # m/s, doubt on the first sample's speed, beyond its σ_wheel-speed / 2
LOST_FACTOR = 2.0
LOST_SPEED = 0.5  # m/s
LOST_RATE = 0.5  # rad/s
LOST_JUMP = 0.1  # m
LOST_STEPS = 50  # 0.5 s at 100 Hz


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
    """f_β's core: the COG velocity direction line φ (...) rad (mod π) that best fits the wheel
    directions eps (..., 4) rad at the contact points r_xy (4, 2) m to a rigid motion, and the
    eigenvalue gap g (...) ∈ [0, 1]."""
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


def f_beta(eps, r_xy, beta_branch, beta_previous=None, share=1.0):
    """β (...) rad from the wheel directions eps (..., 4) rad (eq. 1f): the line φ of
    ``rigid_direction`` taken on the branch nearest ``beta_branch`` (rad; the mean state's β,
    the same for every sigma point), reached by ``share`` of the step from ``beta_previous``
    (default: ``beta_branch``)."""
    phi, _ = rigid_direction(eps, r_xy)
    target = beta_branch + wrap_half_pi(phi - beta_branch)
    previous = beta_branch if beta_previous is None else beta_previous
    return previous + share * (target - previous)


class Holds(NamedTuple):
    """What the mean state decides for all its sigma points: the share of its eq.-1f step that
    β (()) takes, the encoder gate of ε's eq.-1g steps ((4,); each sigma point's own
    contact-point speed scales it further in ``process``), and the branch β is taken on (rad)."""

    beta: float
    eps: np.ndarray
    beta_branch: float


def standstill_gate(wheel_speeds):
    """The share (()) of eq. 1g's ε step the wheel encoders allow: z²/(z² + u₀²), z the
    largest |wheel speed| (m/s) of the sample being filtered — 0 when no wheel turned in the
    interval the step predicts."""
    z = np.max(np.abs(np.asarray(wheel_speeds)[..., :4]), axis=-1)
    return z * z / (z * z + HOLD_SPEED**2)


def hold_shares(state, r_xy, wheel_speeds) -> Holds:
    """The ``Holds`` of the mean state (10,) for the step to the sample whose wheel speeds
    (4,) m/s (or the whole measurement (9,)) are given."""
    _, gap = rigid_direction(state[EPS], r_xy)
    lo, hi = BETA_GAP
    g = np.clip((gap - lo) / (hi - lo), 0.0, 1.0)
    gate = standstill_gate(wheel_speeds)
    return Holds(g * g * (3 - 2 * g), np.full(4, gate), state[BETA])


def process_noise(q_diag, holds: Holds):
    """Q's diagonal (10,) of one step from q_diag (10,) variances: σ_β² enters by the share β
    moves (a held β does not spread)."""
    q = np.array(q_diag, dtype=float)
    q[BETA] *= holds.beta
    return q


def process(state, dt: float, r_xy, holds: Holds):
    """Eq. 1: state (..., 10) at step k -> (..., 10) at k + 1 (dt s); r_xy (4, 2) m; holds:
    ``hold_shares`` of the mean state."""
    beta_share, eps_share, beta_branch = holds
    x, y, theta, v, omega, beta = (state[..., i] for i in range(6))
    eps = state[..., EPS]
    heading = beta + theta + omega * dt / 2
    out = np.empty_like(state)
    out[..., 0] = x + v * dt * np.cos(heading)
    out[..., 1] = y + v * dt * np.sin(heading)
    out[..., 2] = theta + omega * dt
    out[..., 3] = v
    out[..., 4] = omega
    out[..., 5] = f_beta(eps, r_xy, beta_branch, beta, beta_share)
    v_, beta_, omega_ = v[..., None], beta[..., None], omega[..., None]
    num = v_ * np.sin(beta_) + r_xy[:, 0] * omega_  # eq. 1g, lateral
    den = v_ * np.cos(beta_) - r_xy[:, 1] * omega_  # eq. 1g, longitudinal
    speed2 = num * num + den * den  # each point's own contact-point speed² (see module notes)
    out[..., EPS] = turn_towards(eps, den, num, speed2 / (speed2 + HOLD_SPEED**2) * eps_share)
    return out


def observe(state, r_xy):
    """Eq. 2: state (..., 10) -> predicted measurement (..., 9) (m/s, rad/s, rad); r_xy (4, 2) m."""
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
    """Measurement z (9,) minus prediction: plain differences (see the module notes)."""
    return z - z_predicted


def mean_x(sigmas, wm):
    """Weighted mean of sigma points (k, 10) -> (10,)."""
    return np.dot(wm, sigmas)


def add_x(x, dx):
    """State x (10,) + correction dx (10,) (every component moves continuously)."""
    return x + dx


def initial_state(start_pose, first_measurement, r_xy):
    """The state that starts the odometry (10,), from start_pose (3,) (x, y m, θ rad), the
    first measurement (9,) and r_xy (4, 2) m.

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
    """P0 (10, 10) from q_diag (10,) and r_diag (9,) variances: the motion-model ones for the
    known pose; σ_wheel-speed² / 4 + ``START_SPEED_SD``² for v (one sample of four wheels, which
    may not hold: see the module notes), σ_yaw-rate² for ω, σ_steer² for β and each ε (they
    come from measurements)."""
    q, r = np.asarray(q_diag), np.asarray(r_diag)
    v0 = r[0] / 4 + START_SPEED_SD**2
    return np.diag(np.concatenate([q[0:3], [v0, r[4], r[5]], r[5:9]]))


def out_of_bounds(state, state_before, z, dt: float) -> bool:
    """Whether a posterior state (10,) leaves what the measurement z (9,) allows physically.

    For a rigid body the COG velocity is a convex combination of the contact-point velocities
    (the COG lies inside the wheelbase), so |v| ≤ max_i |u_i|, and a rolling wheel reads |u_i|;
    the bound doubles that and adds LOST_SPEED for slip and encoder quantization (a 96-PPR
    encoder reads 0 or 2.1 m/s at parking speeds). |ω| is bounded by the gyro alike, and a
    step's position change (state_before -> state) by the speed bound times Δt plus LOST_JUMP:
    a correction of more than 10 cm in 10 ms is no odometry.
    """
    speed = LOST_FACTOR * np.max(np.abs(z[:4])) + LOST_SPEED
    rate = LOST_FACTOR * abs(z[4]) + LOST_RATE
    jump = np.hypot(*(state[:2] - state_before[:2])) > speed * dt + LOST_JUMP
    return bool(abs(state[V]) > speed or abs(state[OMEGA]) > rate or jump)
