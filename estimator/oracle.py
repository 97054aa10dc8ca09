"""filterpy's UnscentedKalmanFilter set up with this project's model, sigma points and
square root: the independent implementation the tests and the benchmark compare against.
filterpy is a test dependency, imported when called."""

import numpy as np

from odobench.estimator import model
from odobench.estimator.sigma_points import ALPHA, BETA, KAPPA, regularized_sqrt, weights


def filterpy_ukf(q_diag, r_diag, r_xy, dt: float, start_pose, first_measurement):
    """A filterpy UKF started like ``run_filters`` starts; step it with ``step``.

    q_diag (10,), r_diag (9,) variances; r_xy (4, 2) m; dt s; start_pose (3,) (x, y m, θ rad);
    first_measurement (9,)."""
    from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter

    _, _, scale = weights(model.N_STATE)
    points = MerweScaledSigmaPoints(
        model.N_STATE,
        alpha=ALPHA,
        beta=BETA,
        kappa=KAPPA,
        sqrt_method=lambda a: regularized_sqrt(a, scale),
    )
    ukf = UnscentedKalmanFilter(
        dim_x=model.N_STATE,
        dim_z=model.N_MEAS,
        dt=dt,
        points=points,
        fx=lambda x, dt, shares: model.process(x, dt, r_xy, shares),
        hx=lambda x: model.observe(x, r_xy),
        x_mean_fn=model.mean_x,
        residual_z=model.innovation,  # the steering innovation is the model's, not assumed
        state_add=model.add_x,
    )
    ukf.x = model.initial_state(start_pose, first_measurement, r_xy)
    ukf.P = model.initial_covariance(q_diag, r_diag)
    ukf.Q, ukf.R = np.diag(q_diag), np.diag(r_diag)
    return ukf


def step(ukf, z, q_diag, r_xy) -> None:
    """One filterpy predict + update on the measurement z (9,), with this step's holds and Q
    (from q_diag (10,) variances; r_xy (4, 2) m)."""
    holds = model.hold_shares(ukf.x, r_xy, z)
    ukf.Q = np.diag(model.process_noise(q_diag, holds))
    ukf.predict(shares=holds)
    ukf.update(z)
