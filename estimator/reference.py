"""The UKF for one filter, written for clarity; ``estimator.ukf`` must agree with it.

Each step (the conventions of filterpy 2.0's UnscentedKalmanFilter):

1. predict: sigma points of (x, P) pass through eq. 1; their weighted mean and covariance
   plus Q give the prior (x⁻, P⁻); sigma points are drawn anew from (x⁻, P⁻);
2. update: those points pass through eq. 2; mean ẑ and covariance S (+ R), cross covariance
   Pxz; K = Pxz S⁻¹; x = x⁻ + K (z − ẑ), P = P⁻ − K S Kᵀ.

Row 0 of the measurements only starts the filter (``model.initial_state``); the pose track
has one row per measurement row, row 0 being the start pose.
"""

from dataclasses import dataclass

import numpy as np

from odobench.estimator import model
from odobench.estimator.sigma_points import NotPositiveDefinite, sigma_points, weights


@dataclass
class ReferenceUKF:
    """One filter. q_diag (10,), r_diag (9,) variances; r_xy (4, 2) m; dt s."""

    r_xy: np.ndarray
    dt: float
    q_diag: np.ndarray
    r_diag: np.ndarray
    x: np.ndarray
    p: np.ndarray

    def __post_init__(self):
        self.wm, self.wc, self.scale = weights(model.N_STATE)
        self.r = np.diag(self.r_diag)

    @classmethod
    def start(cls, r_xy, dt, q_diag, r_diag, start_pose, first_measurement) -> "ReferenceUKF":
        """Started at start_pose (3,) (x, y m, θ rad) from the first measurement (9,)."""
        x0 = model.initial_state(start_pose, first_measurement, r_xy)
        p0 = model.initial_covariance(q_diag, r_diag)
        return cls(np.asarray(r_xy), dt, np.asarray(q_diag), np.asarray(r_diag), x0, p0)

    def _covariance(self, a, b):
        """Σ Wc_k a_k b_kᵀ of deviations a (k, n), b (k, m)."""
        return (a * self.wc[:, None]).T @ b

    def predict(self, z: np.ndarray) -> None:
        """Step to the sample z (9,): its wheel speeds gate the standstill hold."""
        holds = model.hold_shares(self.x, self.r_xy, z)
        points = sigma_points(self.x, self.p, self.scale)
        points = model.process(points, self.dt, self.r_xy, holds)
        self.x = model.mean_x(points, self.wm)
        dev = points - self.x
        self.p = self._covariance(dev, dev) + np.diag(model.process_noise(self.q_diag, holds))

    def update(self, z: np.ndarray) -> None:
        """Correct with the measurement z (9,)."""
        points = sigma_points(self.x, self.p, self.scale)
        zs = model.observe(points, self.r_xy)
        z_mean = self.wm @ zs
        dz, dx = zs - z_mean, points - self.x
        s = self._covariance(dz, dz) + self.r
        pxz = self._covariance(dx, dz)
        k = np.linalg.solve(s, pxz.T).T  # K = Pxz S⁻¹ (S symmetric)
        self.x = model.add_x(self.x, k @ model.innovation(z, z_mean))
        self.p = self.p - k @ s @ k.T

    def step(self, z: np.ndarray) -> None:
        """Predict to and correct with the measurement z (9,); NotPositiveDefinite: it diverged."""
        self.predict(z)
        self.update(z)
        if not (np.all(np.isfinite(self.x)) and np.all(np.isfinite(self.p))):
            raise NotPositiveDefinite("non-finite state")


def run_reference(measurements, q_diag, r_diag, start_pose, r_xy, dt):
    """Filter one measurement series (T, 9) -> (poses (T, 3) x, y m, θ rad; diverged_at: step
    or −1).

    q_diag (10,), r_diag (9,) variances; start_pose (3,); r_xy (4, 2) m; dt s. After a
    divergence the remaining poses are NaN.
    """
    measurements = np.asarray(measurements, dtype=float)
    poses = np.full((len(measurements), 3), np.nan)
    ukf = ReferenceUKF.start(r_xy, dt, q_diag, r_diag, start_pose, measurements[0])
    poses[0] = ukf.x[:3]
    for t in range(1, len(measurements)):
        try:
            if not np.all(np.isfinite(measurements[t])):
                raise NotPositiveDefinite("non-finite measurement")
            ukf.step(measurements[t])
        except NotPositiveDefinite:
            return poses, t
        poses[t] = ukf.x[:3]
    return poses, -1
