"""The end pose measured on the floor (paper VII.B, Fig. 20, eq. 7): two laser marks, front and
rear, located by their distances to two reference points, give the vehicle's position and
heading.

Reference frame: Ref 1 at the origin, Ref 2 at (0, d_R) on the y axis (eq. 7). A point with
distances d1 to Ref 1 and d2 to Ref 2 lies at y = (d1² − d2² + d_R²) / (2 d_R),
x = ±√(d1² − y²); the marks must all lie on one stated side of the reference line (x > 0 for
side = +1), which makes the solution unique. The COG lies on the segment between the marks at
the known offsets (front mark ``front_m`` ahead of it, rear mark ``rear_m`` behind it), the
heading is the direction from the rear to the front mark. The marks' measured spacing must
match front_m + rear_m within ``SPACING_TOLERANCE_M`` + 5 × the distance accuracy, or the
distances or offsets are wrong. Errors propagate linearly from the distance accuracy (1σ,
independent).
"""

import math
from dataclasses import dataclass

import numpy as np

from odobench.errors import OdobenchError

SPACING_TOLERANCE_M = 0.03  # m: the marks' measured spacing against front_m + rear_m


def trilaterate(d1: float, d2: float, baseline: float, side: int = 1) -> np.ndarray:
    """The point (x, y) at distances d1, d2 (m) from Ref 1 (0, 0) and Ref 2 (0, baseline)."""
    for name, value in (("d1", d1), ("d2", d2), ("baseline", baseline)):
        if not (math.isfinite(value) and value > 0):
            raise OdobenchError(f"trilateration: {name} must be a finite distance > 0, got {value}")
    if side not in (1, -1):
        raise OdobenchError(f"trilateration: side must be +1 or -1, got {side}")
    if d1 + d2 < baseline or abs(d1 - d2) > baseline:
        raise OdobenchError(
            f"trilateration: distances {d1:.4f} m and {d2:.4f} m violate the triangle "
            f"inequality with the {baseline:.4f} m reference baseline"
        )
    y = (d1 * d1 - d2 * d2 + baseline * baseline) / (2 * baseline)
    return np.array([side * math.sqrt(max(d1 * d1 - y * y, 0.0)), y])


def distances(point, baseline: float, side: int = 1) -> tuple[float, float]:
    """The inverse: distances of a point (x, y) to Ref 1 and Ref 2; it must be on ``side``."""
    x, y = float(point[0]), float(point[1])
    if x * side <= 0:
        raise OdobenchError(
            f"trilateration: point ({x:.3f}, {y:.3f}) is not on the stated side "
            f"({'+' if side > 0 else '-'}x) of the reference line"
        )
    return math.hypot(x, y), math.hypot(x, y - baseline)


@dataclass(frozen=True)
class MeasuredPose:
    """x, y (m) of the COG and yaw (rad) in the reference frame, with 1σ uncertainties."""

    x: float
    y: float
    yaw: float
    sigma_position_m: float
    sigma_yaw_rad: float


def pose_from_marks(
    front: tuple[float, float],
    rear: tuple[float, float],
    *,
    baseline: float,
    front_m: float,
    rear_m: float,
    side: int = 1,
    accuracy_m: float = 0.0,
) -> MeasuredPose:
    """COG pose from the distances (to Ref 1, Ref 2) of the front and rear marks."""
    if not (front_m + rear_m > 0 and math.isfinite(front_m + rear_m)):
        raise OdobenchError("marks: front_m + rear_m must be a finite distance > 0")

    def pose(d: np.ndarray) -> np.ndarray:
        pf = trilaterate(d[0], d[1], baseline, side)
        pr = trilaterate(d[2], d[3], baseline, side)
        cog = pr + (pf - pr) * rear_m / (front_m + rear_m)
        return np.array([cog[0], cog[1], math.atan2(pf[1] - pr[1], pf[0] - pr[0])])

    d = np.array([*front, *rear], dtype=float)
    between = trilaterate(d[0], d[1], baseline, side) - trilaterate(d[2], d[3], baseline, side)
    spacing = float(np.hypot(*between))
    tolerance = SPACING_TOLERANCE_M + 5 * accuracy_m
    if abs(spacing - (front_m + rear_m)) > tolerance:
        raise OdobenchError(
            f"marks: the measured distances put the marks {spacing:.3f} m apart, but front_m + "
            f"rear_m = {front_m + rear_m:.3f} m (tolerance {tolerance:.3f} m): check the "
            f"distances and the mark offsets"
        )
    p = pose(d)
    # linear error propagation with a central-difference Jacobian of the 4 distances
    h = 1e-6
    jac = np.stack([(pose(d + h * e) - pose(d - h * e)) / (2 * h) for e in np.eye(4)], axis=1)
    cov = accuracy_m**2 * jac @ jac.T
    return MeasuredPose(p[0], p[1], p[2], math.sqrt(cov[0, 0] + cov[1, 1]), math.sqrt(cov[2, 2]))
