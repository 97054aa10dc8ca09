"""ROS 2 bags in and out of ``odobench realdrive``: a bag written with ``rosbags`` from a simulated
Drive's measurements gives the CSV path's end pose (exactly on the grid, within a stated
tolerance when resampled); the estimate comes back as TUM and as nav_msgs/Odometry."""

import json
import math

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.estimator.noise import TABLE1
from odobench.optimize.realdrive.reallog import read_log, write_log
from odobench.optimize.realdrive.rosbag import (
    ESTIMATE_TOPIC,
    LOST_COVARIANCE,
    TRUTH_TOPIC,
    read_bag,
    read_topics,
    write_odometry_bag,
)
from odobench.optimize.realdrive.scoring import filter_log
from odobench.optimize.report.tum import read_tum
from odobench.optimize.tuning.evaluation import noise_seed
from odobench.sim.drive import default_vehicle
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.sensors.corrupt import corrupt

EPOCH_NS = 1_700_000_000_123_000_000  # a real bag's stamps: beyond float64's integers in ns
GRID_NS = 10_000_000


@pytest.fixture(scope="module")
def case(datasets):
    """(drive, measurements (T, 9) as a bag carries them, tyre radius, r_xy)."""
    drive = next(d for d in datasets["DSA"].cases if d.name == "garage-right-45")
    meas = corrupt(drive, SensorConfig.parse("real-um7"), seed=noise_seed(0, "validate"))[0]
    g = default_vehicle().geometry
    meas = meas.copy()
    meas[:, :4] = meas[:, :4] / g.tyre_radius * g.tyre_radius  # what velocity × radius gives
    return drive, meas, g.tyre_radius, g.r_xy


