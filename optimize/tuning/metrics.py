"""The paper's criterion (section III.B.2, eq. 4, Fig. 5): errors against travelled distance,
their 95th-quantile line over all test cases × repetitions, and its area.

For a test case and repetition, the position error ‖p̂ − p‖ (m) and the orientation error
|θ̂ − θ| (°, wrapped into ±180°) are read on a common distance grid L_0 = 0, L_1, …, L_max (the
pose at the first sample whose travelled distance reaches L_g). At each L the q-th percentile
over the cases and repetitions that reach L gives the quantile line; its trapezoid area over
[0, L_max] is S_P95; e_r,p = S_P95 / L_max² (m/m), and likewise e_r,θ (°/m). End errors are
taken at each case's last sample.
"""

from dataclasses import dataclass

import numpy as np

from odobench.conventions import MEAS_NAMES
from odobench.errors import OdobenchError

GRID_STEP_M = 0.25
# A diverged or lost filter scores these errors from that step on: finite, so that a swarm can
# rank it; finite errors are clipped at them, so a runaway filter never scores worse than a
# flagged one.
PENALTY_M = 100.0
PENALTY_DEG = 180.0
# The χ² expectations the consistency columns are read against: a consistent filter's mean NIS
# is the measurement dimension, its mean NEES of (v, ω, β) the number of those states.
EXPECTED = {"nis_mean": float(len(MEAS_NAMES)), "nees_mean": 3.0}
QUANTILE = 95.0
SCALARS = (
    "e_rp",
    "e_rtheta_deg_per_m",
    "end_pos_mean_m",
    "end_pos_p95_m",
    "end_yaw_mean_deg",
    "end_yaw_p95_deg",
    "diverged_share",
    "lost_share",
    "nis_mean",
    "nees_mean",
)
# in every criteria row too, but not among the sweep's columns (its task files predate them)
MORE_SCALARS = ("end_pos_median_m",)


def orientation_error_deg(yaw: np.ndarray, truth_yaw: np.ndarray) -> np.ndarray:
    """|θ̂ − θ| (°) of headings (rad, any shape), the difference wrapped into ±180° first: a
    heading one turn off is no error. The one orientation error of the criterion and the
    recordings."""
    return np.degrees(np.abs((yaw - truth_yaw + np.pi) % (2 * np.pi) - np.pi))


def distance_grid(l_max: float, step: float = GRID_STEP_M) -> np.ndarray:
    """Grid (G,) from 0 to l_max (m) inclusive, every ``step`` m."""
    if not (np.isfinite(l_max) and l_max > 0 and step > 0):
        raise OdobenchError(f"distance grid: need l_max > 0 and step > 0, got {l_max}, {step}")
    n = int(np.ceil(l_max / step - 1e-9))
    return np.minimum(np.arange(n + 1) * step, l_max)


def grid_samples(dist: np.ndarray, grid: np.ndarray):
    """For one case's travelled distance dist (T,) m: (indices (G,), reached (G,)).

    indices[g] is the first sample with dist ≥ grid[g]; grid points beyond the case's length
    take its last sample and reached = False (so indices stay ascending)."""
    reached = grid <= dist[-1] + 1e-9
    idx = np.minimum(np.searchsorted(dist, grid - 1e-9), len(dist) - 1)
    return np.where(reached, idx, len(dist) - 1), reached


def quantile_line(errors: np.ndarray, reached: np.ndarray, q: float = QUANTILE) -> np.ndarray:
    """errors (..., K, G) over K case-repetitions; reached (K, G) -> the q-th percentile (..., G)
    over those that reach each grid point."""
    if not np.all(reached.any(axis=0)):
        raise OdobenchError("quantile line: a grid point that no test case reaches")
    if np.isnan(errors[..., reached]).any():
        raise OdobenchError("quantile line: a NaN error where its case reaches the distance")
    # Grid points that the same cases reach form one block, percentiles of which are one
    # vectorized call: as many calls as distinct case lengths, not one per grid point and
    # configuration (np.nanpercentile's way, 5 % of a tuning's time); the same numbers.
    patterns, block = np.unique(reached.T, axis=0, return_inverse=True)
    line = np.empty(errors.shape[:-2] + errors.shape[-1:])
    for b, rows in enumerate(patterns):
        cols = np.flatnonzero(block.ravel() == b)
        line[..., cols] = np.percentile(
            errors[..., rows, :][..., cols], q, axis=-2, method="linear"
        )
    return line


