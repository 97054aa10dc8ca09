"""The Maneuver: a target body-twist profile over time, with smooth transitions and stops.

A maneuver is a sequence of steps. ``Hold(v, beta, omega, duration)`` drives at a constant
target twist; ``Stop(duration)`` stands still while the wheels re-steer. Between steps the
target moves smoothly (a C¹ smoothstep in the body-frame components vx, vy, ω) with bounded
acceleration; the vehicle starts and ends at rest. Interpolating (vx, vy) rather than (v, β)
keeps the ramps from and to rest at a constant instantaneous centre of rotation, so the wheels
need not re-steer while they speed up or slow down.
"""

import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from odobench.errors import OdobenchError
from odobench.sim.kinematics import HALF_PI, velocity_from_twist

# Peak slope of the smoothstep 3τ² − 2τ³ is 1.5: a ramp of Δ over T peaks at 1.5 Δ / T.
_SMOOTHSTEP_PEAK = 1.5


def smoothstep(tau):
    """3τ² − 2τ³ on [0, 1], clipped outside."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau * tau * (3.0 - 2.0 * tau)


def _finite(owner: str, **values: float) -> None:
    for name, value in values.items():
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise OdobenchError(f"{owner}: {name} must be a finite number, got {value!r}")


@dataclass(frozen=True)
class Hold:
    """Drive at a constant target twist for ``duration`` s once the transition into it ends.

    v: signed speed at the COG (m/s); beta: its direction in the vehicle frame (rad, ±π/2);
    omega: yaw rate (rad/s); ramp: the transition into it lasts at least this long (s), and
    longer where the acceleration limits need it.
    """

    v: float
    beta: float
    omega: float
    duration: float
    ramp: float = 0.0  # s, least duration of the transition into this hold

    def __post_init__(self):
        _finite("Hold", v=self.v, beta=self.beta, omega=self.omega, duration=self.duration)
        _finite("Hold", ramp=self.ramp)
        if self.ramp < 0:
            raise OdobenchError(f"Hold: ramp must be >= 0 s, got {self.ramp}")
        if abs(self.beta) > HALF_PI + 1e-12:
            raise OdobenchError(
                f"Hold: beta must lie within ±90°, got {math.degrees(self.beta):.2f}°"
            )
        if self.duration < 0:
            raise OdobenchError(f"Hold: duration must be >= 0 s, got {self.duration}")
        if self.v == 0 and self.omega == 0:
            raise OdobenchError("Hold: v and omega are both 0; use Stop for standstill")

    @property
    def components(self) -> tuple[float, float, float]:
        """(vx, vy, ω) in the vehicle frame."""
        vx, vy = velocity_from_twist(self.v, self.beta)
        return float(vx), float(vy), float(self.omega)


@dataclass(frozen=True)
class Stop:
    """Stand still for ``duration`` s; the wheels re-steer to the next step's directions."""

    duration: float = 2.0

    def __post_init__(self):
        _finite("Stop", duration=self.duration)
        if self.duration <= 0:
            raise OdobenchError(f"Stop: duration must be > 0 s, got {self.duration}")


Step = Hold | Stop


class PieceKind(Enum):
    RAMP = "ramp"
    HOLD = "hold"
    STOP = "stop"


@dataclass(frozen=True)
class Piece:
    """One interval of the target timeline: the twist goes from ``start`` to ``end`` (vx, vy, ω)."""

    kind: PieceKind
    t0: float
    t1: float
    start: tuple[float, float, float]
    end: tuple[float, float, float]


