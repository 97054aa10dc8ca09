"""The MJCF model: loads, is named as documented, and runs clean under varied commands."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from odobench.conventions import WHEELS
from odobench.sim.drive import Physics
from odobench.sim.vehicle import MODELS_DIR, Vehicle

SCENES = sorted(MODELS_DIR.glob("scene*.xml"))


def test_there_is_a_scene():
    assert Path(MODELS_DIR / "scene.xml") in SCENES


@pytest.mark.parametrize("scene", SCENES, ids=lambda p: p.name)
def test_scene_runs_without_warnings_under_varied_commands(scene):
    """Menagerie-style model test: random steering and drive commands (step changes, so the
    tyres slide and re-grip), with the tyre forces, no data.warning."""
    physics = Physics(Vehicle(scene))
    m, d = physics.model, physics.data
    rng = np.random.default_rng(0)
    lo, hi = m.actuator_ctrlrange.T
    for _ in range(20):
        target = rng.uniform(lo, hi)
        target[4:] *= 0.3  # wheel rates up to ~1.4 m/s keep the vehicle on a parking-sized floor
        physics.run(np.tile(target, (100, 1)))
    assert not d.warning.number.any(), d.warning.number
    assert np.abs(d.qpos[:2]).max() > 0.5, "the tyres move the vehicle"
    assert np.all(np.isfinite(d.qpos))
    assert 0.5 < d.qpos[2] < 0.6, "the chassis stays on its tyres at its COG height"


def test_every_corner_element_is_named():
    m = Vehicle().model
    for corner in ("FL", "FR", "RL", "RR"):
        for kind, name in [
            (mujoco.mjtObj.mjOBJ_JOINT, "steer"),
            (mujoco.mjtObj.mjOBJ_JOINT, "drive"),
            (mujoco.mjtObj.mjOBJ_ACTUATOR, "steer"),
            (mujoco.mjtObj.mjOBJ_ACTUATOR, "drive"),
            (mujoco.mjtObj.mjOBJ_BODY, "module"),
            (mujoco.mjtObj.mjOBJ_BODY, "wheel"),
            (mujoco.mjtObj.mjOBJ_GEOM, "tyre"),
        ]:
            assert mujoco.mj_name2id(m, kind, f"{corner}_{name}") >= 0, f"{corner}_{name}"
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "imu") >= 0


def test_steering_range_is_plus_minus_90_degrees():
    m = Vehicle().model
    for w in ("FL", "FR", "RL", "RR"):
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{w}_steer")
        np.testing.assert_allclose(m.jnt_range[j], [-np.pi / 2, np.pi / 2])


def test_geometry_read_from_the_model():
    """Known dimensions of models/vehicle.xml (README): wheelbase 2.70 m, track 1.60 m."""
    g = Vehicle().geometry
    assert g.wheelbase == pytest.approx(2.70)
    assert g.track == pytest.approx(1.60)
    assert g.tyre_radius == pytest.approx(0.32)
    np.testing.assert_allclose(g.r_xy[:, 0], [1.25, 1.25, -1.45, -1.45])
    np.testing.assert_allclose(g.r_xy[:, 1], [0.8, -0.8, 0.8, -0.8])
    assert len(WHEELS) == 4


def test_cog_is_the_chassis_origin():
    v = Vehicle()
    d = mujoco.MjData(v.model)
    mujoco.mj_forward(v.model, d)
    np.testing.assert_allclose(
        d.subtree_com[v.chassis_body][:2], d.xpos[v.chassis_body][:2], atol=1e-9
    )
    assert v.model.body_subtreemass[v.chassis_body] == pytest.approx(1540.0)
