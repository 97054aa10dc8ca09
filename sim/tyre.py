"""The tyre: a linear slip-stiffness model with relaxation and a friction limit, applied at every
physics step in place of MuJoCo's contact friction.

MuJoCo's soft friction constraint lets the contact point creep in proportion to the force, with
the contact's time constant (``solref``): with it the wheels trail the chassis (measured:
models/README.md). The tyre contact in MuJoCo is therefore frictionless (``condim = 1``, the
normal force only) and the horizontal tyre force comes from here, per wheel, in the wheel
(steering module) frame x along the wheel plane, y to the left:

- slip velocity of the tread at the contact point s = (v_x − φ̇ r, v_y), with v the velocity of
  the ground point below the steering axis (the contact velocimeter) and φ̇ r the wheel's
  surface speed;
- a tread deflection u (m) per direction with first-order relaxation (the stretched-string
  model of Pacejka, *Tire and Vehicle Dynamics*, ch. 7): du/dt = −s − |v_x| / σ · u;
- force F = K u + D du/dt with K = C / σ, so that in steady state F_x = C_κ κ with the slip
  ratio κ = (φ̇ r − v_x) / |v_x| and F_y = −C_α tan α with the slip angle α = atan(v_y / |v_x|);
- stiffnesses proportional to the wheel load F_z (MuJoCo's normal force, a touch sensor one
  step old): C_α = c_α F_z, C_κ = c_κ F_z;
- the friction limit |F| ≤ μ F_z: beyond it the force is scaled onto the circle and the
  deflection to what that force holds (the tread slides).

At standstill the model is a spring (K) with a damper (D, from a damping ratio on the corner
mass F_z / g): it holds the vehicle without creep and without a singular slip ratio. The
deflection is stored in world axes, so a wheel re-steering on the spot (its contact point is on
the steering axis) keeps the ground's grip where it was.

A world's physical effects (``sim.vehicle.VehicleEffects``; all 0 in the ideal world, which
then computes exactly the model above):

- the effective rolling radius follows the wheel load: r = r₀ − η (F_z − F_z,static) / c_z
  (the rolling radius is the one the filter's nominal radius was calibrated to at the static
  load; η, the share of the vertical deflection it follows, is 1/3: Rill, *Road Vehicle
  Dynamics*, r_D ≈ 2/3 r₀ + 1/3 r_S);
- the aligning torque M_z = −t_p sgn(v_x) F_y of the lateral force acting a pneumatic trail
  t_p behind the contact point turns the road wheel against the steering linkage: a spring of
  the linkage's stiffness beyond a dead band of the backlash (the linkage's hinge, with its
  damping, is in the model: ``sim.vehicle``), so the road wheel's angle differs from the
  steering sensor's by what the force deflects (compliance steer).

Left out (parking speeds on a flat floor): bore torque, rolling resistance,
camber, load-dependent friction and the nonlinear range below the limit (the brush model's
rounding); the linear range is where a parking manoeuvre's slips lie (models/README.md).
"""

import functools
import math
from dataclasses import asdict, dataclass

import mujoco
import numba
import numpy as np

from odobench.errors import OdobenchError

GRAVITY = 9.81  # m/s², turns a wheel load into the corner mass of the standstill damping
SLIP_SPEED_FLOOR = 0.01  # m/s, below this wheel speed the recorded slip ratio's denominator is held
AT_REST_M_S = 1e-3  # m/s, below this contact speed the slip angle is undefined (NaN)


@dataclass(frozen=True)
class TyreParams:
    """The tyre's parameters (``<custom>`` numerics ``tyre_*`` of models/vehicle.xml).

    cornering_stiffness: C_α / F_z (1/rad); slip_stiffness: C_κ / F_z (–); friction: μ (–);
    relaxation_lateral, relaxation_longitudinal: σ_α, σ_κ (m); damping_ratio: ζ (–) of the
    standstill spring against the corner mass.
    """

    cornering_stiffness: float = 10.0
    slip_stiffness: float = 15.0
    friction: float = 0.9
    relaxation_lateral: float = 0.3
    relaxation_longitudinal: float = 0.1
    damping_ratio: float = 0.3

    def __post_init__(self):
        limits = {
            "cornering_stiffness": (1.0, 100.0),
            "slip_stiffness": (1.0, 100.0),
            "friction": (0.05, 3.0),
            "relaxation_lateral": (0.01, 3.0),
            "relaxation_longitudinal": (0.01, 3.0),
            "damping_ratio": (0.0, 2.0),
        }
        for name, (lo, hi) in limits.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise OdobenchError(f"tyre: {name} must be a number, got {value!r}")
            if not (math.isfinite(value) and lo <= value <= hi):
                raise OdobenchError(f"tyre: {name} must lie in [{lo}, {hi}], got {value}")

    @classmethod
    def from_model(cls, model) -> "TyreParams":
        """The ``tyre_*`` custom numerics of a compiled MjModel (defaults where absent)."""
        values = {}
        for name in asdict(cls()):
            i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, f"tyre_{name}")
            if i >= 0:
                adr, size = model.numeric_adr[i], model.numeric_size[i]
                if size != 1:
                    raise OdobenchError(f"vehicle model: numeric 'tyre_{name}' must hold 1 value")
                values[name] = float(model.numeric_data[adr])
        return cls(**values)

    def array(self) -> np.ndarray:
        """(6,) in field order, for the compiled step."""
        return np.array(list(asdict(self).values()), dtype=np.float64)


