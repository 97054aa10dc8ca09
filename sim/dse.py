"""DSE, the efficient maneuver (paper section V.B, Fig. 13): stationary states spread evenly
over the feasible set, visited nearest-first, and cut into test cases of a set length.

States lie on the cell centres of a regular grid of ``states_per_axis``³ cells over the box
v ∈ ±v_max, β ∈ ±90°, ω ∈ ±ω_max, measured in coordinates normalized by those ranges; the
feasible ones with |v| > 0 are kept. From the zero state the maneuver always goes to the
nearest unvisited state (in the same normalized coordinates), holds each for ``hold_s`` and
moves between them in ``transition_s``. Where a transition would turn a wheel through ±90°
while moving (e.g. from forwards to backwards at a turn), the vehicle stops to re-steer.
"""

import itertools
import math
from dataclasses import dataclass

import numpy as np

from odobench.errors import OdobenchError
from odobench.sim.controller import STEER_RATE_MAX, resteer_time
from odobench.sim.feasible import FeasibleSet
from odobench.sim.kinematics import velocity_from_twist, wheel_commands
from odobench.sim.maneuver import Hold, Maneuver, Step, Stop
from odobench.sim.record import Drive
from odobench.sim.vehicle import Geometry


@dataclass(frozen=True)
class DSEParams:
    """states_per_axis: grid density; hold_s, transition_s: s; segment_m: test-case length."""

    states_per_axis: int = 4
    hold_s: float = 5.0
    transition_s: float = 3.0
    segment_m: float = 25.0

    def __post_init__(self):
        n = self.states_per_axis
        if not isinstance(n, int) or isinstance(n, bool) or n < 2:
            raise OdobenchError(f"DSE: states_per_axis must be an integer >= 2, got {n!r}")
        for name in ("hold_s", "transition_s", "segment_m"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise OdobenchError(f"DSE: {name} must be a finite number > 0, got {value!r}")


def _normalizer(feasible: FeasibleSet) -> np.ndarray:
    return np.array([feasible.v_max, feasible.omega_max, math.pi / 2])


def stationary_states(feasible: FeasibleSet, states_per_axis: int) -> np.ndarray:
    """Feasible grid states (K, 3): v (m/s), ω (rad/s), β (rad), in grid order."""
    n = states_per_axis
    centres = -1 + (2 * np.arange(n) + 1) / n
    u = np.stack(np.meshgrid(centres, centres, centres, indexing="ij"), -1).reshape(-1, 3)
    states = u * _normalizer(feasible)
    keep = feasible.contains(states[:, 0], states[:, 1], states[:, 2]) & (
        np.abs(states[:, 0]) > 1e-9
    )
    return states[keep]


def nearest_first(states: np.ndarray, feasible: FeasibleSet) -> np.ndarray:
    """Visiting order: from the zero state, always the nearest unvisited (normalized) state."""
    u = states / _normalizer(feasible)
    order, current = [], np.zeros(3)
    left = list(range(len(u)))
    while left:
        d = np.linalg.norm(u[left] - current, axis=1)
        k = left.pop(int(np.argmin(d)))
        order.append(k)
        current = u[k]
    return np.array(order, dtype=int)


def _components(state) -> tuple[float, float, float]:
    v, omega, beta = state
    vx, vy = velocity_from_twist(v, beta)
    return float(vx), float(vy), float(omega)


def _needs_stop(a, b, geometry: Geometry, duration: float) -> bool:
    """Would the transition from twist a to b (components) in ``duration`` s turn a wheel
    through ±90°, stop a contact point, or steer faster than the servos follow?"""
    s = np.linspace(0.0, 1.0, 401)[:, None]
    twist = (1 - s) * np.array(a) + s * np.array(b)
    steer, _, moving = wheel_commands(twist[:, 0], twist[:, 1], twist[:, 2], geometry.r_xy)
    # the smoothstep runs at up to 1.5 times its mean rate
    rate = 1.5 * np.abs(np.diff(steer, axis=0)) / (duration / (len(s) - 1))
    return bool(np.any(rate > 0.8 * STEER_RATE_MAX) or np.any(~moving[1:-1]))


def dse_maneuver(geometry: Geometry, feasible: FeasibleSet, params: DSEParams | None = None):
    """The efficient maneuver and its stationary states (K, 3) in visiting order."""
    params = params or DSEParams()
    states = stationary_states(feasible, params.states_per_axis)
    if len(states) == 0:
        raise OdobenchError("DSE: no feasible state on this grid; raise states_per_axis")
    states = states[nearest_first(states, feasible)]
    steps: list[Step] = []
    previous = (0.0, 0.0, 0.0)
    for state in states:
        current = _components(state)
        if previous != (0.0, 0.0, 0.0) and _needs_stop(
            previous, current, geometry, params.transition_s
        ):
            steps.append(Stop(resteer_time(previous, current, geometry)))
        steps.append(Hold(*_twist(state), params.hold_s, ramp=params.transition_s))
        previous = current
    maneuver = Maneuver(
        "DSE",
        tuple(steps),
        accel_max=2.0,
        yaw_accel_max=2.0,
        description=f"{len(states)} stationary states, {params.hold_s:g} s each, "
        f"{params.transition_s:g} s transitions",
    )
    return maneuver, states


def _twist(state) -> tuple[float, float, float]:
    v, omega, beta = state
    return float(v), float(beta), float(omega)


def split_segments(drive: Drive, segment_m: float) -> list[Drive]:
    """Cut a Drive into test cases of ``segment_m`` travelled metres (the last may be shorter),
    each starting at its own true pose; consecutive segments share their boundary sample."""
    if not (math.isfinite(segment_m) and segment_m > 0):
        raise OdobenchError(f"segment_m must be a finite number > 0, got {segment_m}")
    # each cut at the first sample a full segment length past the previous cut, so every
    # full segment reaches segment_m (by less than one sample's travel more)
    bounds = [0]
    while True:
        nxt = int(np.searchsorted(drive.dist, drive.dist[bounds[-1]] + segment_m))
        if nxt >= len(drive.t):
            break
        bounds.append(nxt)
    if bounds[-1] < len(drive.t) - 1:
        bounds.append(len(drive.t) - 1)
    return [
        drive.segment(i0, i1, f"{drive.name}-{k + 1:02d}")
        for k, (i0, i1) in enumerate(itertools.pairwise(bounds))
        if i1 > i0
    ]