_REST = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Maneuver:
    """A named target profile. accel_max: m/s² (COG, body frame); yaw_accel_max: rad/s²."""

    name: str
    steps: tuple[Step, ...]
    accel_max: float = 0.5
    yaw_accel_max: float = 0.5
    description: str = ""
    pieces: tuple[Piece, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if not self.name or not isinstance(self.name, str):
            raise OdobenchError(f"Maneuver: name must be a non-empty string, got {self.name!r}")
        object.__setattr__(self, "steps", tuple(self.steps))
        if not self.steps:
            raise OdobenchError(f"maneuver '{self.name}': steps must not be empty")
        for i, step in enumerate(self.steps):
            if not isinstance(step, (Hold, Stop)):
                raise OdobenchError(
                    f"maneuver '{self.name}': step {i} is not a Hold or Stop: {step!r}"
                )
        _finite(
            f"maneuver '{self.name}'", accel_max=self.accel_max, yaw_accel_max=self.yaw_accel_max
        )
        if self.accel_max <= 0 or self.yaw_accel_max <= 0:
            raise OdobenchError(f"maneuver '{self.name}': accel_max and yaw_accel_max must be > 0")
        object.__setattr__(self, "pieces", self._build_pieces())

    def transition_time(self, start, end) -> float:
        """Shortest smoothstep duration (s) between two twists within the acceleration limits."""
        dv = math.hypot(end[0] - start[0], end[1] - start[1])
        dw = abs(end[2] - start[2])
        return _SMOOTHSTEP_PEAK * max(dv / self.accel_max, dw / self.yaw_accel_max)

    def _build_pieces(self) -> tuple[Piece, ...]:
        pieces: list[Piece] = []
        t, current = 0.0, _REST

        def ramp_to(target, least=0.0):
            nonlocal t, current
            duration = max(self.transition_time(current, target), least)
            if target == current:
                duration = 0.0
            if duration > 0:
                pieces.append(Piece(PieceKind.RAMP, t, t + duration, current, target))
                t += duration
            current = target

        for step in self.steps:
            if isinstance(step, Hold):
                ramp_to(step.components, step.ramp)
                kind = PieceKind.HOLD
            else:
                ramp_to(_REST)
                kind = PieceKind.STOP
            if step.duration > 0:
                pieces.append(Piece(kind, t, t + step.duration, current, current))
                t += step.duration
        ramp_to(_REST)
        return tuple(pieces)

    @property
    def duration(self) -> float:
        """Total duration (s), ending at rest."""
        return self.pieces[-1].t1

    def twist(self, t):
        """Target body-frame components at times t (s): (vx, vy, ω), each shaped like t."""
        t = np.asarray(t, dtype=float)
        t0 = np.array([p.t0 for p in self.pieces])
        t1 = np.array([p.t1 for p in self.pieces])
        start = np.array([p.start for p in self.pieces])
        end = np.array([p.end for p in self.pieces])
        i = np.clip(np.searchsorted(t0, t, side="right") - 1, 0, len(self.pieces) - 1)
        s = smoothstep((t - t0[i]) / (t1[i] - t0[i]))[..., None]
        out = start[i] + s * (end[i] - start[i])
        out[t >= self.duration] = 0.0
        return out[..., 0], out[..., 1], out[..., 2]

    def to_dict(self) -> dict:
        """A JSON-able description (for Drive metadata and cache keys)."""
        return {
            "name": self.name,
            "accel_max": self.accel_max,
            "yaw_accel_max": self.yaw_accel_max,
            "steps": [
                {"hold": [s.v, s.beta, s.omega, s.duration, s.ramp]}
                if isinstance(s, Hold)
                else {"stop": s.duration}
                for s in self.steps
            ],
        }


def planned_path(maneuver: Maneuver, dt: float = 1e-3):
    """The path the target profile describes, integrated without slip from pose (0, 0, 0).

    Returns t (n,) s and poses (n, 3): x, y (m), yaw (rad); the last row is the pose the
    maneuver is meant to end in.
    """
    t = np.arange(0.0, maneuver.duration + dt, dt)
    vx, vy, omega = maneuver.twist(t + dt / 2)  # midpoint rule
    yaw = np.concatenate([[0.0], np.cumsum(omega * dt)])
    mid = yaw[:-1] + omega * dt / 2
    c, s = np.cos(mid), np.sin(mid)
    x = np.concatenate([[0.0], np.cumsum((c * vx - s * vy) * dt)])
    y = np.concatenate([[0.0], np.cumsum((s * vx + c * vy) * dt)])
    return np.concatenate([t, [t[-1] + dt]]), np.stack([x, y, yaw], axis=1)
