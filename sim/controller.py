"""Feed-forward controller: a maneuver's target twist -> steering and drive servo commands.

Inverse kinematics without slip: each wheel is steered along its contact point's target
velocity (folded into ±90°, rolling backwards where folded) and spun at that speed over the
tyre radius. The MuJoCo position and velocity servos close the loop at joint level; there is
no pose feedback, so the ground truth is whatever the physics makes of these commands.

Where a wheel's contact point is at rest its direction is free: it keeps the last direction
(or takes the next one before it first moves). During a ``Stop`` the wheels turn smoothly from
the previous directions to the next ones (straight ahead before the first and after the last
move) and settle before the vehicle moves off.
"""

from dataclasses import dataclass

import numpy as np

from odobench.conventions import WHEELS
from odobench.errors import OdobenchError
from odobench.sim.kinematics import hold_where_undefined, wheel_commands
from odobench.sim.maneuver import Maneuver, PieceKind, smoothstep
from odobench.sim.vehicle import Geometry

STEER_RATE_MAX = 2.5  # rad/s, what the steering servos follow closely (see models/README.md)
SETTLE_S = 0.4  # s of each stop left for the steering servos to settle


@dataclass(frozen=True)
class ServoCommands:
    """Targets at times t (n,) s: steer (n, 4) rad joint angles, wheel_rate (n, 4) rad/s."""

    t: np.ndarray
    steer: np.ndarray
    wheel_rate: np.ndarray


def servo_commands(maneuver: Maneuver, geometry: Geometry, t: np.ndarray) -> ServoCommands:
    """Servo targets at the times t (s, ascending, the physics step grid) for ``maneuver``.

    Raises OdobenchError when a target needs a wheel faster than the drive servos reach, or a
    re-steer while moving (a wheel direction passing ±90°, which needs a Stop), or a stop too
    short for its re-steer.
    """
    vx, vy, omega = maneuver.twist(t)
    steer, speed, moving = wheel_commands(vx, vy, omega, geometry.r_xy)
    steer = hold_where_undefined(steer, moving)

    for piece in maneuver.pieces:
        if piece.kind is not PieceKind.STOP:
            continue
        before = np.flatnonzero(moving.any(axis=1) & (t < piece.t0))
        after = np.flatnonzero(moving.any(axis=1) & (t >= piece.t1))
        # The re-steer spans the stop and any resting samples up to the next move.
        inside = (t >= piece.t0) & (np.arange(len(t)) < (after[0] if after.size else len(t)))
        prev = steer[before[-1]] if before.size else np.zeros(4)
        nxt = steer[after[0]] if after.size else np.zeros(4)
        turn_s = piece.t1 - piece.t0 - SETTLE_S
        needed = 1.5 * np.abs(nxt - prev).max() / STEER_RATE_MAX
        if needed > max(turn_s, 0.0) and needed > 0:
            raise OdobenchError(
                f"maneuver '{maneuver.name}': the Stop at t = {piece.t0:.2f} s is too short to "
                f"re-steer by {np.degrees(np.abs(nxt - prev).max()):.0f}°; it needs "
                f">= {needed + SETTLE_S:.2f} s"
            )
        s = smoothstep((t[inside] - piece.t0) / max(turn_s, 1e-9))[:, None]
        steer[inside] = prev + s * (nxt - prev)

    if len(t) > 1:
        rate = np.abs(np.diff(steer, axis=0)) / np.diff(t)[:, None]
        bad = np.argwhere(rate > STEER_RATE_MAX * 1.01)
        if bad.size:
            k, w = bad[0]
            raise OdobenchError(
                f"maneuver '{maneuver.name}': wheel {WHEELS[w]} must re-steer by "
                f"{np.degrees(abs(steer[k + 1, w] - steer[k, w])):.1f}° within one step at "
                f"t = {t[k]:.2f} s while moving (its direction passes ±90° or its contact point "
                f"stops); insert a Stop there"
            )

    wheel_rate = speed / geometry.tyre_radius
    peak = np.abs(wheel_rate).max(initial=0.0)
    if peak > geometry.max_wheel_rate:
        k, w = np.unravel_index(np.abs(wheel_rate).argmax(), wheel_rate.shape)
        raise OdobenchError(
            f"maneuver '{maneuver.name}': wheel {WHEELS[w]} needs {abs(speed[k, w]):.2f} m/s at "
            f"t = {t[k]:.2f} s; the drive servos reach {geometry.top_speed:.2f} m/s "
            f"({geometry.max_wheel_rate:g} rad/s)"
        )
    return ServoCommands(t=t, steer=steer, wheel_rate=wheel_rate)


def resteer_time(previous, following, geometry: Geometry, *, least: float = 1.0) -> float:
    """Shortest Stop (s, at least ``least``) in which the wheels turn from the directions of
    twist ``previous`` to those of twist ``following`` (each (vx, vy, ω); rest: straight)."""

    def directions(twist):
        steer, _, moving = wheel_commands(*twist, geometry.r_xy)
        return np.where(moving, steer, 0.0)

    turn = np.abs(directions(following) - directions(previous)).max()
    return max(least, 1.5 * turn / STEER_RATE_MAX + SETTLE_S + 0.05)
