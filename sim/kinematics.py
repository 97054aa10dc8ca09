"""Planar rigid-body kinematics of a vehicle with four individually steerable (±90°) wheels.

The body twist is (v, β, ω) at the COG: v signed speed (m/s, v < 0 drives backwards),
β ∈ [−π/2, π/2] its direction in the vehicle frame (rad), ω yaw rate (rad/s). Wheel positions
``r_xy`` (4, 2) are the contact points relative to the COG in the vehicle frame (m), in the
order fl, fr, rl, rr. All functions broadcast over leading axes: scalars or (T,) twists give
(..., 4) wheel quantities.
"""

import numpy as np

HALF_PI = np.pi / 2


def fold_direction(angle):
    """Fold a direction (rad) into [−π/2, π/2]; return (folded, sign).

    A wheel whose required direction lies beyond ±90° points the opposite way and rolls
    backwards, so sign is −1 there. ±π/2 themselves are kept (both ends are in range).
    """
    angle = np.arctan2(np.sin(angle), np.cos(angle))  # wrap into (−π, π]
    beyond = np.abs(angle) > HALF_PI
    folded = np.where(beyond, angle - np.copysign(np.pi, angle), angle)
    return folded, np.where(beyond, -1.0, 1.0)


def twist_from_velocity(vx, vy):
    """Body-frame velocity components (m/s) of the COG -> (v signed m/s, β rad in ±π/2)."""
    beta, sign = fold_direction(np.arctan2(vy, vx))
    return sign * np.hypot(vx, vy), beta


def velocity_from_twist(v, beta):
    """(v, β) -> body-frame velocity components (vx, vy) in m/s."""
    return v * np.cos(beta), v * np.sin(beta)


def contact_velocity(vx, vy, omega, r_xy):
    """Velocity of each wheel's contact point as a point of the chassis, in the vehicle frame.

    vx, vy: (...) m/s; omega: (...) rad/s; r_xy: (4, 2) m -> (ux, uy), each (..., 4) m/s.
    """
    vx, vy, omega = (np.asarray(a, dtype=float)[..., None] for a in (vx, vy, omega))
    return vx - omega * r_xy[:, 1], vy + omega * r_xy[:, 0]


def wheel_velocity_angles(v, beta, omega, r_xy):
    """ε_i of eq. 1g: direction of each contact point's velocity, folded into ±π/2 (rad).

    v, beta, omega: (...) -> (..., 4). Where a contact point is at rest the direction is
    undefined and 0 is returned (arctan2 of zeros).
    """
    v, beta, omega = (np.asarray(a, dtype=float)[..., None] for a in (v, beta, omega))
    num = v * np.sin(beta) + r_xy[:, 0] * omega
    den = v * np.cos(beta) - r_xy[:, 1] * omega
    return fold_direction(np.arctan2(num, den))[0]


def wheel_speeds(v, beta, omega, eps, r_xy):
    """Wheel speeds along ε_i, eq. 2a (m/s, negative when the wheel rolls backwards).

    v, beta, omega: (...); eps: (..., 4) rad -> (..., 4) m/s.
    """
    v, beta, omega = (np.asarray(a, dtype=float)[..., None] for a in (v, beta, omega))
    return v * np.cos(eps - beta) + omega * (r_xy[:, 0] * np.sin(eps) - r_xy[:, 1] * np.cos(eps))


def wheel_commands(vx, vy, omega, r_xy, *, at_rest_m_s: float = 1e-9):
    """Steering angles and signed rolling speeds that realise a body twist without slip.

    vx, vy: (...) m/s body-frame COG velocity; omega: (...) rad/s; r_xy: (4, 2) m.
    Returns steer (..., 4) rad folded into ±π/2, speed (..., 4) m/s along the steered wheel,
    and moving (..., 4) bool: False where the contact point is (nearly) at rest, so the
    steering angle there is free and must be chosen by the caller.
    """
    ux, uy = contact_velocity(vx, vy, omega, r_xy)
    steer, sign = fold_direction(np.arctan2(uy, ux))
    speed = np.hypot(ux, uy)
    return steer, sign * speed, speed > at_rest_m_s


def hold_where_undefined(values: np.ndarray, defined: np.ndarray) -> np.ndarray:
    """Carry the last defined value forward over undefined samples (axis 0), vectorized.

    Samples before the first defined one take that first value; a column never defined is 0.
    Used for directions (steering, ε, β) where the velocity they describe vanishes.
    values, defined: (n, k) -> (n, k).
    """
    n = values.shape[0]
    idx = np.where(defined, np.arange(n)[:, None], -1)
    last = np.maximum.accumulate(idx, axis=0)
    first = np.where(defined.any(axis=0), defined.argmax(axis=0), -1)
    last = np.where(last < 0, first[None, :], last)
    held = np.take_along_axis(values, np.maximum(last, 0), axis=0)
    return np.where(last < 0, 0.0, held)
