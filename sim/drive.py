"""Run a maneuver in MuJoCo under the feed-forward controller and record it as a Drive.

The servo commands for every physics step are computed up front (the controller needs no
state feedback), so the whole run is one ``mujoco.rollout`` call: a tight C loop with no
Python work per step.
"""

import math
import time
from dataclasses import dataclass
from functools import lru_cache
from importlib import metadata

import mujoco
import mujoco.rollout
import numpy as np

from sim.controller import servo_commands
from sim.errors import OdobenchError
from sim.kinematics import fold_direction, hold_where_undefined, twist_from_velocity
from sim.maneuver import Maneuver
from sim.record import Drive, DriveMeta
from sim.vehicle import Vehicle

SAMPLE_TIME = 0.01  # s, 100 Hz signals
SETTLE_TIME = 0.5  # s the vehicle rests on its tyres before t = 0
AT_REST_M_S = 1e-3  # below this speed a direction (β, ε) is undefined and held


@lru_cache(maxsize=1)
def default_vehicle() -> Vehicle:
    return Vehicle()


@dataclass(frozen=True)
class SimulationResult:
    """A Drive and how long the physics took (wall s) to produce it."""

    drive: Drive
    wall_time: float

    @property
    def realtime_factor(self) -> float:
        return self.drive.duration / self.wall_time


@lru_cache(maxsize=1)
def _versions() -> dict:
    def version(package: str) -> str:
        try:
            return metadata.version(package)
        except metadata.PackageNotFoundError:
            return "unknown"

    return {p: version(p) for p in ("odobench", "mujoco", "numpy")}


def _rest_state(vehicle: Vehicle, steer: np.ndarray) -> np.ndarray:
    """Full physics state of the vehicle settled on its tyres at the origin, wheels at ``steer``."""
    m = vehicle.model
    d = mujoco.MjData(m)
    d.qpos[vehicle.steer_qpos] = steer
    d.ctrl[vehicle.steer_actuators] = steer
    for _ in range(round(SETTLE_TIME / m.opt.timestep)):
        mujoco.mj_step(m, d)
    d.qpos[:2] = 0.0  # the floor is uniform: moving the settled vehicle changes nothing
    d.time = 0.0
    mujoco.mj_forward(m, d)
    state = np.empty(mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_FULLPHYSICS))
    mujoco.mj_getState(m, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    return state


def simulate(
    maneuver: Maneuver, *, vehicle: Vehicle | None = None, sample_time: float = SAMPLE_TIME
) -> SimulationResult:
    """Drive ``maneuver`` in MuJoCo; return the Drive sampled every ``sample_time`` s.

    Raises OdobenchError for targets the controller refuses (see sim.controller) and if
    MuJoCo reports a warning.
    """
    vehicle = vehicle or default_vehicle()
    m, geometry = vehicle.model, vehicle.geometry
    h = vehicle.timestep
    substeps = round(sample_time / h)
    if not math.isfinite(sample_time) or substeps < 1 or abs(substeps * h - sample_time) > 1e-12:
        raise OdobenchError(
            f"sample_time must be a positive multiple of the physics step {h} s, got {sample_time}"
        )
    n_samples = math.ceil(maneuver.duration / sample_time - 1e-9) + 1
    nstep = (n_samples - 1) * substeps + 1  # one more step yields the sensors of the last sample

    wall = time.perf_counter()
    cmd = servo_commands(maneuver, geometry, np.arange(nstep) * h)
    ctrl = np.zeros((1, nstep, m.nu))
    ctrl[0][:, vehicle.steer_actuators] = cmd.steer
    ctrl[0][:, vehicle.drive_actuators] = cmd.wheel_rate
    data = mujoco.MjData(m)
    initial = _rest_state(vehicle, cmd.steer[0])
    state, sensordata = mujoco.rollout.rollout(m, data, initial[None], ctrl)
    if data.warning.number.any():
        raise OdobenchError(
            f"maneuver '{maneuver.name}': MuJoCo warnings {data.warning.number.tolist()}"
        )

    # state[i] is after step i; sensordata[i] describes the state before step i.
    rows = np.concatenate([initial[None], state[0, substeps - 1 :: substeps]])
    sensors = sensordata[0, ::substeps]
    drive = _record(vehicle, maneuver, rows, sensors, sample_time)
    return SimulationResult(drive=drive, wall_time=time.perf_counter() - wall)


def _record(
    vehicle: Vehicle, maneuver: Maneuver, rows: np.ndarray, sensors: np.ndarray, sample_time: float
) -> Drive:
    """Truth and ideal signals from sampled full-physics states and their sensor readings."""
    m = vehicle.model
    qpos = rows[:, 1 : 1 + m.nq]
    qvel = rows[:, 1 + m.nq : 1 + m.nq + m.nv]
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
    eps = steer + alpha
    eps = hold_where_undefined(eps, np.hypot(contact[..., 0], contact[..., 1]) > AT_REST_M_S)

    x, y = qpos[:, 0], qpos[:, 1]
    dist = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    meta = DriveMeta(
        maneuver=maneuver.name,
        model_hash=vehicle.model_hash,
        physics_step=vehicle.timestep,
        sample_time=sample_time,
        tyre_radius=vehicle.geometry.tyre_radius,
        versions=dict(_versions()),
        maneuver_definition=maneuver.to_dict(),
    )
    return Drive(
        t=np.arange(len(rows)) * sample_time,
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
        wheel_angle=qpos[:, vehicle.drive_qpos].copy(),
        wheel_speed=qvel[:, vehicle.drive_dof] * vehicle.geometry.tyre_radius,
        meta=meta,
    )
