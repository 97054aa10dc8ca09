"""ROS 2 bags (rosbag2, MCAP or sqlite3) in and out, through ``rosbags`` (no ROS installation).

In: ``read_bag(path, topics)`` turns a bag into the ``DriveLog`` the CSV path gives. Which topics
carry which signal comes from a small TOML (``read_topics``; every key optional, unknown keys
refused)::

    start_pose = [0.0, 0.0, 0.0]       # x_m, y_m, yaw_deg of the first grid sample
    stamp = "header"                   # "header": the messages' header.stamp; "bag": log time

    [imu]                              # yaw rate = angular_velocity.z
    topic = "/imu"
    type = "sensor_msgs/msg/Imu"

    [joint_states]                     # wheel speed = velocity × tyre radius; steering = position
    topic = "/joint_states"
    type = "sensor_msgs/msg/JointState"
    wheels = { fl = "wheel_fl", fr = "wheel_fr", rl = "wheel_rl", rr = "wheel_rr" }
    steering = { fl = "steer_fl", fr = "steer_fr", rl = "steer_rl", rr = "steer_rr" }

The tyre radius is the geometry's (``--geometry``). Each topic keeps its own timestamps and obeys
the CSV path's gap rules on its own (``reallog.check_timing``: strictly increasing, no gap over
``GAP_LIMIT_S``); the 10 ms grid runs over the span all topics cover (from the latest first
message to the earliest last one), and a topic already on that grid (within 1 µs) is used as it
is, otherwise it is interpolated linearly onto it (``reallog.interpolate``). A missing topic or
joint, a topic of another type or an empty field is an error naming it.

Out: ``write_odometry_bag`` writes ``nav_msgs/msg/Odometry`` on ``/odobench/estimate`` (the
filter's poses) and, where there is one, ``/odobench/truth`` (MCAP, rosbag2 version 9).
"""

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from odobench.conventions import SAMPLE_TIME, WHEELS
from odobench.errors import OdobenchError
from odobench.optimize.realdrive.reallog import (
    LIMITS,
    START_LIMIT_M,
    DriveLog,
    _load_toml,
    _number_list,
    _table,
    check_timing,
    interpolate,
    on_grid,
)

IMU = "sensor_msgs/msg/Imu"
JOINT_STATE = "sensor_msgs/msg/JointState"
ODOMETRY = "nav_msgs/msg/Odometry"
ESTIMATE_TOPIC = "/odobench/estimate"
TRUTH_TOPIC = "/odobench/truth"
LOST_COVARIANCE = 1e12  # m², rad²: the pose covariance of samples after a filter failed


@dataclass(frozen=True)
class Topics:
    """Where a bag's signals are: topic names, the joints per wheel, the start pose."""

    imu: str = "/imu"
    joint_states: str = "/joint_states"
    wheels: dict = field(default_factory=lambda: {w: f"wheel_{w}" for w in WHEELS})
    steering: dict = field(default_factory=lambda: {w: f"steer_{w}" for w in WHEELS})
    start_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x, y m, yaw rad
    stamp: str = "header"


def read_topics(path: str | Path | None) -> Topics:
    """The topics TOML (module docstring) -> Topics; None gives the defaults."""
    if path is None:
        return Topics()
    path = Path(path)
    if not path.is_file():
        raise OdobenchError(f"--topics: no such file '{path}'")
    try:
        doc = _load_toml(path)
        _table(doc, "", set(), {"start_pose", "stamp", "imu", "joint_states"})
        kw = {}
        imu = _table(doc, "imu", set(), {"topic", "type"}) if "imu" in doc else {}
        js = (
            _table(doc, "joint_states", set(), {"topic", "type", "wheels", "steering"})
            if "joint_states" in doc
            else {}
        )
        for name, table, wanted in (("imu", imu, IMU), ("joint_states", js, JOINT_STATE)):
            if table.get("type", wanted) != wanted:
                raise ValueError(f"{name}.type: only {wanted!r} is read, got {table['type']!r}")
            if "topic" in table:
                if not isinstance(table["topic"], str) or not table["topic"].startswith("/"):
                    raise ValueError(f"{name}.topic must be a topic name like '/imu'")
                kw[name] = table["topic"]
        for name in ("wheels", "steering"):
            if name in js:
                joints = _table(js, name, set(), set(WHEELS))
                joints = {**getattr(Topics(), name), **joints}
                if not all(isinstance(j, str) and j for j in joints.values()):
                    raise ValueError(f"joint_states.{name}: joint names must be strings")
                kw[name] = joints
        if "start_pose" in doc:
            x, y, yaw_deg = _number_list(doc["start_pose"], 3, "start_pose")
            if max(abs(x), abs(y)) > START_LIMIT_M or abs(yaw_deg) > 3600:
                raise ValueError(f"start_pose must lie within ±{START_LIMIT_M:g} m and ±3600°")
            kw["start_pose"] = (x, y, math.radians(yaw_deg))
        if doc.get("stamp", "header") not in ("header", "bag"):
            raise ValueError(f"stamp must be 'header' or 'bag', got {doc['stamp']!r}")
        kw["stamp"] = doc.get("stamp", "header")
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, RecursionError, ValueError) as e:
        raise OdobenchError(f"topics '{path}': {e}") from None
    all_joints = [*kw.get("wheels", Topics().wheels).values()]
    all_joints += kw.get("steering", Topics().steering).values()
    if len(set(all_joints)) != len(all_joints):
        raise OdobenchError(f"topics '{path}': joint names must be distinct, got {all_joints}")
    return Topics(**kw)


