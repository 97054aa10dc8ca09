"""A maneuver described in a TOML file: a name, optional acceleration limits, Hold/Stop steps.

    name = "spin-reverse-crab"           # the Drive is NAME.npz: letters, digits, . _ -
    description = "…"                    # optional
    accel_max_m_s2 = 0.5                 # optional, COG acceleration limit (> 0)
    yaw_accel_max_rad_s2 = 0.5           # optional, yaw acceleration limit (> 0)

    [[steps]]
    kind = "hold"                        # drive at a constant target twist
    v_m_s = 0.0                          # signed COG speed (backwards < 0)
    beta_deg = 0.0                       # its direction in the vehicle frame, −90 … 90
    omega_deg_s = 20.0                   # yaw rate (CCW > 0)
    duration_s = 9.0                     # once the ramp into it ends, 0 … 3600

    [[steps]]
    kind = "stop"                        # stand still while the wheels re-steer
    duration_s = 2.0                     # optional; default: just long enough to re-steer

A stop's default duration is the re-steer time (``sim.controller.resteer_time``) from the
wheel directions of the hold before it to those of the hold after it (straight ahead before
the first and after the last move); an explicit one must be at least that long. Every error
names the file, the step (counted from 1) and the field, with the valid range; unknown keys
are refused. Checks that need the vehicle (wheel speeds within what the drive servos reach,
hold-to-hold transitions the wheels follow without a stop) are made here too, so a file that
loads also simulates.
"""

import math
import re
import tomllib
from dataclasses import fields
from pathlib import Path

import numpy as np

from odobench.conventions import WHEELS
from odobench.errors import OdobenchError
from odobench.sim.controller import resteer_time, servo_commands
from odobench.sim.drive import default_vehicle
from odobench.sim.kinematics import velocity_from_twist, wheel_commands
from odobench.sim.maneuver import Hold, Maneuver, Step, Stop
from odobench.sim.vehicle import Vehicle

MAX_DURATION_S = 3600.0  # s per step: an hour is 360 000 samples, far past any test case
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")
_TOP = {"name", "description", "accel_max_m_s2", "yaw_accel_max_rad_s2", "steps"}
_HOLD = ("kind", "v_m_s", "beta_deg", "omega_deg_s", "duration_s")
_STOP = ("kind", "duration_s")
_REST = (0.0, 0.0, 0.0)
# the acceleration limits a file may leave out are the Maneuver's defaults
_DEFAULT_LIMITS = {f.name: f.default for f in fields(Maneuver) if "accel" in f.name}


def _number(where: str, table: dict, key: str, valid: str, ok) -> float:
    """table[key] as a float if it is a number for which ok(x) holds, else a precise error."""
    if key not in table:
        raise OdobenchError(f"{where}: missing field '{key}' ({valid})")
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise OdobenchError(f"{where}: {key} must be a number ({valid}), got {value!r}")
    try:
        value = float(value)
    except OverflowError:
        raise OdobenchError(f"{where}: {key} is out of range ({valid})") from None
    if not (math.isfinite(value) and ok(value)):
        raise OdobenchError(f"{where}: {key} = {value:g} is out of range ({valid})")
    return value


def _refuse_unknown(where: str, table: dict, known) -> None:
    unknown = sorted(set(table) - set(known))
    if unknown:
        raise OdobenchError(
            f"{where}: unknown key{'s' if len(unknown) > 1 else ''} "
            f"{', '.join(map(repr, unknown))} (known: {', '.join(known)})"
        )


def _hold(where: str, table: dict, vehicle: Vehicle) -> Hold:
    g = vehicle.geometry
    top = g.top_speed
    v = _number(where, table, "v_m_s", f"m/s, within ±{top:.2f}", lambda x: abs(x) <= top)
    beta = _number(where, table, "beta_deg", "°, within −90 … 90", lambda x: abs(x) <= 90.0)
    omega = _number(where, table, "omega_deg_s", "°/s, a finite number", lambda x: True)
    duration = _number(
        where, table, "duration_s", f"s, 0 … {MAX_DURATION_S:g}", lambda x: 0 <= x <= MAX_DURATION_S
    )
    if v == 0 and omega == 0:
        raise OdobenchError(f"{where}: v_m_s and omega_deg_s are both 0; use a stop step")
    vx, vy = velocity_from_twist(v, math.radians(beta))
    _, speed, _ = wheel_commands(vx, vy, math.radians(omega), g.r_xy)
    w = int(np.abs(speed).argmax())
    if abs(speed[w]) > top:
        raise OdobenchError(
            f"{where}: v_m_s = {v:g} with omega_deg_s = {omega:g} needs {abs(speed[w]):.2f} m/s "
            f"at wheel {WHEELS[w]}; the drive servos reach {top:.2f} m/s: lower one of them"
        )
    return Hold(v, math.radians(beta), math.radians(omega), duration)


