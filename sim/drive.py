"""Run a maneuver in MuJoCo under the feed-forward controller and record it as a Drive.

The servo commands for every physics step are computed up front (the controller needs no
state feedback). Each physics step is ``mj_step1`` (positions, velocities, sensors), the
compiled tyre model (``sim.tyre``, forces from that state), ``mj_step2`` (actuation,
constraints, integration); a Drive row is the state and the sensor readings of one instant,
taken after ``mj_step1``.
"""

import json
import math
import time
from dataclasses import dataclass
from functools import lru_cache

import mujoco
import numpy as np

from odobench.conventions import SAMPLE_TIME
from odobench.errors import OdobenchError
from odobench.sim.controller import servo_commands
from odobench.sim.kinematics import fold_direction, hold_where_undefined, twist_from_velocity
from odobench.sim.maneuver import Maneuver
from odobench.sim.record import Drive, DriveMeta
from odobench.sim.tyre import compiled_tyre_forces
from odobench.sim.vehicle import Vehicle
from odobench.sim.world import World
from odobench.versions import versions

SETTLE_TIME = 0.5  # s the vehicle rests on its tyres before t = 0
AT_REST_M_S = 1e-3  # below this speed a direction (β, ε) is undefined and held


@lru_cache(maxsize=1)
def default_vehicle() -> Vehicle:
    """The vehicle as its MJCF describes it: the plant of the ideal and the paper's worlds."""
    return Vehicle()


def physical_effects(world: World | None) -> dict | None:
    """``world.physics`` where the world has a physical effect, else None (the MJCF's plant)."""
    if world is None or not any(v is not None and v != 0 for v in world.physics.values()):
        return None
    return world.physics


_VEHICLES: dict[str, Vehicle] = {}


def vehicle_for(world: World | None) -> Vehicle:
    """The vehicle with ``world``'s physical effects (the MJCF's own where it has none); one
    per set of effects, built once."""
    effects = physical_effects(world)
    if effects is None:
        return default_vehicle()
    key = json.dumps(effects, sort_keys=True)
    if key not in _VEHICLES:
        _VEHICLES[key] = Vehicle(world=world)
    return _VEHICLES[key]


@dataclass(frozen=True)
class SimulationResult:
    """A Drive and how long the physics took (wall s) to produce it."""

    drive: Drive
    wall_time: float

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall second."""
        return self.drive.duration / self.wall_time


@dataclass
class _Samples:
    """Recorded instants: qpos (n, nq), qvel (n, nv), sensordata (n, nsensordata) and the
    tyres' slip (n, 4, 2): angle α (rad, NaN at rest) and ratio κ."""

    qpos: np.ndarray
    qvel: np.ndarray
    sensordata: np.ndarray
    slip: np.ndarray


class Physics:
    """One vehicle in MuJoCo with its tyres: the state, and the loop that steps it."""

    def __init__(self, vehicle: Vehicle):
        self.vehicle = vehicle
        self.model = vehicle.model
        self.data = mujoco.MjData(self.model)
        self.deflection = np.zeros((4, 2))  # tread deflections (m, world axes): tyre state
        self.slip = np.zeros((4, 2))
        self.static_load = np.zeros(4)  # N, the settled wheel loads (the radius is nominal at)

    def run(self, ctrl: np.ndarray, record_every: int = 0) -> _Samples | None:
        """Step once per row of ctrl (nstep, nu); record before every ``record_every``-th step
        (none for 0). The per-step work outside MuJoCo is one compiled call."""
        m, d, v = self.model, self.data, self.vehicle
        n = (len(ctrl) - 1) // record_every + 1 if record_every else 0
        out = _Samples(
            np.empty((n, m.nq)), np.empty((n, m.nv)), np.empty((n, m.nsensordata)),
            np.empty((n, 4, 2)),
        )  # fmt: skip
        args = (
            v.tyre.array(), v.effects.array(), v.geometry.tyre_radius, m.opt.timestep,
            d.qpos, d.qvel, d.sensordata, d.site_xpos, d.site_xmat, d.xipos, d.xfrc_applied,
            d.qfrc_applied, v.drive_dof, v.contact_vel_adr, v.load_adr, v.contact_site,
            v.wheel_body, v.compliance_qpos, v.compliance_dof, self.static_load,
            self.deflection, self.slip,
        )  # fmt: skip
        step1, step2, ctrl_now = mujoco.mj_step1, mujoco.mj_step2, d.ctrl
        tyre_forces = compiled_tyre_forces()
        for k in range(len(ctrl)):
            step1(m, d)
            tyre_forces(*args)
            if record_every and k % record_every == 0:
                j = k // record_every
                out.qpos[j], out.qvel[j] = d.qpos, d.qvel
                out.sensordata[j], out.slip[j] = d.sensordata, self.slip
            ctrl_now[:] = ctrl[k]
            step2(m, d)
        return out if record_every else None

    def settle(self, steer: np.ndarray) -> None:
        """Let the vehicle come to rest on its tyres at the origin, wheels at ``steer``."""
        m, d, v = self.model, self.data, self.vehicle
        d.qpos[v.steer_qpos] = steer
        ctrl = np.zeros((round(SETTLE_TIME / m.opt.timestep), m.nu))
        ctrl[:, v.steer_actuators] = steer
        self.run(ctrl)  # the wheels stand: their rolling radius does not matter yet
        self.static_load[:] = d.sensordata[v.load_adr]
        d.qpos[:2] = 0.0  # the floor is uniform: moving the settled vehicle changes nothing
        d.time = 0.0


