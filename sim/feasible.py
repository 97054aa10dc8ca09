"""The feasible parking state set of (v, ω, β) (paper section V.A, Fig. 11 and 12).

Three limits:

- speed |v| ≤ 7 km/h and direction |β| ≤ 90°;
- the instantaneous centre of rotation (ICR) stays in area 4, outside the strip between the
  line through the left wheels and the line through the right wheels (y = ±r_y in the vehicle
  frame). For a twist (v, β, ω) the ICR lies at (−v sin β / ω, v cos β / ω), so
  |y_ICR| ≥ r_y  ⇔  |ω| ≤ |v| |cos β| / r_y. This is eq. 6's bound |ω| ≤ |v| / r_min made
  exact for this geometry: the shortest admissible turning radius is r_y / |cos β|, reached
  with the ICR on a wheel line (those wheels then stand at ±90°). Crabbing at β = ±90° admits
  no rotation at all. Inside area 4 every wheel's direction stays within ±90° without folding,
  so the vehicle moves between such states without stopping to re-steer (4L ↔ 4R passes
  through the ICR at infinity);
- lateral acceleration |v ω| ≤ a_y,max = 0.5 m/s² (Fig. 12).
"""

import math
from dataclasses import dataclass

import numpy as np

from odobench.errors import OdobenchError

V_MAX = 7 / 3.6  # m/s
A_Y_MAX = 0.5  # m/s²


@dataclass(frozen=True)
class FeasibleSet:
    """r_y: m, lateral distance of the wheel lines from the COG (the larger of left/right)."""

    r_y: float
    v_max: float = V_MAX
    a_y_max: float = A_Y_MAX

    def __post_init__(self):
        for name in ("r_y", "v_max", "a_y_max"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise OdobenchError(
                    f"feasible set: {name} must be a finite number > 0, got {value!r}"
                )

    def omega_bound(self, v, beta):
        """Largest admissible |ω| (rad/s) at speed v (m/s) and direction β (rad)."""
        v, beta = np.abs(np.asarray(v, float)), np.asarray(beta, float)
        icr = v * np.abs(np.cos(beta)) / self.r_y
        with np.errstate(divide="ignore"):
            lateral = np.where(v > 0, self.a_y_max / np.where(v > 0, v, 1.0), np.inf)
        return np.minimum(icr, lateral)

    def contains(self, v, omega, beta, *, tol: float = 1e-9):
        """Is each (v m/s, ω rad/s, β rad) feasible? Broadcasts; returns bool array."""
        v, omega, beta = (np.asarray(a, float) for a in (v, omega, beta))
        return (
            (np.abs(v) <= self.v_max + tol)
            & (np.abs(beta) <= np.pi / 2 + tol)
            & (np.abs(omega) <= self.omega_bound(v, beta) + tol)
        )

    @property
    def omega_max(self) -> float:
        """Largest |ω| anywhere in the set: where the ICR and lateral limits meet at β = 0."""
        v = min(math.sqrt(self.a_y_max * self.r_y), self.v_max)
        return float(self.omega_bound(v, 0.0))

    def boundary(self, n_v: int = 41, n_beta: int = 37):
        """Points (v, β, ±ω_max(v, β)) on the upper and lower boundary surfaces, for plots:
        arrays (2, n_v, n_beta) each."""
        v = np.linspace(-self.v_max, self.v_max, n_v)
        beta = np.linspace(-np.pi / 2, np.pi / 2, n_beta)
        vv, bb = np.meshgrid(v, beta, indexing="ij")
        w = self.omega_bound(vv, bb)
        return np.stack([vv, vv]), np.stack([bb, bb]), np.stack([w, -w])


def feasible_set_for(r_xy: np.ndarray, **limits) -> FeasibleSet:
    """The feasible set of a vehicle with contact points r_xy (4, 2) m."""
    return FeasibleSet(r_y=float(np.abs(np.asarray(r_xy)[:, 1]).max()), **limits)
