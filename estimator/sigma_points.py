"""Scaled (Merwe) sigma points: parameters, weights and the regularized matrix square root.

α = 1, β = 2, κ = 0, so λ = α²(n + κ) − n = 0: the 2n points sit at ±√n σ, the mean weight
of the centre point is 0 and every covariance weight is ≥ 0 (centre: 2, others 1/(2n)).
Non-negative weights keep the predicted covariances positive semi-definite by construction,
where the popular α = 10⁻³ gives a centre weight of −10⁶ and cancels digits.

The ε states follow almost deterministically from v, β and ω (eq. 1g), so their variance can
collapse towards the tuned σ_ε² — and below what a Cholesky factor resolves when σ_ε is tiny.
The square root therefore floors the β and ε variances at ``DIRECTION_VARIANCE_FLOOR`` before
factorizing; the floor is inactive for any σ ≥ 10⁻⁴ rad.

The square root is the *upper* triangular factor, A = U Uᵀ (the Cholesky factor of A with rows
and columns reversed, reversed back), not the lower Cholesky factor: column k of U is non-zero
in rows 0 … k only. The pose x, y, θ comes first in the state and feeds neither the other
states (eq. 1) nor the measurements (eq. 2), so the sigma points along U's first three columns
differ from the centre point in the pose alone, and the points along column k leave every
state after k at the centre's value: the compiled filter (``estimator.ukf``) propagates only
what a point changes.
"""

import numpy as np

ALPHA, BETA, KAPPA = 1.0, 2.0, 0.0
DIRECTION_VARIANCE_FLOOR = 1e-8  # rad², (10⁻⁴ rad)²
FLOORED = slice(5, 10)  # β, ε


def weights(n: int, alpha: float = ALPHA, beta: float = BETA, kappa: float = KAPPA):
    """(wm, wc, scale): mean and covariance weights (2n + 1,) and n + λ."""
    lam = alpha**2 * (n + kappa) - n
    wm = np.full(2 * n + 1, 0.5 / (n + lam))
    wc = wm.copy()
    wm[0] = lam / (n + lam)
    wc[0] = lam / (n + lam) + (1 - alpha**2 + beta)
    return wm, wc, n + lam


class NotPositiveDefinite(ArithmeticError):
    """A covariance is no longer positive definite (after symmetrization): the filter diverged."""


def regularized_sqrt(a: np.ndarray, scale: float) -> np.ndarray:
    """The sigma-point offsets Uᵀ (n, n) (rows: the columns of U) of A (n, n) = scale · P,
    symmetrized and with the β, ε floor: U is the upper triangular factor A' = U Uᵀ (see the
    module notes), so the k-th row returned is non-zero in its first k + 1 entries only.

    The call signature matches filterpy's ``sqrt_method`` (it is given (n + λ) P; its sigma
    points are x ± the rows).
    """
    a = (a + a.T) / 2
    d = np.diagonal(a)[FLOORED]
    idx = np.arange(a.shape[0])[FLOORED]
    a[idx, idx] = np.maximum(d, DIRECTION_VARIANCE_FLOOR * scale)
    if not np.all(np.isfinite(a)):
        raise NotPositiveDefinite("non-finite covariance")
    try:
        lower = np.linalg.cholesky(a[::-1, ::-1])
    except np.linalg.LinAlgError as e:
        raise NotPositiveDefinite(str(e)) from None
    return lower[::-1, ::-1].T  # Uᵀ, U = J L J upper triangular for J A J = L Lᵀ


def sigma_points(x: np.ndarray, p: np.ndarray, scale: float) -> np.ndarray:
    """(2n + 1, n) points x, x ± columns of U, U Uᵀ = scale · P (``regularized_sqrt``), from the
    mean x (n,) and covariance p (n, n)."""
    u = regularized_sqrt(scale * p, scale)
    return np.concatenate([x[None], x + u, x - u])
