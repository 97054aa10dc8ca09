"""Scaled (Merwe) sigma points: parameters, weights and the regularized matrix square root.

α = 1, β = 2, κ = 0, so λ = α²(n + κ) − n = 0: the 2n points sit at ±√n σ, the mean weight
of the centre point is 0 and every covariance weight is ≥ 0 (centre: 2, others 1/(2n)).
Non-negative weights keep the predicted covariances positive semi-definite by construction,
where the popular α = 10⁻³ gives a centre weight of −10⁶ and cancels digits.

The ε states follow almost deterministically from v, β and ω (eq. 1g), so their variance can
collapse towards the tuned σ_ε² — and below what a Cholesky factor resolves when σ_ε is tiny.
The square root therefore floors the β and ε variances at ``DIRECTION_VARIANCE_FLOOR`` before
factorizing; the floor is inactive for any σ ≥ 10⁻⁴ rad.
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
    """Upper factor U (UᵀU = A') of A = scale · P, symmetrized and with the β, ε floor.

    The call signature matches filterpy's ``sqrt_method`` (it is given (n + λ) P).
    """
    a = (a + a.T) / 2
    d = np.diagonal(a)[FLOORED]
    idx = np.arange(a.shape[0])[FLOORED]
    a[idx, idx] = np.maximum(d, DIRECTION_VARIANCE_FLOOR * scale)
    if not np.all(np.isfinite(a)):
        raise NotPositiveDefinite("non-finite covariance")
    try:
        return np.linalg.cholesky(a).T
    except np.linalg.LinAlgError as e:
        raise NotPositiveDefinite(str(e)) from None


def sigma_points(x: np.ndarray, p: np.ndarray, scale: float) -> np.ndarray:
    """(2n + 1, n) points x, x ± columns of √(scale · P)."""
    u = regularized_sqrt(scale * p, scale)
    return np.concatenate([x[None], x + u, x - u])