def is_bag(path: Path) -> bool:
    """A rosbag2 directory (metadata.yaml beside its MCAP or .db3 files)."""
    return path.is_dir() and (path / "metadata.yaml").is_file()


def _stamp(msg, log_time: int, how: str) -> int:
    return (
        log_time
        if how == "bag"
        else msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
    )


def read_bag(path: str | Path, topics: Topics, tyre_radius: float) -> DriveLog:
    """A rosbag2 directory -> DriveLog on the 10 ms grid (module docstring)."""
    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import ReaderError

    path = Path(path)
    if not is_bag(path):
        raise OdobenchError(f"bag '{path}': not a rosbag2 directory (no metadata.yaml)")
    wanted = {topics.imu: IMU, topics.joint_states: JOINT_STATE}
    samples = {topics.imu: ([], []), topics.joint_states: ([], [])}
    joints = [*topics.wheels.values(), *topics.steering.values()]
    try:
        with AnyReader([path]) as reader:
            present = {c.topic: c.msgtype for c in reader.connections}
            for topic, msgtype in wanted.items():
                if topic not in present:
                    raise OdobenchError(
                        f"bag '{path}': no topic '{topic}' (has {sorted(present)}); "
                        f"name it in --topics"
                    )
                if present[topic] != msgtype:
                    raise OdobenchError(
                        f"bag '{path}': topic '{topic}' is {present[topic]}, not {msgtype}"
                    )
            connections = [c for c in reader.connections if c.topic in wanted]
            for conn, log_time, raw in reader.messages(connections=connections):
                msg = reader.deserialize(raw, conn.msgtype)
                ts, values = samples[conn.topic]
                ts.append(_stamp(msg, log_time, topics.stamp))
                if conn.topic == topics.imu:
                    values.append([msg.angular_velocity.z])
                else:
                    values.append(_joint_values(path, topics, msg, len(ts) - 1, joints))
    except ReaderError as e:
        raise OdobenchError(f"bag '{path}': {e}") from None
    series = {}
    for topic, (ts, values) in samples.items():
        if len(ts) < 2:
            raise OdobenchError(f"bag '{path}': topic '{topic}' has {len(ts)} message(s), needs 2")
        ts = np.array(ts, dtype=np.int64)
        if topics.stamp == "header" and ts[0] == 0:
            raise OdobenchError(
                f"bag '{path}': topic '{topic}': header stamps are zero; set stamp = \"bag\""
            )
        series[topic] = (ts, np.array(values, dtype=float))
    t0 = max(ts[0] for ts, _ in series.values())  # the span every topic covers, in ns
    t1 = min(ts[-1] for ts, _ in series.values())
    if t1 <= t0:
        raise OdobenchError(f"bag '{path}': the topics {sorted(series)} do not overlap in time")
    grid = np.arange(0.0, (t1 - t0) * 1e-9 + 1e-12, SAMPLE_TIME)
    resampled = False
    columns = {}
    for topic, (ts, values) in series.items():
        t = (ts - t0) * 1e-9  # integer ns first: epoch stamps exceed float64's integers
        check_timing(t, lambda k, topic=topic: f"bag '{path}': topic '{topic}', message {k}")
        i0 = int(np.searchsorted(t, -1e-6))
        run = t[i0 : i0 + len(grid)]
        if len(run) == len(grid) and on_grid(run):
            columns[topic] = values[i0 : i0 + len(grid)]
        else:
            columns[topic] = interpolate(grid, t, values)
            resampled = True
    js = columns[topics.joint_states]
    meas = np.concatenate([js[:, :4] * tyre_radius, columns[topics.imu], js[:, 4:]], axis=1)
    _check_ranges(path, grid, meas)
    return DriveLog(path.name, grid, meas, topics.start_pose, resampled, stamp0_ns=int(t0))


