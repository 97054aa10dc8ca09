"""The MuJoCo vehicle model and the geometry read from it (one source of truth).

Every name lookup into the MJCF happens here; the rest of the code works with the copies
this module hands out.
"""

import hashlib
from dataclasses import dataclass
from functools import cached_property
from importlib.resources import files
from pathlib import Path

import mujoco
import numpy as np

from odobench.conventions import WHEELS
from odobench.errors import OdobenchError
from odobench.sim.tyre import TyreParams

MODELS_DIR = Path(str(files("odobench.models")))  # package data: models/ in the repository
DEFAULT_SCENE = MODELS_DIR / "scene.xml"
_PREFIX = {"fl": "FL", "fr": "FR", "rl": "RL", "rr": "RR"}


@dataclass(frozen=True)
class Geometry:
    """What the odometry needs to know of the vehicle.

    r_xy: (4, 2) m, contact points (below the steering axes) relative to the COG, vehicle
    frame, wheel order fl, fr, rl, rr. tyre_radius: m. steer_limit: rad (symmetric).
    max_wheel_rate: rad/s, the drive servo's command limit.
    """

    r_xy: np.ndarray
    tyre_radius: float
    steer_limit: float
    max_wheel_rate: float

    @property
    def wheelbase(self) -> float:
        return float(self.r_xy[0, 0] - self.r_xy[2, 0])

    @property
    def track(self) -> float:
        return float(self.r_xy[0, 1] - self.r_xy[1, 1])

    @property
    def top_speed(self) -> float:
        """Highest wheel surface speed the drive servos can command (m/s)."""
        return self.max_wheel_rate * self.tyre_radius


@dataclass(frozen=True)
class Shape:
    """What a picture of the vehicle needs (m): the half sizes of the body box, the height of
    the chassis origin (the COG) above the ground at rest, the tyres' radius and half width."""

    body_half: tuple[float, float, float]
    chassis_height: float
    tyre_radius: float
    tyre_half_width: float


class Vehicle:
    """A compiled vehicle scene with named accessors into MuJoCo's flat arrays."""

    def __init__(self, scene: str | Path = DEFAULT_SCENE, *, tyre: TyreParams | None = None):
        """scene: the MJCF scene; tyre: overrides the model's ``tyre_*`` numerics."""
        scene = Path(scene)
        if not scene.is_file():
            raise OdobenchError(f"vehicle scene: no such file '{scene}'")
        self.scene = scene
        self.model = mujoco.MjModel.from_xml_path(str(scene))
        m = self.model
        self.tyre = tyre if tyre is not None else TyreParams.from_model(m)
        self._steer_joints = [
            self._id(mujoco.mjtObj.mjOBJ_JOINT, f"{_PREFIX[w]}_steer") for w in WHEELS
        ]
        self._drive_joints = [
            self._id(mujoco.mjtObj.mjOBJ_JOINT, f"{_PREFIX[w]}_drive") for w in WHEELS
        ]
        self.steer_actuators = np.array(
            [self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, f"{_PREFIX[w]}_steer") for w in WHEELS]
        )
        self.drive_actuators = np.array(
            [self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, f"{_PREFIX[w]}_drive") for w in WHEELS]
        )
        self.chassis_body = self._id(mujoco.mjtObj.mjOBJ_BODY, "chassis")
        self.steer_qpos = m.jnt_qposadr[self._steer_joints].copy()
        self.drive_qpos = m.jnt_qposadr[self._drive_joints].copy()
        self.drive_dof = m.jnt_dofadr[self._drive_joints].copy()
        self.gyro_adr = self._sensor_adr("imu_gyro")
        self.contact_vel_adr = np.array(
            [self._sensor_adr(f"{_PREFIX[w]}_contact_vel") for w in WHEELS]
        )
        self.load_adr = np.array([self._sensor_adr(f"{_PREFIX[w]}_load") for w in WHEELS])
        self.contact_site = np.array(
            [self._id(mujoco.mjtObj.mjOBJ_SITE, f"{_PREFIX[w]}_contact") for w in WHEELS]
        )
        self.wheel_body = np.array(
            [self._id(mujoco.mjtObj.mjOBJ_BODY, f"{_PREFIX[w]}_wheel") for w in WHEELS]
        )

    def _id(self, kind, name: str) -> int:
        i = mujoco.mj_name2id(self.model, kind, name)
        if i < 0:
            raise OdobenchError(
                f"vehicle model '{self.scene}': missing {kind.name[6:].lower()} '{name}'"
            )
        return i

    def _sensor_adr(self, name: str) -> int:
        return int(self.model.sensor_adr[self._id(mujoco.mjtObj.mjOBJ_SENSOR, name)])

    @property
    def timestep(self) -> float:
        """Physics step (s)."""
        return float(self.model.opt.timestep)

    @cached_property
    def geometry(self) -> Geometry:
        m = self.model
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        chassis_pos = d.xpos[self.chassis_body]
        chassis_rot = d.xmat[self.chassis_body].reshape(3, 3)
        cog = d.subtree_com[self.chassis_body]
        r = (d.site_xpos[self.contact_site] - cog) @ chassis_rot  # into the chassis frame
        if np.abs((cog - chassis_pos)[:2]).max() > 1e-6:
            raise OdobenchError(
                f"vehicle model '{self.scene}': the COG {cog[:2]} is not at the chassis origin "
                f"{chassis_pos[:2]}; adjust the chassis inertial offset"
            )
        tyre_geom = self._id(mujoco.mjtObj.mjOBJ_GEOM, "FL_tyre")
        steer_range = m.jnt_range[self._steer_joints[0]]
        drive_range = m.actuator_ctrlrange[self.drive_actuators[0]]
        return Geometry(
            r_xy=r[:, :2].copy(),
            tyre_radius=float(m.geom_size[tyre_geom, 0]),
            steer_limit=float(steer_range[1]),
            max_wheel_rate=float(drive_range[1]),
        )

    @cached_property
    def shape(self) -> Shape:
        m = self.model
        body = self._id(mujoco.mjtObj.mjOBJ_GEOM, "body")
        tyre = self._id(
            mujoco.mjtObj.mjOBJ_GEOM, "FL_tyre_visual"
        )  # a cylinder: radius, half width
        return Shape(
            body_half=tuple(float(h) for h in m.geom_size[body]),
            chassis_height=float(m.body_pos[self.chassis_body, 2]),
            tyre_radius=float(m.geom_size[tyre, 0]),
            tyre_half_width=float(m.geom_size[tyre, 1]),
        )

    @cached_property
    def model_hash(self) -> str:
        """sha256 of the model's XML files and tyre parameters, the key for anything computed
        from this model."""
        h = hashlib.sha256()
        for path in sorted(self.scene.parent.glob("*.xml")):
            h.update(path.name.encode())
            h.update(path.read_bytes())
        h.update(self.tyre.array().tobytes())
        return h.hexdigest()[:16]
