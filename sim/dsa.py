"""DSA, the library of omnidirectional parking maneuvers (the paper's 35 maneuvers from 8
scenarios, [3] there): geometric paths with starts and stops that use the ±90° steering.

Every maneuver starts at pose (0, 0, 0) heading along a street (+x); parking spaces lie to the
right (y < 0) or, mirrored, to the left. A maneuver is written as a sequence of primitives —
``move`` (translate a distance along a direction β), ``arc`` (turn about an instantaneous
centre at a lateral distance), ``rotate`` (turn on the spot) — each from rest to rest, with a
stop between primitives just long enough for the wheels to re-steer. Its parking space is the
pose the target profile ends in (``sim.maneuver.planned_path``).
"""

import math
from dataclasses import dataclass

from odobench.errors import OdobenchError
from odobench.sim.controller import resteer_time
from odobench.sim.maneuver import Hold, Maneuver, Step, Stop
from odobench.sim.vehicle import Geometry

ACCEL = 1.2  # m/s², peak of the smoothstep ramps (their mean is 2/3 of it)
YAW_ACCEL = 1.2  # rad/s²
CRUISE = 1.8  # m/s, driving along the street (the parking limit is 7 km/h = 1.94 m/s)
SLOW = 0.8  # m/s, manoeuvring into a space
ROTATE = 0.5  # rad/s, turning on the spot
STOP_S = 0.4  # s, the shortest stop (between primitives that need no re-steering)


@dataclass(frozen=True)
class DSAManeuver:
    """One DSA maneuver: its scenario (one of ``SCENARIOS``) and its Maneuver."""

    scenario: str
    maneuver: Maneuver

    @property
    def name(self) -> str:
        return self.maneuver.name


class _Plan:
    """Builds a maneuver from primitives, each from rest to rest."""

    def __init__(self, name: str, geometry: Geometry, description: str):
        self.name, self.geometry, self.description = name, geometry, description
        self.holds: list[Hold] = []

    def _ramp_time(self, hold: Hold) -> float:
        """Duration of the ramp from rest to the hold (and back)."""
        return Maneuver("ramp", (hold,), ACCEL, YAW_ACCEL).duration / 2

    def move(self, distance: float, beta_deg: float = 0.0, speed: float = SLOW) -> "_Plan":
        """Translate |distance| m along direction β (°); distance < 0 drives backwards."""
        v = math.copysign(speed, distance)
        probe = Hold(v, math.radians(beta_deg), 0.0, 0.0)
        return self._add(probe, abs(distance) / speed)

    def arc(
        self,
        radius: float,
        yaw_deg: float,
        speed: float = SLOW,
        beta_deg: float = 0.0,
        backwards: bool = False,
    ) -> "_Plan":
        """Turn by yaw (°) with the ICR at lateral distance |radius| m, left for radius > 0."""
        v = -speed if backwards else speed
        omega = v / radius
        if (omega > 0) != (yaw_deg > 0):
            raise OdobenchError(f"DSA '{self.name}': arc of {yaw_deg}° cannot turn that way")
        probe = Hold(v, math.radians(beta_deg), omega, 0.0)
        return self._add(probe, abs(math.radians(yaw_deg) / omega))

    def rotate(self, yaw_deg: float, rate: float = ROTATE) -> "_Plan":
        """Turn on the spot by yaw (°)."""
        probe = Hold(0.0, 0.0, math.copysign(rate, yaw_deg), 0.0)
        return self._add(probe, abs(math.radians(yaw_deg)) / rate)

    def _add(self, probe: Hold, time_at_speed: float) -> "_Plan":
        """Append the primitive: ``time_at_speed`` s of the probe's twist, ramps included (a
        rest-to-rest ramp pair at constant shape covers as much as half its time at speed)."""
        if not time_at_speed > 0:
            raise OdobenchError(f"DSA '{self.name}': a primitive must move, got {time_at_speed} s")
        ramp = self._ramp_time(probe)
        if ramp > time_at_speed:  # too short for its speed: slower, so that it just peaks
            f = math.sqrt(time_at_speed / ramp)
            probe = Hold(probe.v * f, probe.beta, probe.omega * f, 0.0)
            time_at_speed, ramp = time_at_speed / f, ramp * f
        self.holds.append(Hold(probe.v, probe.beta, probe.omega, max(time_at_speed - ramp, 0.0)))
        return self

    def build(self) -> Maneuver:
        steps: list[Step] = []
        previous = (0.0, 0.0, 0.0)  # parked with straight wheels
        for hold in self.holds:
            steps.append(Stop(resteer_time(previous, hold.components, self.geometry, least=STOP_S)))
            steps.append(hold)
            previous = hold.components
        steps.append(Stop(resteer_time(previous, (0.0, 0.0, 0.0), self.geometry, least=STOP_S)))
        return Maneuver(self.name, tuple(steps), ACCEL, YAW_ACCEL, self.description)


def _sides():
    return (("right", -1.0), ("left", 1.0))


