"""Run a tuned filter on a logged drive and score its end pose against floor marks."""

import math
from dataclasses import dataclass, replace

import numpy as np

from odobench.errors import OdobenchError
from odobench.estimator.noise import noise_diagonals
from odobench.estimator.ukf import run_filters
from odobench.optimize.realdrive.reallog import SAMPLE_TIME, DriveLog, measured_end_pose
from odobench.optimize.tuning.results import FORMAT_VERSION, check_format


@dataclass(frozen=True)
class Track:
    """The UKF's pose track (T, 3) on a log and where it failed: ``failed_at`` the first sample
    without a pose (−1: none), ``failure`` "diverged" or "lost its track" (or None)."""

    poses: np.ndarray
    failed_at: int = -1
    failure: str | None = None

    @property
    def valid(self) -> int:
        """How many leading samples hold poses."""
        return len(self.poses) if self.failed_at < 0 else self.failed_at


def track_log(log: DriveLog, sigmas: np.ndarray, r_xy: np.ndarray) -> Track:
    """Run the UKF with σ's (7,) on the log from its start pose; a failure is marked, not
    raised."""
    q, r = noise_diagonals(np.asarray(sigmas)[None])
    result = run_filters(
        log.measurements[None],
        rows=np.zeros(1, int),
        q_diag=q,
        r_diag=r,
        start_poses=[log.start_pose],
        r_xy=r_xy,
        dt=SAMPLE_TIME,
    )
    for what, at in (
        ("diverged", int(result.diverged_at[0])),
        ("lost its track", _lost_at(result)),
    ):
        if at >= 0:
            return Track(result.poses[0], at, what)
    return Track(result.poses[0])


def check_track(log: DriveLog, track: Track) -> np.ndarray:
    """The poses of a track that did not fail; a failure is an error naming the sample and time:
    a real drive has no truth to score a penalty against, so no pose is reported at all."""
    if track.failed_at >= 0:
        at = track.failed_at
        raise OdobenchError(
            f"log '{log.name}': the filter {track.failure} at sample {at} (t = {log.t[at]:.2f} s); "
            f"check the log's units and signals around there"
        )
    return track.poses


def filter_log(log: DriveLog, sigmas: np.ndarray, r_xy: np.ndarray) -> np.ndarray:
    """The pose track (T, 3) of the UKF with σ's (7,) on the log, from its start pose; a filter
    that diverges or loses its track is an error (``check_track``)."""
    return check_track(log, track_log(log, sigmas, r_xy))


def _lost_at(result) -> int:
    lost = getattr(result, "lost_at", None)
    return -1 if lost is None else int(lost[0])


def end_errors(estimate: np.ndarray, measured: dict) -> dict:
    """Position (m) and orientation (°, wrapped to ±180°) error of an end pose (3,)."""
    d_yaw = (estimate[2] - measured["yaw"] + math.pi) % (2 * math.pi) - math.pi
    return {
        "end_pos_error_m": float(
            math.hypot(estimate[0] - measured["x"], estimate[1] - measured["y"])
        ),
        "end_yaw_error_deg": float(abs(math.degrees(d_yaw))),
    }


@dataclass(frozen=True)
class DriveScore:
    """One logged drive's end pose (world frame) and, with marks, the measured end pose and
    the end errors against it."""

    log: str
    samples: int
    resampled: bool
    end_x: float
    end_y: float
    end_yaw_rad: float
    measured: dict | None = None  # measured_end_pose()
    end_pos_error_m: float | None = None
    end_yaw_error_deg: float | None = None
    tracks: dict | None = None  # {"tum": file, "rosbag": dir or None}, names under --out

    def to_json(self) -> dict:
        row = {
            "log": self.log,
            "samples": self.samples,
            "resampled": self.resampled,
            "end_x": self.end_x,
            "end_y": self.end_y,
            "end_yaw_rad": self.end_yaw_rad,
        }
        if self.measured is not None:
            row.update(
                measured=dict(self.measured),
                end_pos_error_m=self.end_pos_error_m,
                end_yaw_error_deg=self.end_yaw_error_deg,
            )
        if self.tracks is not None:
            row["tracks"] = dict(self.tracks)
        return row


@dataclass(frozen=True)
class RealDriveResult:
    """What ``odobench realdrive`` found: the σ's used (their label) and one score per log:
    DIR/realdrive.json."""

    sigmas: str
    drives: tuple[DriveScore, ...]
    format_version: int = FORMAT_VERSION
    about: dict | None = None  # what ran: the σ values, the geometry (self-describing JSON)

    KIND = "real-drive result"

    def to_json(self) -> dict:
        return {
            "format_version": self.format_version,
            "sigmas": self.sigmas,
            **({"about": self.about} if self.about is not None else {}),
            "drives": [d.to_json() for d in self.drives],
        }

    @classmethod
    def from_json(cls, payload, source: str = "real-drive result") -> "RealDriveResult":
        payload = check_format(payload, cls.KIND, source)
        try:
            drives = tuple(DriveScore(**row) for row in payload["drives"])
            return cls(sigmas=payload["sigmas"], drives=drives, about=payload.get("about"))
        except (KeyError, TypeError) as e:
            raise OdobenchError(f"{source}: not a {cls.KIND} ({e})") from None


def score_log(
    log: DriveLog,
    sigmas: np.ndarray,
    r_xy: np.ndarray,
    *,
    marks=None,
    label: str | None = None,
    track: Track | None = None,
) -> DriveScore:
    """Filter the log with the σ's (7,) (or take its ``track_log`` track) and score its end pose
    against ``marks`` if given; ``label`` names the log in the result (default: its name)."""
    end = check_track(log, track or track_log(log, sigmas, r_xy))[-1]
    score = DriveScore(
        log=log.name if label is None else label,
        samples=len(log.t),
        resampled=log.resampled,
        end_x=float(end[0]),
        end_y=float(end[1]),
        end_yaw_rad=float(end[2]),
    )
    if marks is None:
        return score
    measured = measured_end_pose(marks)
    errors = end_errors(end, measured)
    return replace(score, measured=measured, **errors)
