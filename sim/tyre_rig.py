"""A flat-track tyre test rig: the vehicle's tyre held at set slip angles and slip ratios.

One wheel module (models/rig/tyre_rig.xml) under a carriage driven along x at a set speed and
free to move vertically under its load. A slip angle is set by steering the module, a slip
ratio by the wheel's speed servo; after the relaxation has settled, the rig averages the force
the physics applies (``sim.tyre.tyre_forces``, rotated into the wheel frame) and the slip it
measures from the contact velocity and wheel speed, as a real rig would. The linear-range
stiffnesses are the slopes of force over slip within ±1° and ±0.5 %; the friction limit is the
largest force over load; the relaxation length is the distance the lateral force needs to reach
1 − 1/e of its steady value after a step in slip angle.
"""

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from odobench.sim.tyre import TyreParams, compiled_tyre_forces
from odobench.sim.vehicle import MODELS_DIR, VehicleEffects

RIG_SCENE = MODELS_DIR / "rig" / "tyre_rig.xml"
SPEED_M_S = 1.0  # carriage speed (m/s), walking pace as in parking
SETTLE_M = 3.0  # m travelled before averaging: ten lateral relaxation lengths
AVERAGE_M = 0.5  # m averaged over


@dataclass(frozen=True)
class RigCurve:
    """slip: (n,) set slip (rad or –); measured_slip: (n,) what the rig measured there;
    force: (n,) N (F_y for slip angles, F_x for slip ratios); load: (n,) F_z (N)."""

    slip: np.ndarray
    measured_slip: np.ndarray
    force: np.ndarray
    load: np.ndarray

    def stiffness_per_load(self, linear_range: float) -> float:
        """Slope of force over measured slip within |slip| ≤ linear_range, per unit load."""
        inside = np.abs(self.slip) <= linear_range
        slope = np.polyfit(self.measured_slip[inside], self.force[inside], 1)[0]
        return float(slope / self.load[inside].mean())