def _conventional(geometry):
    """Reverse S-curve into a gap behind the vehicle."""
    for side, s in _sides():
        for radius, yaw in ((5.0, 30.0), (6.0, 28.0)):
            name = f"parallel-{side}-r{radius:g}"
            yield (
                _Plan(
                    name,
                    geometry,
                    f"conventional parallel parking to the {side}, "
                    f"reversing on {radius:g} m arcs of {yaw:g}°",
                )
                .move(9.0, speed=CRUISE)
                .arc(s * radius, -s * yaw, backwards=True)
                .arc(-s * radius, s * yaw, backwards=True)
                .move(0.8)
            )
    yield (
        _Plan(
            "parallel-right-long",
            geometry,
            "conventional parallel parking to the right after a longer approach",
        )
        .move(14.0, speed=CRUISE)
        .arc(-5.0, 30.0, backwards=True)
        .arc(5.0, -30.0, backwards=True)
        .move(0.8)
    )


def _crab(geometry):
    """Drive alongside the space, then crab sideways into it."""
    for side, s in _sides():
        for lateral in (2.0, 2.6):
            yield (
                _Plan(
                    f"crab-{side}-{lateral:g}m",
                    geometry,
                    f"sideways parallel parking {lateral:g} m to the {side}",
                )
                .move(10.0, speed=CRUISE)
                .move(lateral, beta_deg=s * 90.0)
            )
    yield (
        _Plan(
            "crab-right-reversed",
            geometry,
            "backs up alongside the space, then crabs 2.3 m to the right",
        )
        .move(10.0, speed=CRUISE)
        .move(-4.0)
        .move(2.3, beta_deg=-90.0)
    )


def _diagonal(geometry):
    """Crab diagonally from the lane into the space."""
    for side, s in _sides():
        for angle in (45.0, 60.0):
            distance = 2.3 / math.sin(math.radians(angle))
            yield (
                _Plan(
                    f"diagonal-{side}-{angle:g}",
                    geometry,
                    f"diagonal crab parking at {angle:g}° to the {side}",
                )
                .move(10.0, speed=CRUISE)
                .move(distance, beta_deg=s * angle)
            )


def _perpendicular(geometry):
    """Stop level with the space, rotate 90° on the spot, drive in."""
    for side, s in _sides():
        for forwards in (True, False):
            direction = "forwards" if forwards else "backwards"
            yield (
                _Plan(
                    f"perpendicular-{side}-{direction}",
                    geometry,
                    f"perpendicular parking to the {side}, rotating on the spot and "
                    f"driving in {direction}",
                )
                .move(10.0, speed=CRUISE)
                .rotate(s * 90.0 if forwards else -s * 90.0)
                .move(5.0 if forwards else -5.0)
            )


def _opposite(geometry):
    """Cross the street diagonally to a space on the other side."""
    for side, s in _sides():
        for width in (5.0, 6.5):
            yield (
                _Plan(
                    f"opposite-{side}-{width:g}m",
                    geometry,
                    f"parking across a {width:g} m street on the {side}",
                )
                .move(6.0, speed=CRUISE)
                .move(width / math.sin(math.radians(65)), beta_deg=s * 65.0)
                .move(1.5, beta_deg=s * 90.0)
            )


def _leaving(geometry):
    """Start parked, crab out of the space, drive off."""
    for side, s in _sides():
        for away in (8.0, 12.0):
            yield (
                _Plan(
                    f"leave-{side}-{away:g}m",
                    geometry,
                    f"leaving a space to the {side} sideways, then {away:g} m ahead",
                )
                .move(2.3, beta_deg=s * 90.0)
                .move(away, speed=CRUISE)
            )


def _narrow_turn(geometry):
    """Turn back in a narrow street by rotating on the spot."""
    for turn in (180.0, -180.0):
        for back in (8.0, 12.0):
            way = "left" if turn > 0 else "right"
            yield (
                _Plan(
                    f"narrow-turn-{way}-{back:g}m",
                    geometry,
                    f"turning {way} on the spot in a narrow street, back {back:g} m",
                )
                .move(8.0, speed=CRUISE)
                .rotate(turn)
                .move(back, speed=CRUISE)
            )


def _garage(geometry):
    """Into an angled space or garage, crabbing and yawing at once (ICR in area 4)."""
    for side, s in _sides():
        for yaw in (45.0, 60.0):
            # crab at 40° while yawing about an ICR 3 m to the side (|y_ICR| = 3 cos 40° > r_y)
            yield (
                _Plan(
                    f"garage-{side}-{yaw:g}",
                    geometry,
                    f"angled parking to the {side}: crab and yaw by {yaw:g}° together, "
                    "then straight in",
                )
                .move(8.0, speed=CRUISE)
                .arc(s * 3.0, s * yaw, beta_deg=s * 40.0)
                .move(4.0)
            )
    yield (
        _Plan(
            "garage-right-90",
            geometry,
            "into a garage on the right: crab, rotate on the spot, reverse in",
        )
        .move(8.0, speed=CRUISE)
        .move(2.0, beta_deg=-90.0)
        .rotate(90.0)
        .move(-5.0)
    )


SCENARIOS = {
    "conventional parallel parking": _conventional,
    "sideways (crab) parallel parking": _crab,
    "diagonal crab parking": _diagonal,
    "perpendicular parking with rotation on the spot": _perpendicular,
    "parking on the opposite side of the street": _opposite,
    "leaving a space sideways": _leaving,
    "turn in a narrow street by rotation on the spot": _narrow_turn,
    "angled/garage parking mixing crab and yaw": _garage,
}


def dsa_maneuvers(geometry: Geometry) -> list[DSAManeuver]:
    """All DSA maneuvers for this vehicle (stop lengths depend on its geometry)."""
    return [
        DSAManeuver(scenario, plan.build())
        for scenario, make in SCENARIOS.items()
        for plan in make(geometry)
    ]
