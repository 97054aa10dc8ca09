"""Noise parameters: the 7 tuned standard deviations and the fixed motion-model ones -> Q, R.

Eq. 3: Q = diag(σ_x², σ_y², σ_θ², σ_v², σ_ω², σ_β², σ_ε² × 4),
R = diag(σ_wheel-speed² × 4, σ_yaw-rate², σ_steer² × 4). Table 1's values are ``TABLE1``.
"""

import math
from dataclasses import astuple, dataclass, fields

import numpy as np

from odobench.errors import OdobenchError

TUNED = (
    "sigma_v",
    "sigma_omega",
    "sigma_beta",
    "sigma_eps",
    "sigma_wheel_speed",
    "sigma_yaw_rate",
    "sigma_steer",
)
MOTION_SIGMA = 1e-6  # σ_x (m), σ_y (m), σ_θ (rad) of Table 1, kept fixed (paper, III.B.1)


@dataclass(frozen=True)
class NoiseParams:
    """Standard deviations: σ_v m/s, σ_ω rad/s, σ_β rad, σ_ε rad (process, per step);
    σ_wheel-speed m/s, σ_yaw-rate rad/s, σ_steer rad (measurement); σ_x, σ_y m, σ_θ rad."""

    sigma_v: float
    sigma_omega: float
    sigma_beta: float
    sigma_eps: float
    sigma_wheel_speed: float
    sigma_yaw_rate: float
    sigma_steer: float
    sigma_x: float = MOTION_SIGMA
    sigma_y: float = MOTION_SIGMA
    sigma_theta: float = MOTION_SIGMA

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise OdobenchError(f"noise: {f.name} must be a finite number > 0, got {value!r}")

    @classmethod
    def from_tuned(cls, values) -> "NoiseParams":
        """From the 7 tuned σ's in the order of ``TUNED``."""
        values = [float(v) for v in values]
        if len(values) != len(TUNED):
            raise OdobenchError(f"noise: expected {len(TUNED)} tuned sigmas, got {len(values)}")
        return cls(*values)

    def tuned(self) -> np.ndarray:
        """(7,) in the order of ``TUNED``."""
        return np.array(astuple(self)[: len(TUNED)])

    def q_diag(self) -> np.ndarray:
        """(10,) the diagonal of Q."""
        s = [
            self.sigma_x,
            self.sigma_y,
            self.sigma_theta,
            self.sigma_v,
            self.sigma_omega,
            self.sigma_beta,
            *[self.sigma_eps] * 4,
        ]
        return np.square(s)

    def r_diag(self) -> np.ndarray:
        """(9,) the diagonal of R."""
        s = [*[self.sigma_wheel_speed] * 4, self.sigma_yaw_rate, *[self.sigma_steer] * 4]
        return np.square(s)


TABLE1 = NoiseParams(
    sigma_v=1e-2,
    sigma_omega=1e-2,
    sigma_beta=1e-2,
    sigma_eps=1e-2,
    sigma_wheel_speed=2e-1,
    sigma_yaw_rate=8e-3,
    sigma_steer=4e-3,
)


def noise_diagonals(tuned: np.ndarray, motion_sigma: float = MOTION_SIGMA):
    """Batched eq. 3: tuned (n, 7) σ's -> (Q diagonals (n, 10), R diagonals (n, 9))."""
    tuned = np.asarray(tuned, dtype=float)
    if tuned.ndim != 2 or tuned.shape[1] != len(TUNED):
        raise OdobenchError(f"noise: tuned sigmas must have shape (n, 7), got {tuned.shape}")
    bad = ~np.isfinite(tuned) | (tuned <= 0)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise OdobenchError(
            f"noise: {TUNED[col]} of row {row} must be a finite number > 0, got {tuned[row, col]}"
        )
    n = tuned.shape[0]
    s_v, s_w, s_b, s_e, s_ws, s_yr, s_st = tuned.T
    q = np.empty((n, 10))
    q[:, 0:3] = motion_sigma**2
    q[:, 3], q[:, 4], q[:, 5] = s_v**2, s_w**2, s_b**2
    q[:, 6:10] = (s_e**2)[:, None]
    r = np.empty((n, 9))
    r[:, 0:4] = (s_ws**2)[:, None]
    r[:, 4] = s_yr**2
    r[:, 5:9] = (s_st**2)[:, None]
    return q, r
