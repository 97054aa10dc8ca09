"""How the common scale of a tuning's σ's trades accuracy for consistency.

The criterion (eq. 4) scores the position errors only. Multiplying every tuned σ by one
factor k keeps the ratios of Q to R: a linear filter whose initial covariance scaled too
would keep its estimates and claim k² times its covariance; this one is not linear, and a
few of its parts do not scale (the pose's process noise, the start speed's doubt, the
direction variance floor). Where e_r,p hardly moves over k, the criterion leaves the scale
free, and the mean NIS (χ² expectation 9) says which scale would describe the errors. Every
k is scored in one call on the same noise (common random numbers), so a difference between
two k is the scale's.
"""

from dataclasses import dataclass

import numpy as np

from odobench.errors import OdobenchError
from odobench.optimize.tuning.evaluation import Evaluator

SCALES = (0.1, 0.3, 1.0, 2.0, 3.0, 5.0, 10.0, 30.0)


@dataclass(frozen=True)
class ScaleProbe:
    """Per factor k (``scales``, k = 1 the σ's as tuned): e_rp (m/m), the mean NIS per step
    (expectation 9), the mean NEES of (v, ω, β) (expectation 3; NaN without truth) and the
    share of filters lost or diverged."""

    scales: list[float]
    e_rp: list[float]
    nis_mean: list[float]
    nees_mean: list[float]
    failed_share: list[float]

    def to_json(self) -> dict:
        """JSON-ready: a value that is not finite (no filter left to average) is None."""
        return {
            "scales": self.scales,
            **{
                key: [v if np.isfinite(v) else None for v in getattr(self, key)]
                for key in ("e_rp", "nis_mean", "nees_mean", "failed_share")
            },
        }


def probe_scale(
    evaluator: Evaluator, sigmas: np.ndarray, scales: tuple[float, ...] = SCALES
) -> ScaleProbe:
    """Score ``sigmas`` (7,) times each factor of ``scales`` on the evaluator's noise."""
    k = np.asarray(scales, float)
    if k.ndim != 1 or k.size == 0 or not np.all(np.isfinite(k) & (k > 0)):
        raise OdobenchError(f"common scale: scales must be finite factors > 0, got {scales}")
    c = evaluator.evaluate_sigmas(k[:, None] * np.asarray(sigmas, float)[None]).criteria
    return ScaleProbe(
        scales=k.tolist(),
        e_rp=c.e_rp.tolist(),
        nis_mean=c.nis_mean.tolist(),
        nees_mean=c.nees_mean.tolist(),
        failed_share=(c.lost_share + c.diverged_share).tolist(),
    )