def _moves_around(steps: list, i: int) -> tuple[tuple, tuple]:
    """Twists (vx, vy, ω) of the holds before and after step i (rest where there is none)."""
    before = next((s.components for s in reversed(steps[:i]) if isinstance(s, Hold)), _REST)
    after = next((s.components for s in steps[i + 1 :] if isinstance(s, Hold)), _REST)
    return before, after


def _check_transitions(source: str, kinds: list[str], maneuver: Maneuver, vehicle: Vehicle):
    """The controller's own check on the physics grid; where it refuses, the first prefix of
    the steps it refuses names the step (stops are sized beforehand, so it is a hold)."""

    def refusal(m: Maneuver) -> OdobenchError | None:
        try:
            servo_commands(m, vehicle.geometry, np.arange(0.0, m.duration, vehicle.timestep))
        except OdobenchError as e:
            return e
        return None

    if refusal(maneuver) is None:
        return
    for i in range(1, len(maneuver.steps) + 1):
        e = refusal(
            Maneuver(maneuver.name, maneuver.steps[:i], maneuver.accel_max, maneuver.yaw_accel_max)
        )
        if e is not None:
            raise OdobenchError(
                f"maneuver file '{source}': step {i} ({kinds[i - 1]}): the wheels cannot follow "
                f"the transition into it while moving: add a stop step before it ({e})"
            )
    raise OdobenchError(f"maneuver file '{source}': {refusal(maneuver)}")  # not reached


def parse_maneuver(doc: dict, source: str, *, vehicle: Vehicle | None = None) -> Maneuver:
    """The Maneuver a parsed TOML document describes; ``source`` names it in errors."""
    vehicle = vehicle or default_vehicle()
    top = f"maneuver file '{source}'"
    _refuse_unknown(top, doc, sorted(_TOP))
    name = doc.get("name")
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise OdobenchError(
            f"{top}: name must be a file name of letters, digits, '.', '_', '-' "
            f"(not starting with '.', '_' or '-'), got {name!r}"
        )
    description = doc.get("description", "")
    if not isinstance(description, str):
        raise OdobenchError(f"{top}: description must be a string, got {description!r}")
    limits = {}
    for key, default in (
        ("accel_max_m_s2", _DEFAULT_LIMITS["accel_max"]),
        ("yaw_accel_max_rad_s2", _DEFAULT_LIMITS["yaw_accel_max"]),
    ):
        limits[key] = _number(top, doc, key, "> 0", lambda x: x > 0) if key in doc else default
    tables = doc.get("steps")
    if not isinstance(tables, list) or not tables:
        raise OdobenchError(f"{top}: needs a non-empty array of tables [[steps]], got {tables!r}")

    kinds: list[str] = []
    steps: list[Step | dict] = []
    for i, table in enumerate(tables, start=1):
        where = f"{top}: step {i}"
        if not isinstance(table, dict):
            raise OdobenchError(f"{where}: must be a table ([[steps]]), got {table!r}")
        kind = table.get("kind")
        if kind not in ("hold", "stop"):
            raise OdobenchError(f"{where}: kind must be 'hold' or 'stop', got {kind!r}")
        where = f"{where} ({kind})"
        _refuse_unknown(where, table, _HOLD if kind == "hold" else _STOP)
        kinds.append(kind)
        steps.append(_hold(where, table, vehicle) if kind == "hold" else table)

    # stops are sized once the holds around them are known
    for i, (kind, step) in enumerate(zip(kinds, steps, strict=True)):
        if kind != "stop":
            continue
        where = f"{top}: step {i + 1} (stop)"
        needed = resteer_time(*_moves_around(steps, i), vehicle.geometry, least=0.0)
        if "duration_s" in step:
            valid = f"s, {needed:.2f} (the re-steer time here) … {MAX_DURATION_S:g}"
            fits = lambda x, least=needed: least <= x <= MAX_DURATION_S  # noqa: E731
            duration = _number(where, step, "duration_s", valid, fits)
        else:
            duration = needed
        steps[i] = Stop(float(duration))

    maneuver = Maneuver(
        name,
        tuple(steps),
        accel_max=limits["accel_max_m_s2"],
        yaw_accel_max=limits["yaw_accel_max_rad_s2"],
        description=description,
    )
    _check_transitions(source, kinds, maneuver, vehicle)
    return maneuver


def load_maneuver_file(path: str | Path, *, vehicle: Vehicle | None = None) -> Maneuver:
    """The Maneuver the TOML file at ``path`` describes (see the module docstring)."""
    path = Path(path)
    if not path.is_file():
        raise OdobenchError(f"maneuver file: no such file '{path}'")
    try:
        doc = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, RecursionError) as e:
        raise OdobenchError(f"maneuver file '{path}': not valid TOML ({e})") from None
    return parse_maneuver(doc, str(path), vehicle=vehicle)
