"""Named reference maneuvers with known answers (straight line, crab, circle, spin, …).

Each builder sizes its hold so that the whole target profile, ramps included, covers the
stated distance or yaw angle; the physics decides how closely the vehicle follows.
"""

import math
from collections.abc import Callable

from odobench.errors import OdobenchError
from odobench.sim.maneuver import Hold, Maneuver, Stop

ACCEL = 0.5  # m/s², gentle parking acceleration
YAW_ACCEL = 0.5  # rad/s²


def _translation(name: str, v: float, beta: float, distance: float, description: str) -> Maneuver:
    """Cover ``distance`` m at constant (v, β), ω = 0; wheels re-steer in stops if β ≠ 0."""
    ramp = Maneuver("ramp", (Hold(v, beta, 0.0, 0.0),), ACCEL, YAW_ACCEL).duration / 2
    hold = distance / abs(v) - ramp  # each ramp covers |v|·ramp/2
    move = Hold(v, beta, 0.0, hold)
    steps = (move,) if beta == 0 else (Stop(), move, Stop())
    return Maneuver(name, steps, ACCEL, YAW_ACCEL, description)


def _turn(name: str, v: float, omega: float, yaw: float, description: str) -> Maneuver:
    """Turn by ``yaw`` rad at constant (v, β = 0, ω), from and to re-steering stops."""
    ramp = Maneuver("ramp", (Hold(v, 0.0, omega, 0.0),), ACCEL, YAW_ACCEL).duration / 2
    hold = yaw / abs(omega) - ramp
    return Maneuver(
        name, (Stop(), Hold(v, 0.0, omega, hold), Stop()), ACCEL, YAW_ACCEL, description
    )


CIRCLE_SPEED = 1.5  # m/s
CIRCLE_RADIUS = 8.0  # m

REFERENCE: dict[str, Callable[[], Maneuver]] = {
    "straight": lambda: _translation("straight", 1.5, 0.0, 10.0, "forward 10 m at 1.5 m/s"),
    "crab90": lambda: _translation(
        "crab90", 1.0, math.pi / 2, 10.0, "sideways to the left 10 m at 1 m/s (β = 90°)"
    ),
    "diagonal45": lambda: _translation(
        "diagonal45", 1.0, math.pi / 4, 10.0, "diagonally forward-left 10 m at 1 m/s (β = 45°)"
    ),
    "circle": lambda: _turn(
        "circle",
        CIRCLE_SPEED,
        CIRCLE_SPEED / CIRCLE_RADIUS,
        2 * math.pi,
        f"one full left turn, radius {CIRCLE_RADIUS:g} m at {CIRCLE_SPEED:g} m/s (β = 0)",
    ),
    "spin": lambda: _turn("spin", 0.0, 0.4, math.pi, "rotation on the spot by 180° at 0.4 rad/s"),
    "reverse": lambda: _translation("reverse", -1.0, 0.0, 10.0, "backwards 10 m at 1 m/s"),
}


def maneuver_by_name(name: str) -> Maneuver:
    """The named reference maneuver; unknown names raise with the list of known ones."""
    try:
        return REFERENCE[name]()
    except KeyError:
        raise OdobenchError(
            f"maneuver: unknown name '{name}'; known: {', '.join(REFERENCE)}"
        ) from None
