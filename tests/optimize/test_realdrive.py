"""Real drives: trilateration (eq. 7), the log format, and the example log end to end."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.estimator.noise import TABLE1
from odobench.optimize.realdrive.reallog import (
    DriveLog,
    marks_for_pose,
    measured_end_pose,
    read_log,
    read_marks,
    write_log,
    write_marks,
)
from odobench.optimize.realdrive.scoring import RealDriveResult, end_errors, filter_log
from odobench.optimize.realdrive.trilateration import distances, pose_from_marks, trilaterate
from odobench.optimize.tuning.evaluation import noise_seed
from odobench.optimize.tuning.results import FORMAT_VERSION
from odobench.sim.drive import default_vehicle
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.sensors.corrupt import corrupt

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples"


def test_trilateration_recovers_known_points():
    rng = np.random.default_rng(0)
    for _ in range(200):
        point = np.array([rng.uniform(0.1, 10), rng.uniform(-5, 10)])
        d1, d2 = distances(point, 4.0, side=1)
        np.testing.assert_allclose(trilaterate(d1, d2, 4.0, side=1), point, atol=1e-12)
        mirrored = point * [-1, 1]
        np.testing.assert_allclose(
            trilaterate(*distances(mirrored, 4.0, -1), 4.0, -1), mirrored, atol=1e-12
        )


def test_trilateration_refuses_impossible_distances_and_the_wrong_side():
    with pytest.raises(OdobenchError, match="triangle inequality"):
        trilaterate(1.0, 1.0, 4.0)
    with pytest.raises(OdobenchError, match="triangle inequality"):
        trilaterate(10.0, 1.0, 4.0)
    with pytest.raises(OdobenchError, match="not on the stated side"):
        distances((-1.0, 2.0), 4.0, side=1)
    with pytest.raises(OdobenchError, match="d1"):
        trilaterate(-1.0, 3.0, 4.0)


def test_pose_from_marks_known_answer_and_error_propagation():
    # vehicle at (3, 2) heading +y in the reference frame, marks 2 m ahead and behind
    front, rear = distances((3.0, 4.0), 6.0), distances((3.0, 0.5), 6.0)
    p = pose_from_marks(front, rear, baseline=6.0, front_m=2.0, rear_m=1.5, accuracy_m=0.002)
    assert (p.x, p.y) == (pytest.approx(3.0, abs=1e-12), pytest.approx(2.0, abs=1e-12))
    assert p.yaw == pytest.approx(math.pi / 2, abs=1e-12)
    assert 0.001 < p.sigma_position_m < 0.01 and 0 < p.sigma_yaw_rad < 0.01
    assert pose_from_marks(front, rear, baseline=6.0, front_m=2.0, rear_m=1.5).sigma_yaw_rad == 0


def test_marks_round_trip_in_world_coordinates():
    pose = (12.3, -4.5, 0.7)
    marks = marks_for_pose(
        pose, ref1=(14.0, -1.0), ref2=(17.0, 1.5), side=1, front_m=2.25, rear_m=2.25, accuracy_m=0.0
    )
    m = measured_end_pose(marks)
    assert (m["x"], m["y"], m["yaw"]) == pytest.approx(pose, abs=1e-12)
    assert end_errors(np.array(pose), m) == {
        "end_pos_error_m": pytest.approx(0, abs=1e-12),
        "end_yaw_error_deg": pytest.approx(0, abs=1e-9),
    }


def test_marks_file_round_trip(tmp_path):
    marks = marks_for_pose(
        (12.3, -4.5, 0.7), ref1=(14.0, -1.0), ref2=(17.0, 1.5), side=1, front_m=2.25,
        rear_m=2.0, accuracy_m=0.002,
    )  # fmt: skip
    back = read_marks(write_marks(tmp_path / "end.marks.toml", marks))
    for name in ("ref1", "ref2", "side", "front_m", "rear_m", "front", "rear", "accuracy_m"):
        np.testing.assert_array_equal(getattr(back, name), getattr(marks, name))
    assert [p.name for p in tmp_path.iterdir()] == ["end.marks.toml"]  # no temporary left


def test_example_log_reproduces_the_simulated_run(realistic_datasets, odobench_cli, tmp_path):
    # the example is a drive of the default, realistic world (a fleet vehicle's errors)
    drive = next(d for d in realistic_datasets["DSA"].cases if d.name == "garage-right-45")
    meas = corrupt(drive, SensorConfig.parse("real-um7"), seed=noise_seed(0, "validate"))[0]
    sim_log = DriveLog("sim", drive.t, meas, (drive.x[0], drive.y[0], drive.yaw[0]), False)
    end = filter_log(sim_log, TABLE1.tuned(), default_vehicle().geometry.r_xy)[-1]
    truth = {"x": drive.x[-1], "y": drive.y[-1], "yaw": drive.yaw[-1]}
    expected = end_errors(end, truth)
    log, marks = EXAMPLE / "garage-right-45.csv", EXAMPLE / "garage-right-45.marks.toml"
    r = odobench_cli(
        "realdrive",
        log,
        log,
        "--sigmas",
        "table1",
        "--geometry",
        EXAMPLE / "geometry.toml",
        "--marks",
        marks,
        "--marks",
        marks,
        "--out",
        tmp_path / "rd",
        "--json",
    )
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    assert summary == json.loads((tmp_path / "rd" / "realdrive.json").read_text())
    assert summary["format_version"] == FORMAT_VERSION and summary["sigmas"] == "table1"
    assert RealDriveResult.from_json(summary).to_json() == summary
    got, again = summary["drives"]
    assert got["tracks"]["tum"] == "garage-right-45.rep00.table1.tum"
    assert again["tracks"]["tum"] == "garage-right-45-2.rep00.table1.tum"  # one file per log
    assert {**got, "tracks": None} == {**again, "tracks": None} and got["log"] == str(log)
    assert got["tracks"]["failed_at"] is None and got["tracks"]["samples"] == got["samples"]
    assert (tmp_path / "rd" / "garage-right-45.rep00.table1.tum").is_file()
    assert not got["resampled"]
    assert got["end_pos_error_m"] == pytest.approx(expected["end_pos_error_m"], abs=1e-9)
    assert got["end_yaw_error_deg"] == pytest.approx(expected["end_yaw_error_deg"], abs=1e-9)
    assert (tmp_path / "rd" / "realdrive_boxplot.png").stat().st_size > 10000
    with pytest.raises(OdobenchError, match=r"rd\.json: .*format_version 0"):
        RealDriveResult.from_json({**summary, "format_version": 0}, "rd.json")


def write(tmp_path, t, meas, name="log.csv"):
    return write_log(tmp_path / name, t, meas, (0.0, 0.0, 0.0))


@pytest.fixture
def clean():
    t = np.arange(50) * 0.01
    return t, np.ones((50, 9)) * 0.1


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (
            lambda t, m: (t, np.where(np.arange(50)[:, None] == 7, np.nan, m)),
            r"row \d+, column 'wheel_speed_fl'",
        ),
        (
            lambda t, m: (np.where(np.arange(50) == 20, t[18], t), m),
            r"row \d+: timestamp .* does not increase",
        ),
        (lambda t, m: (np.where(np.arange(50) >= 30, t + 0.2, t), m), r"row \d+: a gap of 0.210 s"),
    ],
)
def test_bad_logs_name_the_row_or_column(tmp_path, clean, edit, match):
    t, m = edit(*clean)
    with pytest.raises(OdobenchError, match=match):
        read_log(write(tmp_path, t, m))


def test_missing_column_and_units(tmp_path, clean):
    path = write(tmp_path, *clean)
    text = path.read_text().replace("yaw_rate,", "gyro,", 1)
    (tmp_path / "renamed.csv").write_text(text)
    with pytest.raises(OdobenchError, match="missing column 'yaw_rate'"):
        read_log(tmp_path / "renamed.csv")
    degrees = path.read_text().replace("rad/s,rad,rad,rad,rad", "deg/s,deg,deg,deg,deg")
    (tmp_path / "deg.csv").write_text(degrees)
    log = read_log(tmp_path / "deg.csv")
    np.testing.assert_allclose(log.measurements[:, 4:], np.radians(0.1))


def test_irregular_timestamps_are_resampled_onto_the_grid(tmp_path, clean):
    t, m = clean
    jittered = t + np.r_[0, np.random.default_rng(1).uniform(-0.003, 0.003, 48), 0]
    m = np.tile(jittered[:, None], (1, 9))  # a signal equal to its own timestamp
    log = read_log(write(tmp_path, jittered, m))
    assert log.resampled
    np.testing.assert_allclose(np.diff(log.t), 0.01)
    np.testing.assert_allclose(log.measurements[:, 0], log.t, atol=1e-12)  # linear interpolation