class TyreRig:
    """The rig, compiled once; each measurement starts from rest."""

    def __init__(self, tyre: TyreParams | None = None):
        self.model = mujoco.MjModel.from_xml_path(str(RIG_SCENE))
        self.tyre = tyre or TyreParams()
        m = self.model

        def sensor(name: str) -> int:
            return int(m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, name)])

        self.radius = float(
            m.geom_size[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "FL_tyre")][0]
        )
        self.drive_dof = np.array(
            [m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "FL_drive")]]
        )
        self.contact_vel_adr = np.array([sensor("FL_contact_vel")])
        self.load_adr = np.array([sensor("FL_load")])
        self.contact_site = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "FL_contact")])
        self.wheel_body = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "FL_wheel")])

    def run(self, steer: float, wheel_speed: float, distance: float, speed: float = SPEED_M_S):
        """Drive ``distance`` m at ``speed`` with the module at ``steer`` (rad) and the wheel's
        surface speed ``wheel_speed`` (m/s). Returns per step: x (m), force (n, 2) N in the
        wheel frame, load (n,) N, slip (n, 2) (α rad, κ)."""
        m = self.model
        d = mujoco.MjData(m)
        h = m.opt.timestep
        n = round(distance / speed / h)
        deflection, slip = np.zeros((1, 2)), np.zeros((1, 2))
        no_linkage = np.full(1, -1)
        args = (
            self.tyre.array(), VehicleEffects().array(), self.radius, h,
            d.qpos, d.qvel, d.sensordata, d.site_xpos, d.site_xmat, d.xipos, d.xfrc_applied,
            d.qfrc_applied, self.drive_dof, self.contact_vel_adr, self.load_adr,
            self.contact_site, self.wheel_body, no_linkage, no_linkage, np.zeros(1),
            deflection, slip,
        )  # fmt: skip
        d.qpos[2] = steer
        d.qvel[0] = speed
        d.qvel[3] = wheel_speed / self.radius
        d.ctrl[:] = (speed, steer, wheel_speed / self.radius)
        x, force, load, slips = (np.empty(n), np.empty((n, 2)), np.empty(n), np.empty((n, 2)))
        b = self.wheel_body[0]
        tyre_forces = compiled_tyre_forces()
        for k in range(n):
            mujoco.mj_step1(m, d)
            tyre_forces(*args)
            frame = d.site_xmat[self.contact_site[0]].reshape(3, 3)
            force[k] = (frame.T @ d.xfrc_applied[b, :3])[:2]
            x[k], load[k], slips[k] = d.qpos[0], d.sensordata[self.load_adr[0]], slip[0]
            mujoco.mj_step2(m, d)
        return x, force, load, slips

    def _steady(self, steer: float, wheel_speed: float):
        x, force, load, slip = self.run(steer, wheel_speed, SETTLE_M + AVERAGE_M)
        last = x >= x[-1] - AVERAGE_M
        return force[last].mean(0), load[last].mean(), slip[last].mean(0)

    def lateral_curve(self, slip_angles: np.ndarray) -> RigCurve:
        """F_y against slip angle α (rad): the module steered by −α against the travel, the
        wheel rolling freely at the carriage speed along its plane."""
        rows = [self._steady(-a, SPEED_M_S * math.cos(a)) for a in slip_angles]
        return RigCurve(
            np.asarray(slip_angles, float),
            np.array([r[2][0] for r in rows]),
            np.array([r[0][1] for r in rows]),
            np.array([r[1] for r in rows]),
        )

    def longitudinal_curve(self, slip_ratios: np.ndarray) -> RigCurve:
        """F_x against slip ratio κ (–): straight ahead, the wheel at (1 + κ) × the speed."""
        rows = [self._steady(0.0, SPEED_M_S * (1 + k)) for k in slip_ratios]
        return RigCurve(
            np.asarray(slip_ratios, float),
            np.array([r[2][1] for r in rows]),
            np.array([r[0][0] for r in rows]),
            np.array([r[1] for r in rows]),
        )

    def relaxation_length(self, slip_angle: float = math.radians(1.0)) -> float:
        """Distance (m) the lateral force needs to reach 1 − 1/e of its steady value after a
        step in slip angle from rolling straight."""
        x, force, _, _ = self.run(-slip_angle, SPEED_M_S * math.cos(slip_angle), SETTLE_M)
        fy = force[:, 1]
        reached = np.flatnonzero(np.abs(fy) >= (1 - math.exp(-1)) * abs(fy[-1]))
        return float(x[reached[0]] - x[0])


def measure(tyre: TyreParams | None = None) -> dict:
    """The rig's summary: measured C_α/F_z (1/rad), C_κ/F_z, friction limit, relaxation length
    (m) and wheel load (N), beside the parameters they should reproduce, and the curves."""
    rig = TyreRig(tyre)
    alpha = np.radians(np.concatenate([-np.geomspace(20, 0.25, 9), [0], np.geomspace(0.25, 20, 9)]))
    kappa = np.concatenate([-np.geomspace(0.3, 0.001, 9), [0], np.geomspace(0.001, 0.3, 9)])
    lateral, longitudinal = rig.lateral_curve(alpha), rig.longitudinal_curve(kappa)
    limit = max(
        np.abs(lateral.force / lateral.load).max(),
        np.abs(longitudinal.force / longitudinal.load).max(),
    )
    return {
        "params": {
            "cornering_stiffness_per_load": rig.tyre.cornering_stiffness,
            "slip_stiffness_per_load": rig.tyre.slip_stiffness,
            "friction": rig.tyre.friction,
            "relaxation_lateral_m": rig.tyre.relaxation_lateral,
        },
        "measured": {
            "cornering_stiffness_per_load": -lateral.stiffness_per_load(math.radians(1.0)),
            "slip_stiffness_per_load": longitudinal.stiffness_per_load(0.005),
            "friction_limit": float(limit),
            "relaxation_lateral_m": rig.relaxation_length(),
            "wheel_load_n": float(lateral.load.mean()),
        },
        "curves": {"lateral": lateral, "longitudinal": longitudinal},
    }
