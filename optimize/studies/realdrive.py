"""A logged real drive (paper VII.B): the UKF run with given σ's over each log, its end pose
scored against the floor marks where given, the tracks written as TUM (and rosbag2) files,
realdrive.json and, for several marked logs, the box plot of Fig. 22."""

import math
import shutil
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from odobench.conventions import SAMPLE_TIME
from odobench.errors import OdobenchError
from odobench.estimator.noise import TUNED
from odobench.optimize.realdrive.reallog import DriveLog, read_geometry, read_log, read_marks
from odobench.optimize.realdrive.rosbag import is_bag, read_bag, read_topics, write_odometry_bag
from odobench.optimize.realdrive.scoring import (
    RealDriveResult,
    measured_end_pose,
    score_log,
    track_log,
)
from odobench.optimize.report.realdrive_figures import end_error_boxplot
from odobench.optimize.report.tum import sigmas_label, tum_path, write_tum
from odobench.sim.files import write_json_atomic


@dataclass(frozen=True)
class RealDriveSpec:
    """logs: CSV logs or rosbag2 folders; marks: one marks file per log, or none; sigmas: (7,)
    read from ``sigmas_from`` ("table1" or a result.json) and named ``label``; geometry: "model"
    or a geometry TOML; topics: a bag's topics TOML (None: the defaults); out: where the
    tracks and realdrive.json go (None: nowhere; claimed by the caller); rosbag: the tracks
    also as rosbag2."""

    logs: tuple[Path, ...]
    sigmas: np.ndarray
    sigmas_from: str
    label: str
    geometry: str | Path
    marks: tuple[Path, ...] = ()
    topics: Path | None = None
    out: Path | None = None
    rosbag: bool = False

    def __post_init__(self):
        if self.marks and len(self.marks) != len(self.logs):
            raise OdobenchError(
                f"--marks: give one per log ({len(self.logs)}), got {len(self.marks)}"
            )
        if self.rosbag and not self.out:
            raise OdobenchError("--rosbag: give --out DIR to write the bags into")


def run(spec: RealDriveSpec) -> RealDriveResult:
    sigmas, out = spec.sigmas, spec.out
    r_xy, tyre_radius = read_geometry(spec.geometry)
    topics = read_topics(spec.topics)
    logs = [read_bag(p, topics, tyre_radius) if p.is_dir() else read_log(p) for p in spec.logs]
    marks_list = [read_marks(m) for m in spec.marks] or [None] * len(logs)
    names: set[str] = set()
    scores = []
    for path, log, marks in zip(spec.logs, logs, marks_list, strict=True):
        track = track_log(log, sigmas, r_xy)
        written = None
        if out:
            written = write_tracks(
                out,
                _unique(log.name, names),
                sigmas_label(spec.sigmas_from),
                log,
                track,
                marks,
                spec.rosbag,
            )
        try:
            score = score_log(log, sigmas, r_xy, marks=marks, label=str(path), track=track)
        except OdobenchError as e:
            where = f"; its track up to there: {out / written['tum']}" if written else ""
            raise OdobenchError(f"{e}{where}") from None
        scores.append(replace(score, tracks=written))
    about = {
        "sigma_values": dict(zip(TUNED, map(float, sigmas), strict=True)),
        "geometry": str(spec.geometry),
        "r_xy_m": np.asarray(r_xy).tolist(),
        "tyre_radius_m": float(tyre_radius),
        "sample_time_s": SAMPLE_TIME,
        "repetitions": 1,  # a real drive is one noise draw
    }
    result = RealDriveResult(sigmas=spec.label, drives=tuple(scores), about=about)
    if out:
        summary = result.to_json()
        write_json_atomic(out / "realdrive.json", summary)
        if spec.marks and len(scores) > 1:
            end_error_boxplot(summary["drives"], out / "realdrive_boxplot.png")
    return result


def _unique(name: str, taken: set[str]) -> str:
    """A log's file name stem under --out, numbered where two logs share one."""
    stem, n = name, 2
    while stem in taken:
        stem, n = f"{name}-{n}", n + 1
    taken.add(stem)
    return stem


def write_tracks(
    out: Path, stem: str, label: str, log: DriveLog, track, marks, rosbag: bool
) -> dict:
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