def write_bag(path, imu, joints, radius, storage="mcap", names=("wheel_", "steer_")):
    """imu: (stamps ns, yaw rate); joints: (stamps ns, (K, 9) measurements) -> a rosbag2."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3

    def header(ns):
        sec, nanosec = divmod(int(ns), 1_000_000_000)
        return T["std_msgs/msg/Header"](
            stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec), frame_id="base"
        )

    zero = T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
    joint_names = [f"{names[0]}{w}" for w in ("fl", "fr", "rl", "rr")]
    joint_names += [f"{names[1]}{w}" for w in ("fl", "fr", "rl", "rr")]
    with Writer(path, version=9, storage_plugin=plugin) as w:
        c_imu = w.add_connection("/imu", "sensor_msgs/msg/Imu", typestore=ts)
        c_js = w.add_connection("/joint_states", "sensor_msgs/msg/JointState", typestore=ts)
        events = [(int(ns), 0, k) for k, ns in enumerate(imu[0])]
        events += [(int(ns), 1, k) for k, ns in enumerate(joints[0])]
        for ns, kind, k in sorted(events):
            if kind == 0:
                msg = T["sensor_msgs/msg/Imu"](
                    header=header(ns),
                    orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                    orientation_covariance=np.zeros(9),
                    angular_velocity=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=imu[1][k]),
                    angular_velocity_covariance=np.zeros(9),
                    linear_acceleration=zero,
                    linear_acceleration_covariance=np.zeros(9),
                )
                w.write(c_imu, ns + 1000, ts.serialize_cdr(msg, msg.__msgtype__))
            else:
                m = joints[1][k]
                msg = T["sensor_msgs/msg/JointState"](
                    header=header(ns),
                    name=joint_names,
                    position=np.r_[np.zeros(4), m[5:]],
                    velocity=np.r_[m[:4] / radius, np.zeros(4)],
                    effort=np.zeros(0),
                )
                w.write(c_js, ns + 2000, ts.serialize_cdr(msg, msg.__msgtype__))
    return path


def on_grid_bag(path, meas, radius, storage="mcap"):
    stamps = EPOCH_NS + np.arange(len(meas), dtype=np.int64) * GRID_NS
    return write_bag(path, (stamps, meas[:, 4]), (stamps, meas), radius, storage)


def csv_end(tmp_path, drive, meas, r_xy):
    path = write_log(tmp_path / "drive.csv", drive.t, meas, (0.0, 0.0, 0.0))
    return filter_log(read_log(path), TABLE1.tuned(), r_xy)[-1]


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_bag_on_the_grid_gives_the_csv_paths_end_pose_exactly(case, tmp_path, storage):
    drive, meas, radius, r_xy = case
    log = read_bag(on_grid_bag(tmp_path / "bag", meas, radius, storage), read_topics(None), radius)
    assert not log.resampled and log.stamp0_ns == EPOCH_NS
    np.testing.assert_array_equal(log.measurements, meas)
    end = filter_log(log, TABLE1.tuned(), r_xy)[-1]
    np.testing.assert_array_equal(end, csv_end(tmp_path, drive, meas, r_xy))


def test_topics_at_their_own_rates_are_resampled_close_to_the_csv_path(case, tmp_path):
    """IMU at 100 Hz but 3 ms late, joint states at 50 Hz, both interpolated from the Drive's
    ideal (smooth) signals: the reader interpolates them back onto a grid 3 ms later, an error
    of about Δt²/8·|f''| per sample, which the ~13 m drive integrates to 0.9 mm and 0.001°
    (50 Hz joints alone: 1.5 mm, 0.008°); asserted within 5 mm and 0.05°. Noisy measurements
    would not do: the filter's end pose hangs on the noise realization itself (a two-tap
    smoothing of real-um7 noise moves it by 25–56 cm, as far as the CSV path's from the truth),
    so the noisy bag is compared on the grid, exactly, above."""
    drive, _, radius, r_xy = case
    meas = np.concatenate(
        [drive.wheel_speed / radius * radius, drive.yaw_rate[:, None], drive.steer], 1
    )
    t_ns = np.arange(len(meas), dtype=np.int64) * GRID_NS
    imu_ns = t_ns[:-1] + 3_000_000
    yaw = np.interp(imu_ns, t_ns, meas[:, 4])
    js_ns = t_ns[::2]
    bag = write_bag(
        tmp_path / "bag", (EPOCH_NS + imu_ns, yaw), (EPOCH_NS + js_ns, meas[::2]), radius
    )
    log = read_bag(bag, read_topics(None), radius)
    assert log.resampled and log.stamp0_ns == EPOCH_NS + 3_000_000
    end = filter_log(log, TABLE1.tuned(), r_xy)[-1]
    ref = csv_end(tmp_path, drive, meas, r_xy)
    d_pos = math.hypot(*(end[:2] - ref[:2]))
    d_yaw = math.degrees(abs(end[2] - ref[2]))
    print(f"bag vs CSV, resampled: {d_pos * 1000:.2f} mm, {d_yaw:.4f}°")
    assert d_pos < 0.005 and d_yaw < 0.05


def test_topics_file_names_joints_and_refuses_unknown_keys(case, tmp_path):
    _, meas, radius, _ = case
    short = meas[:50]
    stamps = EPOCH_NS + np.arange(50, dtype=np.int64) * GRID_NS
    bag = write_bag(
        tmp_path / "bag", (stamps, short[:, 4]), (stamps, short), radius, names=("drive_", "st_")
    )
    with pytest.raises(OdobenchError, match=r"no joint 'wheel_fl'.*joint_states\.wheels"):
        read_bag(bag, read_topics(None), radius)
    toml = tmp_path / "topics.toml"
    toml.write_text(
        "start_pose = [1.0, 2.0, 90.0]\n[joint_states]\n"
        'wheels = { fl = "drive_fl", fr = "drive_fr", rl = "drive_rl", rr = "drive_rr" }\n'
        'steering = { fl = "st_fl", fr = "st_fr", rl = "st_rl", rr = "st_rr" }\n'
    )
    log = read_bag(bag, read_topics(toml), radius)
    np.testing.assert_array_equal(log.measurements, short)
    assert log.start_pose == (1.0, 2.0, math.pi / 2)
    toml.write_text('[imu]\ntopic = "/gyro"\n')
    with pytest.raises(OdobenchError, match=r"no topic '/gyro'"):
        read_bag(bag, read_topics(toml), radius)
    toml.write_text('[imu]\ntopik = "/imu"\n')
    with pytest.raises(OdobenchError, match=r"unknown 'topik' in \[imu\]"):
        read_topics(toml)
    toml.write_text('[imu]\ntype = "sensor_msgs/msg/MagneticField"\n')
    with pytest.raises(OdobenchError, match=r"imu\.type: only 'sensor_msgs/msg/Imu'"):
        read_topics(toml)
    gap = np.r_[stamps[:20], stamps[30:]]
    write_bag(tmp_path / "gap", (gap, short[:, 4][np.r_[0:20, 30:50]]), (stamps, short), radius)
    with pytest.raises(OdobenchError, match=r"topic '/imu', message 20: a gap of 0.110 s"):
        read_bag(tmp_path / "gap", read_topics(None), radius)


def test_realdrive_reads_a_bag_and_writes_tum_and_odometry(case, odobench_cli, tmp_path):
    from rosbags.highlevel import AnyReader

    drive, meas, radius, r_xy = case
    bag = on_grid_bag(tmp_path / "drive1", meas, radius)
    out = tmp_path / "rd"
    r = odobench_cli(
        "realdrive", bag, "--sigmas", "table1", "--geometry", "model", "--out", out,
        "--rosbag", "--json",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout)["drives"][0]
    assert got["tracks"] == {
        "tum": "drive1.rep00.table1.tum", "rosbag": "drive1.odometry", "samples": len(meas),
        "failed_at": None,
    }  # fmt: skip
    ref = csv_end(tmp_path, drive, meas, r_xy)
    assert [got["end_x"], got["end_y"], got["end_yaw_rad"]] == list(ref)
    assert (out / "drive1.odometry" / "drive1.odometry.mcap").is_file()
    assert sorted(p.name for p in out.iterdir()) == [
        "drive1.odometry", "drive1.rep00.table1.tum", "realdrive.json",
    ]  # fmt: skip
    t, x, y, yaw = read_tum(out / "drive1.rep00.table1.tum")
    assert len(t) == len(meas) and t[0] == pytest.approx(EPOCH_NS * 1e-9)
    assert (x[-1], y[-1], yaw[-1]) == pytest.approx(tuple(ref), abs=1e-9)
    with AnyReader([out / "drive1.odometry"]) as reader:
        assert {c.topic for c in reader.connections} == {ESTIMATE_TOPIC}
        msgs = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()]
    assert len(msgs) == len(meas)
    last = msgs[-1]
    assert (last.pose.pose.position.x, last.pose.pose.position.y) == tuple(ref[:2])
    assert 2 * math.atan2(last.pose.pose.orientation.z, last.pose.pose.orientation.w) == (
        pytest.approx((ref[2] + math.pi) % (2 * math.pi) - math.pi, abs=1e-12)
    )
    stamp = last.header.stamp
    assert stamp.sec * 10**9 + stamp.nanosec == EPOCH_NS + (len(meas) - 1) * GRID_NS


def test_a_failed_tail_is_marked_in_the_odometry_bag(tmp_path):
    from rosbags.highlevel import AnyReader

    t = np.arange(5) * 0.01
    poses = np.array([[k * 0.1, 0.0, 0.0] for k in range(3)] + [[np.nan] * 3] * 2)
    truth = (t[-1:], [[0.25, 0.01, 0.02]], 0.002, 0.001)
    bag = write_odometry_bag(tmp_path / "b", t, poses, valid=3, truth=truth, t0_ns=7)
    with AnyReader([bag]) as reader:
        got = [(c.topic, reader.deserialize(raw, c.msgtype)) for c, _, raw in reader.messages()]
    est = [m for topic, m in got if topic == ESTIMATE_TOPIC]
    (true,) = [m for topic, m in got if topic == TRUTH_TOPIC]
    assert len(est) == 5 and est[0].header.stamp.nanosec == 7
    assert [m.pose.covariance[0] for m in est] == [0, 0, 0, LOST_COVARIANCE, LOST_COVARIANCE]
    assert all(m.pose.pose.position.x == pytest.approx(0.2) for m in est[3:])  # last valid pose
    assert true.pose.pose.position.x == 0.25 and true.pose.covariance[0] == pytest.approx(4e-6)
    with pytest.raises(OdobenchError, match="exists"):
        write_odometry_bag(bag, t, poses, valid=3)