def relative_criterion(line: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Area of a quantile line (..., G) over the grid, divided by L_max² (eq. 4)."""
    return np.trapezoid(line, grid, axis=-1) / grid[-1] ** 2


@dataclass(frozen=True)
class Criteria:
    """Per filter configuration (shape (P,) each): e_rp (m/m), e_rtheta_deg_per_m (°/m), end
    position error mean / 95th percentile / median (m), end orientation error mean / p95 (°),
    the shares of diverged and of lost filters (``estimator.ukf``: finite but out of physical
    bounds) among all; nis_mean: the mean NIS per step (χ² expectation 9, the measurement
    dimension; far above means the covariance is overconfident, far below too cautious);
    nees_mean: the mean NEES of (v, ω, β) against the Drives' truth (χ² expectation 3; NaN
    without truth); position and orientation quantile lines (P, G)."""

    e_rp: np.ndarray
    e_rtheta_deg_per_m: np.ndarray
    end_pos_mean_m: np.ndarray
    end_pos_p95_m: np.ndarray
    end_yaw_mean_deg: np.ndarray
    end_yaw_p95_deg: np.ndarray
    diverged_share: np.ndarray
    pos_line: np.ndarray
    yaw_line: np.ndarray
    lost_share: np.ndarray | None = None
    nis_mean: np.ndarray | None = None
    nees_mean: np.ndarray | None = None
    end_pos_median_m: np.ndarray | None = None

    def row(self, k: int = 0) -> dict:
        """The scalar criteria of configuration k as a plain dict (those computed: the
        consistency ones need the filter's NIS/NEES and are absent without them)."""
        return {
            key: float(value[k])
            for key in SCALARS + MORE_SCALARS
            if (value := getattr(self, key)) is not None
        }


def criteria(
    pos_err,
    yaw_err_deg,
    reached,
    end_pos,
    end_yaw_deg,
    diverged,
    grid,
    lost=None,
    nis=None,
    nees=None,
) -> Criteria:
    """From errors (P, K, G) on the grid, end errors (P, K), divergence and loss (P, K) bool,
    and (sum, count) pairs of NIS and NEES (P, K) each, summed over K into per-configuration
    means (weighted by steps)."""
    pos_line = quantile_line(pos_err, reached)
    yaw_line = quantile_line(yaw_err_deg, reached)
    return Criteria(
        e_rp=relative_criterion(pos_line, grid),
        e_rtheta_deg_per_m=relative_criterion(yaw_line, grid),
        end_pos_mean_m=end_pos.mean(axis=1),
        end_pos_p95_m=np.percentile(end_pos, QUANTILE, axis=1),
        end_pos_median_m=np.median(end_pos, axis=1),
        end_yaw_mean_deg=end_yaw_deg.mean(axis=1),
        end_yaw_p95_deg=np.percentile(end_yaw_deg, QUANTILE, axis=1),
        diverged_share=diverged.mean(axis=1),
        pos_line=pos_line,
        yaw_line=yaw_line,
        lost_share=None if lost is None else lost.mean(axis=1),
        nis_mean=None if nis is None else _ratio(*nis),
        nees_mean=None if nees is None else _ratio(*nees),
    )


def _ratio(total: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Σ_K total / Σ_K count per configuration ((P, K) each -> (P,)); NaN for no count."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return total.sum(axis=1) / count.sum(axis=1)


def pose_errors(poses: np.ndarray, truth: np.ndarray):
    """Position error (m) and orientation error (°, of the heading difference wrapped into
    ±180°) of poses (..., 3) against truth (..., 3); NaN poses (after a divergence) score the
    finite penalties, and finite errors are clipped at them."""
    dx = poses[..., :2] - truth[..., :2]
    pos = np.hypot(dx[..., 0], dx[..., 1])
    yaw = orientation_error_deg(poses[..., 2], truth[..., 2])
    lost = np.isnan(pos) | np.isnan(yaw)
    return np.where(lost, PENALTY_M, np.minimum(pos, PENALTY_M)), np.where(lost, PENALTY_DEG, yaw)


@dataclass
class Evaluation:
    """The outcome of one scoring call: criteria per configuration and the raw pieces the
    plots need (poses on the grid (P, K, G+1, 3), the last column the case's end)."""

    criteria: Criteria
    pos_err: np.ndarray
    yaw_err_deg: np.ndarray
    reached: np.ndarray
    poses: np.ndarray
    filter_steps: int