def simulate(
    maneuver: Maneuver,
    *,
    vehicle: Vehicle | None = None,
    world: World | None = None,
    sample_time: float = SAMPLE_TIME,
) -> SimulationResult:
    """Drive ``maneuver`` in MuJoCo; return the Drive sampled every ``sample_time`` s.

    world: the world whose physics the vehicle has (``vehicle_for``) and which the Drive
    records for its measurements (None: the ideal world's plant, recorded as none); a given
    ``vehicle`` must have been built for it. Raises OdobenchError for targets the controller
    refuses (see sim.controller) and if MuJoCo reports a warning.
    """
    vehicle = vehicle or vehicle_for(world)
    if world is not None and vehicle.world_physics != physical_effects(world):
        raise OdobenchError(f"simulate: the vehicle was not built for world '{world.name}'")
    m, geometry = vehicle.model, vehicle.geometry
    h = vehicle.timestep
    substeps = round(sample_time / h)
    if not math.isfinite(sample_time) or substeps < 1 or abs(substeps * h - sample_time) > 1e-12:
        raise OdobenchError(
            f"sample_time must be a positive multiple of the physics step {h} s, got {sample_time}"
        )
    n_samples = math.ceil(maneuver.duration / sample_time - 1e-9) + 1
    nstep = (n_samples - 1) * substeps + 1  # the last step's mj_step1 gives the last sample

    wall = time.perf_counter()
    cmd = servo_commands(maneuver, geometry, np.arange(nstep) * h)
    ctrl = np.zeros((nstep, m.nu))
    ctrl[:, vehicle.steer_actuators] = cmd.steer
    ctrl[:, vehicle.drive_actuators] = cmd.wheel_rate
    physics = Physics(vehicle)
    physics.settle(cmd.steer[0])
    samples = physics.run(ctrl, record_every=substeps)
    if physics.data.warning.number.any():
        raise OdobenchError(
            f"maneuver '{maneuver.name}': MuJoCo warnings {physics.data.warning.number.tolist()}"
        )
    drive = _record(vehicle, maneuver, samples, sample_time, world)
    return SimulationResult(drive=drive, wall_time=time.perf_counter() - wall)


def _record(
    vehicle: Vehicle, maneuver: Maneuver, samples: _Samples, sample_time: float, world: World | None
) -> Drive:
    """Truth and ideal signals from sampled states and their sensor readings."""
    qpos, qvel, sensors = samples.qpos, samples.qvel, samples.sensordata
    qw, qx, qy, qz = qpos[:, 3:7].T
    yaw = np.unwrap(np.arctan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy**2 + qz**2)))
    # Free-joint linear velocity is in the world frame, angular velocity in the body frame.
    c, s = np.cos(yaw), np.sin(yaw)
    ux = c * qvel[:, 0] + s * qvel[:, 1]
    uy = -s * qvel[:, 0] + c * qvel[:, 1]
    wx, wy, wz = qvel[:, 3:6].T
    omega = (
        2 * (qx * qz - qw * qy) * wx + 2 * (qy * qz + qw * qx) * wy + (1 - 2 * (qx**2 + qy**2)) * wz
    )
    v, beta = twist_from_velocity(ux, uy)
    beta = hold_where_undefined(beta[:, None], (np.hypot(ux, uy) > AT_REST_M_S)[:, None])[:, 0]

    steer = qpos[:, vehicle.steer_qpos]
    contact = np.stack(
        [sensors[:, a : a + 2] for a in vehicle.contact_vel_adr], axis=1
    )  # (T, 4, 2)
    # Slip angle α relative to the wheel's rolling direction (forwards or backwards), so
    # ε = δ + α stays the direction the wheel rolls along. It is not folded again: at the
    # ±90° steering stop, folding would flip it by 180° (and the sign of eq. 2a) on the
    # sign of α alone.
    alpha = fold_direction(np.arctan2(contact[..., 1], contact[..., 0]))[0]
    # the road wheel's angle beyond the steering joint's (the linkage's compliance and play);
    # the contact velocimeter is on the road wheel, so α is relative to it
    linkage = vehicle.compliance_qpos
    deflection = qpos[:, linkage] if linkage[0] >= 0 else np.zeros_like(steer)
    eps = steer + deflection + alpha
    eps = hold_where_undefined(eps, np.hypot(contact[..., 0], contact[..., 1]) > AT_REST_M_S)

    x, y = qpos[:, 0], qpos[:, 1]
    dist = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    meta = DriveMeta(
        maneuver=maneuver.name,
        model_hash=vehicle.model_hash,
        physics_step=vehicle.timestep,
        sample_time=sample_time,
        tyre_radius=vehicle.geometry.tyre_radius,
        versions=versions(("odobench", "mujoco", "numpy")),
        maneuver_definition=maneuver.to_dict(),
        world=world.record() if world is not None else None,
    )
    return Drive(
        t=np.arange(len(qpos)) * sample_time,
        x=x.copy(),
        y=y.copy(),
        yaw=yaw,
        v=v,
        beta=beta,
        omega=omega,
        dist=dist,
        yaw_rate=sensors[:, vehicle.gyro_adr + 2].copy(),
        eps=eps,
        steer=steer.copy(),
        steer_deflection=deflection.copy(),
        wheel_angle=qpos[:, vehicle.drive_qpos].copy(),
        wheel_speed=qvel[:, vehicle.drive_dof] * vehicle.geometry.tyre_radius,
        slip_angle=np.nan_to_num(samples.slip[..., 0], nan=0.0),  # no slip angle at rest
        slip_ratio=samples.slip[..., 1].copy(),
        meta=meta,
    )
