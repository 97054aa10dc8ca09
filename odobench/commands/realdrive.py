#!/usr/bin/env python3
"""Run the UKF with tuned (or Table 1) σ's on logged drives and score the end poses against
the floor marks (paper VII.B): the end pose, and with --marks the end errors; several logs
give the box plot of Fig. 22.

    odobench realdrive LOG [LOG2 …] --sigmas (table1 | DIR/result.json)
        --geometry (model | FILE.toml) [--marks MARKS.toml …] [--topics TOPICS.toml]
        [--out DIR [--rosbag]] [--json]

A LOG is a CSV file or a ROS 2 bag (a rosbag2 directory, MCAP or sqlite3; --topics names its
topics and joints, see optimize/realdrive/rosbag.py). With several logs, give one --marks per
log, in the same order. With --out, each log's estimated track goes to DIR/NAME.rep00.LABEL.tum
(evo's TUM format; the naming of optimize/report/tum.py, LABEL table1 or tuned) and with
--rosbag also to the rosbag2 DIR/NAME.odometry (nav_msgs/Odometry on /odobench/estimate, and
the marks' end pose on /odobench/truth where --marks are given).
A filter that diverges or loses its track is an error naming the sample; its track up to there
is still written.
"""

import argparse
import json
import math
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np

from odobench.commands.common import ArgumentParser, add_json_arg, add_out_arg, output_dir
from odobench.conventions import SAMPLE_TIME
from odobench.errors import OdobenchError
from odobench.estimator.noise import TUNED
from odobench.optimize.realdrive.reallog import read_geometry, read_log, read_marks
from odobench.optimize.realdrive.rosbag import is_bag, read_bag, read_topics, write_odometry_bag
from odobench.optimize.realdrive.scoring import (
    RealDriveResult,
    measured_end_pose,
    score_log,
    track_log,
)
from odobench.optimize.report.realdrive_figures import end_error_boxplot
from odobench.optimize.report.tum import sigmas_label, tum_path, write_tum
from odobench.optimize.tuning.tune import load_sigmas
from odobench.sim.files import write_json_atomic


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("logs", nargs="+", type=Path, metavar="LOG", help="CSV log or rosbag2 dir")
    p.add_argument("--sigmas", required=True, help="table1 or a tune result.json")
    p.add_argument("--geometry", required=True, help="model or a geometry TOML file")
    p.add_argument("--marks", type=Path, action="append", default=[], help="marks TOML per log")
    p.add_argument(
        "--topics", type=Path, help="a bag's topics and joints, TOML (default: /imu, /joint_states)"
    )
    p.add_argument(
        "--rosbag", action="store_true", help="also write the tracks as rosbag2 (MCAP) under --out"
    )
    add_out_arg(p, required=False, help="write realdrive.json (and the box plot) here")
    add_json_arg(p)
    args = p.parse_args(argv)
    if args.marks and len(args.marks) != len(args.logs):
        raise OdobenchError(f"--marks: give one per log ({len(args.logs)}), got {len(args.marks)}")
    if args.rosbag and not args.out:
        raise OdobenchError("--rosbag: give --out DIR to write the bags into")
    if args.out:
        output_dir(args.out)
    sigmas, label = load_sigmas(args.sigmas)
    r_xy, tyre_radius = read_geometry(args.geometry)
    topics = read_topics(args.topics)
    logs = [read_bag(p, topics, tyre_radius) if p.is_dir() else read_log(p) for p in args.logs]
    marks_list = [read_marks(m) for m in args.marks] or [None] * len(logs)
    names: set[str] = set()
    scores = []
    for path, log, marks in zip(args.logs, logs, marks_list, strict=True):
        track = track_log(log, sigmas, r_xy)
        written = None
        if args.out:
            written = write_tracks(
                args.out,
                _unique(log.name, names),
                sigmas_label(args.sigmas),
                log,
                track,
                marks,
                args.rosbag,
            )
        try:
            score = score_log(log, sigmas, r_xy, marks=marks, label=str(path), track=track)
        except OdobenchError as e:
            where = f"; its track up to there: {args.out / written['tum']}" if written else ""
            raise OdobenchError(f"{e}{where}") from None
        scores.append(replace(score, tracks=written))
    scores = tuple(scores)
    about = {
        "sigma_values": dict(zip(TUNED, map(float, sigmas), strict=True)),
        "geometry": str(args.geometry),
        "r_xy_m": np.asarray(r_xy).tolist(),
        "tyre_radius_m": float(tyre_radius),
        "sample_time_s": SAMPLE_TIME,
        "repetitions": 1,  # a real drive is one noise draw
    }
    result = RealDriveResult(sigmas=label, drives=scores, about=about)
    summary = result.to_json()
    if args.out:
        write_json_atomic(args.out / "realdrive.json", summary)
        if args.marks and len(scores) > 1:
            end_error_boxplot(summary["drives"], args.out / "realdrive_boxplot.png")
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    for r in scores:
        pose = f"({r.end_x:.3f} m, {r.end_y:.3f} m, {r.end_yaw_rad:.4f} rad)"
        text = f"{r.log}: end pose {pose}"
        if r.measured is not None:
            text += (
                f"; against the marks: {r.end_pos_error_m * 100:.1f} cm, "
                f"{r.end_yaw_error_deg:.2f}° (measurement 1σ "
                f"{r.measured['sigma_position_m'] * 100:.1f} cm, "
                f"{r.measured['sigma_yaw_deg']:.2f}°)"
            )
        print(text)
    return 0


def _unique(name: str, taken: set[str]) -> str:
    """A log's file name stem under --out, numbered where two logs share one."""
    stem, n = name, 2
    while stem in taken:
        stem, n = f"{name}-{n}", n + 1
    taken.add(stem)
    return stem


def write_tracks(out: Path, stem: str, label: str, log, track, marks, rosbag: bool) -> dict:
    """DIR/STEM.rep00.LABEL.tum (a failed tail marked, see tum.py) and, with ``rosbag``,
    DIR/STEM.odometry; -> {"tum", "rosbag", "samples", "failed_at"} for realdrive.json (names
    relative to DIR)."""
    valid = track.valid
    t = log.t + log.stamp0_ns * 1e-9
    p = np.full((len(t), 3), np.nan)  # after a failure NaN: write_tum marks where it stops
    p[:valid] = track.poses[:valid]
    tum = write_tum(tum_path(out, stem, label, 0), t, p[:, 0], p[:, 1], p[:, 2])
    written = {"tum": tum.name, "rosbag": None, "samples": valid, "failed_at": None}
    if track.failed_at >= 0:
        written["failed_at"] = {
            "sample": track.failed_at,
            "t": float(log.t[track.failed_at]),
            "what": track.failure,
        }
    if rosbag:
        truth = None
        if marks is not None:
            m = measured_end_pose(marks)
            pose = [[m["x"], m["y"], m["yaw"]]]
            truth = (log.t[-1:], pose, m["sigma_position_m"], math.radians(m["sigma_yaw_deg"]))
        target = out / f"{stem}.odometry"
        staging = out / f".{stem}.odometry.tmp"  # the bag names its files after its folder
        shutil.rmtree(staging, ignore_errors=True)
        staging.mkdir()
        write_odometry_bag(
            staging / target.name, log.t, track.poses, valid=valid, truth=truth,
            t0_ns=log.stamp0_ns,
        )  # fmt: skip
        if is_bag(target):
            shutil.rmtree(target)  # a bag of an earlier run into this --out
        (staging / target.name).rename(target)
        staging.rmdir()
        written["rosbag"] = target.name
    return written