@functools.cache
def compiled_tyre_forces():
    """``tyre_forces`` compiled, created at its first use rather than at import: numba fixes
    its code generator's settings when its first compiled function is created, and those are
    the filter kernel's to choose (``estimator.compile_settings``). Kept on disk where numba
    has a cache directory (the kernel's settings give it one), else compiled per process."""
    return numba.njit(cache=bool(numba.config.CACHE_DIR))(tyre_forces)


def tyre_forces(
    params,
    effects,
    radius,
    dt,
    qpos,
    qvel,
    sensordata,
    site_xpos,
    site_xmat,
    xipos,
    xfrc_applied,
    qfrc_applied,
    drive_dof,
    contact_vel_adr,
    load_adr,
    contact_site,
    wheel_body,
    compliance_qpos,
    compliance_dof,
    static_load,
    deflection,
    slip,
):
    """Tyre forces of the current state into ``xfrc_applied`` (of the wheel bodies), and the
    steering linkages' spring into ``qfrc_applied``; run compiled (``compiled_tyre_forces``).

    params: (6,) TyreParams.array(); effects: (4,) VehicleEffects.array(); radius: m; dt: the
    physics step (s); qpos, qvel, sensordata, site_xpos, site_xmat, xipos, xfrc_applied,
    qfrc_applied: MjData's arrays (after mj_step1); drive_dof, contact_vel_adr, load_adr,
    contact_site, wheel_body, compliance_qpos, compliance_dof (−1: no linkage): (W,) indices
    per wheel; static_load: (W,) N, the loads the rolling radius is nominal at; deflection:
    (W, 2) m, the tread deflection in world axes (state, updated in place); slip: (W, 2) out,
    the slip angle α (rad, NaN at rest) and slip ratio κ (–) of the current state.
    """
    c_alpha, c_kappa, mu, sigma_y, sigma_x, zeta = params
    radius_per_load, trail, stiffness, half_play = effects
    for w in range(contact_site.shape[0]):
        s = contact_site[w]
        ex0, ex1, ex2 = site_xmat[s, 0], site_xmat[s, 3], site_xmat[s, 6]
        ey0, ey1, ey2 = site_xmat[s, 1], site_xmat[s, 4], site_xmat[s, 7]
        norm = math.hypot(ex0, ex1)
        hx0, hx1 = ex0 / norm, ex1 / norm  # the wheel's heading on the floor
        vx = sensordata[contact_vel_adr[w]]
        vy = sensordata[contact_vel_adr[w] + 1]
        fz = max(sensordata[load_adr[w]], 0.0)
        rolling = qvel[drive_dof[w]] * (radius - radius_per_load * (fz - static_load[w]))
        sx, sy = vx - rolling, vy

        ux = deflection[w, 0] * hx0 + deflection[w, 1] * hx1
        uy = -deflection[w, 0] * hx1 + deflection[w, 1] * hx0
        ux_new = (ux - dt * sx) / (1.0 + dt * abs(vx) / sigma_x)
        uy_new = (uy - dt * sy) / (1.0 + dt * abs(vx) / sigma_y)
        kx = c_kappa * fz / sigma_x
        ky = c_alpha * fz / sigma_y
        mass = fz / GRAVITY
        fx = kx * ux_new + 2.0 * zeta * math.sqrt(kx * mass) * (ux_new - ux) / dt
        fy = ky * uy_new + 2.0 * zeta * math.sqrt(ky * mass) * (uy_new - uy) / dt
        f = math.hypot(fx, fy)
        limit = mu * fz
        if fz <= 0.0:
            fx, fy, ux_new, uy_new = 0.0, 0.0, 0.0, 0.0
        elif f > limit:
            fx *= limit / f
            fy *= limit / f
            ux_new, uy_new = fx / kx, fy / ky  # the tread slides: it keeps what the limit holds
        deflection[w, 0] = ux_new * hx0 - uy_new * hx1
        deflection[w, 1] = ux_new * hx1 + uy_new * hx0

        f0, f1, f2 = fx * ex0 + fy * ey0, fx * ex1 + fy * ey1, fx * ex2 + fy * ey2
        b = wheel_body[w]
        a0 = site_xpos[s, 0] - xipos[b, 0]
        a1 = site_xpos[s, 1] - xipos[b, 1]
        a2 = site_xpos[s, 2] - xipos[b, 2]
        xfrc_applied[b, 0] = f0
        xfrc_applied[b, 1] = f1
        xfrc_applied[b, 2] = f2
        xfrc_applied[b, 3] = a1 * f2 - a2 * f1
        xfrc_applied[b, 4] = a2 * f0 - a0 * f2
        # the aligning torque about the floor's normal: the lateral force acts t_p behind
        # the contact point (behind: against the rolling direction)
        rolling_sign = vx / max(abs(vx), SLIP_SPEED_FLOOR)
        xfrc_applied[b, 5] = a0 * f1 - a1 * f0 - trail * rolling_sign * fy
        if compliance_dof[w] >= 0:  # the linkage: a spring beyond the backlash's dead band
            q = qpos[compliance_qpos[w]]
            beyond = max(abs(q) - half_play, 0.0)
            qfrc_applied[compliance_dof[w]] = -stiffness * (beyond if q > 0 else -beyond)

        slip[w, 0] = math.atan2(vy, abs(vx)) if math.hypot(vx, vy) > AT_REST_M_S else math.nan
        slip[w, 1] = (rolling - vx) / max(abs(vx), SLIP_SPEED_FLOOR)
