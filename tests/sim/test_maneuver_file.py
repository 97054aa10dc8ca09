"""Maneuver files: a good file gives the Maneuver (and Drive) it describes; every kind of bad
input is refused with a message naming the step and the field."""

import math
from pathlib import Path

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.sim.controller import resteer_time
from odobench.sim.drive import simulate
from odobench.sim.maneuver import Hold, Stop
from odobench.sim.maneuver_file import load_maneuver_file

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "spin-reverse-crab.toml"

HOLD = """
[[steps]]
kind = "hold"
v_m_s = {v}
beta_deg = {beta}
omega_deg_s = {omega}
duration_s = {duration}
"""


def hold(v=1.0, beta=0.0, omega=0.0, duration=1.0) -> str:
    return HOLD.format(v=v, beta=beta, omega=omega, duration=duration)


def write(tmp_path, text: str) -> Path:
    path = tmp_path / "m.toml"
    path.write_text(text)
    return path


def test_the_example_gives_its_steps(vehicle):
    m = load_maneuver_file(EXAMPLE)
    assert m.name == "spin-reverse-crab"
    assert [type(s) for s in m.steps] == [Stop, Hold, Stop, Hold, Stop, Hold, Stop]
    spin, back, crab = m.steps[1], m.steps[3], m.steps[5]
    assert (spin.v, spin.beta, spin.omega, spin.duration) == (0.0, 0.0, math.radians(20), 3.45)
    assert (back.v, back.beta, back.omega) == (-1.0, 0.0, 0.0)
    assert (crab.v, crab.beta, crab.duration) == (0.8, math.pi / 2, 1.35)
    assert m.steps[4].duration == 2.5  # explicit
    # default stops: the re-steer time between the holds around them (rest at either end)
    rest = (0.0, 0.0, 0.0)
    g = vehicle.geometry
    assert m.steps[0].duration == resteer_time(rest, spin.components, g, least=0.0)
    assert m.steps[2].duration == resteer_time(spin.components, back.components, g, least=0.0)
    assert m.steps[6].duration == resteer_time(crab.components, rest, g, least=0.0)
    assert (m.accel_max, m.yaw_accel_max) == (0.5, 0.5)


def test_the_example_drives_where_it_says(vehicle):
    # 90° on the spot, 4 m backwards (now along −y), 3 m to the left (now along −x)
    d = simulate(load_maneuver_file(EXAMPLE), vehicle=vehicle).drive
    assert d.name == "spin-reverse-crab"
    assert (d.x[-1], d.y[-1]) == (pytest.approx(-3.0, abs=0.05), pytest.approx(-4.0, abs=0.05))
    assert math.degrees(d.yaw[-1]) == pytest.approx(90.0, abs=1.0)
    assert d.distance == pytest.approx(7.0, abs=0.05)
    assert np.abs(d.v).max() == pytest.approx(1.0, abs=0.03)


def test_limits_and_defaults(tmp_path):
    text = 'name = "a"\naccel_max_m_s2 = 1.0\nyaw_accel_max_rad_s2 = 2\n' + hold()
    m = load_maneuver_file(write(tmp_path, text))
    assert (m.accel_max, m.yaw_accel_max) == (1.0, 2.0)
    assert m.steps == (Hold(1.0, 0.0, 0.0, 1.0),)


NAME = 'name = "a"\n'


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("name = ", "not valid TOML"),
        (NAME + "speed = 1\n" + hold(), "unknown key 'speed'"),
        (hold(), "name must be a file name"),
        ('name = "../up"\n' + hold(), "name must be a file name"),
        (NAME + "accel_max_m_s2 = 0\n" + hold(), "accel_max_m_s2 = 0 is out of range (> 0)"),
        (NAME + 'yaw_accel_max_rad_s2 = "fast"\n' + hold(), "yaw_accel_max_rad_s2 must be a n"),
        (NAME, "non-empty array of tables [[steps]]"),
        (NAME + "steps = []", "non-empty array of tables [[steps]]"),
        (NAME + "steps = [1]", "step 1: must be a table"),
        (NAME + hold() + '[[steps]]\nkind = "wait"\n', "step 2: kind must be 'hold' or 'stop'"),
        (NAME + hold().replace("duration_s = 1.0\n", ""), "step 1 (hold): missing field 'dura"),
        (NAME + hold() + "speed = 2\n", "step 1 (hold): unknown key 'speed'"),
        (NAME + hold(beta=120), "step 1 (hold): beta_deg = 120 is out of range (°, within −90"),
        (NAME + hold(v=9), "step 1 (hold): v_m_s = 9 is out of range (m/s, within ±4.80)"),
        (NAME + hold(v="true"), "step 1 (hold): v_m_s must be a number"),
        (NAME + hold(omega='"fast"'), "step 1 (hold): omega_deg_s must be a number"),
        (NAME + hold(omega="nan"), "step 1 (hold): omega_deg_s = nan is out of range"),
        (NAME + hold(duration=-1), "step 1 (hold): duration_s = -1 is out of range (s, 0 … 3600)"),
        (NAME + hold(v=0, omega=0), "step 1 (hold): v_m_s and omega_deg_s are both 0"),
        (NAME + hold(v=4.5, omega=30), "step 1 (hold): v_m_s = 4.5 with omega_deg_s = 30 needs"),
        (
            NAME + hold(beta=90) + '[[steps]]\nkind = "stop"\nduration_s = 0.5\n' + hold(),
            "step 2 (stop): duration_s = 0.5 is out of range (s, 1.39 (the re-steer time here)",
        ),
        (NAME + '[[steps]]\nkind = "stop"\nv_m_s = 1\n', "step 1 (stop): unknown key 'v_m_s'"),
        (
            NAME + hold(beta=80) + hold(v=-1, beta=-80),
            "step 2 (hold): the wheels cannot follow the transition into it while moving",
        ),
    ],
)
def test_bad_input_names_step_and_field(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(OdobenchError) as e:
        load_maneuver_file(path)
    assert str(e.value).startswith(f"maneuver file '{path}': ")
    assert message in str(e.value)


def test_missing_file(tmp_path):
    with pytest.raises(OdobenchError, match="no such file"):
        load_maneuver_file(tmp_path / "none.toml")
