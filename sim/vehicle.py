"""The MuJoCo vehicle model and the geometry read from it (one source of truth).

Every name lookup into the MJCF happens here; the rest of the code works with the copies
this module hands out.
"""

import hashlib
import json
import xml.etree.ElementTree as ET
from dataclasses import dataclass, replace
from functools import cached_property
from importlib.resources import files
from pathlib import Path

import mujoco
import numpy as np

from odobench.conventions import WHEELS
from odobench.errors import OdobenchError
from odobench.sim.tyre import TyreParams
from odobench.sim.world import World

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
        """Front to rear contact points, left side (m)."""
        return float(self.r_xy[0, 0] - self.r_xy[2, 0])

    @property
    def track(self) -> float:
        """Left to right contact points, front axle (m)."""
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


# The compliant steering linkage (a world with a steering stiffness): a hinge between each
# steering module and its road wheel, so that the steering sensor (on the module's joint) and
# the road wheel's angle differ by what the linkage gives under the tyre's aligning torque.
# Its spring (with the backlash's dead band) is applied in sim/tyre.py; the joint's damping
# (implicit in MuJoCo's integrator) and armature keep the stiff hinge stable at the 5 ms step.
COMPLIANCE_DAMPING_RATIO = 0.7  # of the hinge against the road wheel's yaw inertia
COMPLIANCE_ARMATURE = 0.05  # kg m²


def _compliant_vehicle_xml(vehicle_xml: str, stiffness: float) -> str:
    """vehicle.xml with a road-wheel hinge ``W_compliance`` under each module: the wheel body
    and the contact site move into a body ``W_road`` hinged to the module about its steering
    axis."""
    root = ET.fromstring(vehicle_xml)
    # the road wheel's yaw inertia, a disc of the tyre's mass, radius and width (the MJCF's
    # tyre classes), sets the damping of the chosen ratio
    mass = float(root.find(".//default[@class='tyre']/geom").get("mass"))
    radius, half_width = map(
        float, root.find(".//default[@class='tyre_visual']/geom").get("size").split()
    )
    inertia = mass * (3 * radius**2 + (2 * half_width) ** 2) / 12 + COMPLIANCE_ARMATURE
    for prefix in _PREFIX.values():
        module = root.find(f".//body[@name='{prefix}_module']")
        wheel = module.find(f"body[@name='{prefix}_wheel']")
        site = module.find(f"site[@name='{prefix}_contact']")
        road = ET.Element("body", name=f"{prefix}_road")
        # the hinge's body needs a mass: 1 kg of the knuckle's 12, at the same place, so the
        # vehicle's mass and COG stay as they are
        ET.SubElement(road, "inertial", pos="0 0 0", mass="1", diaginertia="0.004 0.004 0.004")
        module.find(f"geom[@name='{prefix}_knuckle']").set("mass", "11")
        damping = 2 * COMPLIANCE_DAMPING_RATIO * (stiffness * inertia) ** 0.5
        ET.SubElement(
            road, "joint", name=f"{prefix}_compliance", type="hinge", axis="0 0 1",
            limited="false", damping=f"{damping:.6g}", armature=f"{COMPLIANCE_ARMATURE:g}",
            frictionloss="0",
        )  # fmt: skip
        for child in (site, wheel):
            module.remove(child)
            road.append(child)
        module.append(road)
    return ET.tostring(root, encoding="unicode")


@dataclass(frozen=True)
class VehicleEffects:
    """A world's physical effects as the tyre step reads them (``sim.tyre``): radius_per_load
    (m/N), how much the effective rolling radius shrinks per newton of wheel load above the
    static one (the deflection share over the vertical stiffness; 0: rigid); trail (m), the
    pneumatic trail of the aligning torque; stiffness (N m/rad) and half_play (rad) of the
    steering linkage (0: rigid, no play)."""

    radius_per_load: float = 0.0
    trail: float = 0.0
    stiffness: float = 0.0
    half_play: float = 0.0

    @classmethod
    def of(cls, world: World | None) -> "VehicleEffects":
        if world is None:
            return cls()
        per_load = (
            world.deflection_share / world.vertical_stiffness if world.vertical_stiffness else 0.0
        )
        return cls(
            radius_per_load=per_load,
            trail=world.pneumatic_trail if world.has_compliance else 0.0,
            stiffness=world.steering_stiffness,
            half_play=world.backlash / 2,
        )

    def array(self) -> np.ndarray:
        """(4,) in field order, for the compiled step."""
        return np.array([self.radius_per_load, self.trail, self.stiffness, self.half_play])


class Vehicle:
    """A compiled vehicle scene with named accessors into MuJoCo's flat arrays."""

    def __init__(
        self,
        scene: str | Path = DEFAULT_SCENE,
        *,
        tyre: TyreParams | None = None,
        world: World | None = None,
    ):
        """scene: the MJCF scene; tyre: overrides the model's ``tyre_*`` numerics; world: its
        physical effects (``World.physics``: the compliant steering linkage, the load-dependent
        rolling radius, the floor's μ) built into the model (None: none)."""
        scene = Path(scene)
        if not scene.is_file():
            raise OdobenchError(f"vehicle scene: no such file '{scene}'")
        self.scene = scene
        effects = world is not None and any(
            v is not None and v != 0 for v in world.physics.values()
        )
        self.world_physics = world.physics if effects else None
        self._xml_extra = b""
        if world is not None and world.has_compliance:
            vehicle_xml = (scene.parent / "vehicle.xml").read_text()
            compliant = _compliant_vehicle_xml(vehicle_xml, world.steering_stiffness)
            self._xml_extra = compliant.encode()
            self.model = mujoco.MjModel.from_xml_string(
                scene.read_text(), {"vehicle.xml": compliant.encode()}
            )
        else:
            self.model = mujoco.MjModel.from_xml_path(str(scene))
        m = self.model
        self.tyre = tyre if tyre is not None else TyreParams.from_model(m)
        if world is not None and world.friction is not None:
            self.tyre = replace(self.tyre, friction=world.friction)
        self.effects = VehicleEffects.of(world)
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
        if world is not None and world.has_compliance:
            joints = [
                self._id(mujoco.mjtObj.mjOBJ_JOINT, f"{_PREFIX[w]}_compliance") for w in WHEELS
            ]
            self.compliance_qpos = m.jnt_qposadr[joints].copy()
            self.compliance_dof = m.jnt_dofadr[joints].copy()
        else:  # no linkage: the tyre step applies no spring
            self.compliance_qpos = np.full(4, -1)
            self.compliance_dof = np.full(4, -1)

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
        if self.world_physics is not None:
            h.update(self._xml_extra)
            h.update(json.dumps(self.world_physics, sort_keys=True).encode())
        return h.hexdigest()[:16]