def _joint_values(path, topics: Topics, msg, k: int, joints: list[str]) -> list[float]:
    names = list(msg.name)
    where = f"bag '{path}': topic '{topics.joint_states}', message {k}"
    out = []
    for n, joint in enumerate(joints):
        if joint not in names:
            kind = "wheels" if n < 4 else "steering"
            raise OdobenchError(
                f"{where}: no joint '{joint}' (has {names}); set joint_states.{kind} in --topics"
            )
        i = names.index(joint)
        field_ = msg.velocity if n < 4 else msg.position
        if len(field_) <= i:
            what = "velocity" if n < 4 else "position"
            raise OdobenchError(f"{where}: joint '{joint}' has no {what}")
        value = float(field_[i])
        if not math.isfinite(value):
            raise OdobenchError(f"{where}: joint '{joint}': {value}")
        out.append(value)
    if not all(math.isfinite(v) for v in out):
        raise OdobenchError(f"{where}: a non-finite value")
    return out


def _check_ranges(path: Path, grid: np.ndarray, meas: np.ndarray) -> None:
    kinds = ["wheel_speed"] * 4 + ["yaw_rate"] + ["steer"] * 4
    names = [*(f"wheel_speed_{w}" for w in WHEELS), "yaw_rate", *(f"steer_{w}" for w in WHEELS)]
    for j, (kind, name) in enumerate(zip(kinds, names, strict=True)):
        bad = np.flatnonzero(~np.isfinite(meas[:, j]) | (np.abs(meas[:, j]) > LIMITS[kind]))
        if bad.size:
            k = int(bad[0])
            raise OdobenchError(
                f"bag '{path}': {name} at t = {grid[k]:.2f} s: {meas[k, j]:g} (SI) is outside "
                f"±{LIMITS[kind]:g}"
            )


def _odometry(typestore, t_ns: int, pose, var_xy: float, var_yaw: float):
    T = typestore.types
    sec, nanosec = divmod(t_ns, 1_000_000_000)
    stamp = T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)
    x, y, yaw = (float(v) for v in pose)
    cov = np.zeros(36)  # row-major (x, y, z, roll, pitch, yaw)
    cov[[0, 7]], cov[35] = var_xy, var_yaw
    zero3 = T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
    return T[ODOMETRY](
        header=T["std_msgs/msg/Header"](stamp=stamp, frame_id="odom"),
        child_frame_id="base_link",
        pose=T["geometry_msgs/msg/PoseWithCovariance"](
            pose=T["geometry_msgs/msg/Pose"](
                position=T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
                orientation=T["geometry_msgs/msg/Quaternion"](
                    x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)
                ),
            ),
            covariance=cov,
        ),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=zero3, angular=zero3), covariance=np.zeros(36)
        ),
    )


def write_odometry_bag(
    path: str | Path, t: np.ndarray, poses: np.ndarray, *, valid: int, truth=None, t0_ns: int = 0
) -> Path:
    """A rosbag2 (MCAP) at ``path``: one Odometry per sample of poses (T, 3) at times t (T,) s
    (stamped t0_ns + t) on ESTIMATE_TOPIC; samples from ``valid`` on (a diverged or lost filter's
    tail) carry the last valid pose with covariance LOST_COVARIANCE (finite: RViz and Foxglove
    reject inf/NaN).
    ``truth``: (t (K,), poses (K, 3), position σ m, yaw σ rad) on TRUTH_TOPIC, or None."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    path = Path(path)
    if path.exists():
        raise OdobenchError(f"--rosbag: '{path}' exists; remove it or choose another --out")
    typestore = get_typestore(Stores.ROS2_HUMBLE)
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection(ESTIMATE_TOPIC, ODOMETRY, typestore=typestore)
        for k, ti in enumerate(t):
            lost = k >= valid
            pose = poses[max(valid - 1, 0)] if lost else poses[k]
            ns = t0_ns + round(float(ti) * 1e9)
            var = LOST_COVARIANCE if lost else 0.0
            msg = _odometry(typestore, ns, pose, var, var)
            writer.write(conn, ns, typestore.serialize_cdr(msg, ODOMETRY))
        if truth is not None:
            tt, tp, sigma_xy, sigma_yaw = truth
            conn = writer.add_connection(TRUTH_TOPIC, ODOMETRY, typestore=typestore)
            for ti, pose in zip(tt, tp, strict=True):
                ns = t0_ns + round(float(ti) * 1e9)
                msg = _odometry(typestore, ns, pose, sigma_xy**2, sigma_yaw**2)
                writer.write(conn, ns, typestore.serialize_cdr(msg, ODOMETRY))
    return path
