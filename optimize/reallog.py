"""Logs of real drives: the CSV format, vehicle geometry and marks files (TOML).

Log (CSV): an optional comment line ``# start_pose: x_m y_m yaw_deg`` (default 0 0 0), then a
header with the columns ``t, wheel_speed_fl, wheel_speed_fr, wheel_speed_rl, wheel_speed_rr,
yaw_rate, steer_fl, steer_fr, steer_rl, steer_rr`` (any order, extra columns ignored), then an
optional units row (``s``; ``m/s`` or ``km/h``; ``rad/s`` or ``deg/s``; ``rad`` or ``deg``;
default SI), then one row per sample.

Timing: timestamps must increase strictly. The filter runs at a fixed Δt = 10 ms: a log
already on that grid (within 1 µs) is used as it is; otherwise every signal is interpolated
linearly onto the grid from the first timestamp. A gap longer than ``GAP_LIMIT_S`` (dropped
samples) is refused, naming the row, rather than bridged.
"""

import csv
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from estimator.model import MEAS_NAMES
from sim.errors import OdobenchError

SAMPLE_TIME = 0.01
GAP_LIMIT_S = 0.05
SIGNALS = MEAS_NAMES  # the observation order of eq. 2
UNITS = {
    "t": {"s": 1.0},
    "wheel_speed": {"m/s": 1.0, "km/h": 1 / 3.6},
    "yaw_rate": {"rad/s": 1.0, "deg/s": math.pi / 180},
    "steer": {"rad": 1.0, "deg": math.pi / 180},
}


def _kind(column: str) -> str:
    return (
        "t" if column == "t" else column.rsplit("_", 1)[0] if column != "yaw_rate" else "yaw_rate"
    )


@dataclass(frozen=True)
class DriveLog:
    """t (T,) s on the 10 ms grid; measurements (T, 9) SI in the observation order; start pose."""

    name: str
    t: np.ndarray
    measurements: np.ndarray
    start_pose: tuple[float, float, float]
    resampled: bool


def read_log(path: str | Path) -> DriveLog:
    path = Path(path)
    if not path.is_file():
        raise OdobenchError(f"log: no such file '{path}'")
    start = (0.0, 0.0, 0.0)
    with path.open(newline="") as f:
        lines = list(csv.reader(f))
    row = 0
    while row < len(lines) and (not lines[row] or lines[row][0].lstrip().startswith("#")):
        text = ",".join(lines[row])
        if "start_pose:" in text:
            try:
                x, y, yaw_deg = (float(v) for v in text.split("start_pose:")[1].split())
            except ValueError:
                raise OdobenchError(
                    f"log '{path}': row {row + 1}: start_pose needs x y yaw_deg"
                ) from None
            start = (x, y, math.radians(yaw_deg))
        row += 1
    if row >= len(lines):
        raise OdobenchError(f"log '{path}': no header row")
    header = [h.strip() for h in lines[row]]
    for column in ("t", *SIGNALS):
        if column not in header:
            raise OdobenchError(f"log '{path}': missing column '{column}'")
    index = {c: header.index(c) for c in ("t", *SIGNALS)}
    row += 1
    scale = {c: 1.0 for c in index}
    if row < len(lines) and lines[row] and lines[row][index["t"]].strip() == "s":
        for c, i in index.items():
            unit = lines[row][i].strip()
            options = UNITS[_kind(c)]
            if unit not in options:
                raise OdobenchError(
                    f"log '{path}': column '{c}': unit '{unit}' not one of {list(options)}"
                )
            scale[c] = options[unit]
        row += 1
    data = np.empty((len(lines) - row, len(index)))
    for k, fields in enumerate(lines[row:]):
        for j, (c, i) in enumerate(index.items()):
            try:
                value = float(fields[i])
            except (ValueError, IndexError):
                raise OdobenchError(
                    f"log '{path}': row {row + k + 1}, column '{c}': not a number"
                ) from None
            if not math.isfinite(value):
                raise OdobenchError(f"log '{path}': row {row + k + 1}, column '{c}': {value}")
            data[k, j] = value * scale[c]
    if len(data) < 2:
        raise OdobenchError(f"log '{path}': needs at least 2 samples")
    t, meas = data[:, 0], data[:, 1:]
    dt = np.diff(t)
    if np.any(dt <= 0):
        k = int(np.argmax(dt <= 0))
        raise OdobenchError(
            f"log '{path}': row {row + k + 2}: timestamp {t[k + 1]} does not "
            f"increase (previous {t[k]})"
        )
    if dt.max() > GAP_LIMIT_S:
        k = int(np.argmax(dt > GAP_LIMIT_S))
        raise OdobenchError(
            f"log '{path}': row {row + k + 2}: a gap of {dt[k]:.3f} s exceeds "
            f"the {GAP_LIMIT_S} s limit"
        )
    uniform = np.abs(dt - SAMPLE_TIME).max() < 1e-6
    if uniform:
        grid = t - t[0]
    else:
        grid = np.arange(0.0, t[-1] - t[0] + 1e-12, SAMPLE_TIME)
        meas = np.stack([np.interp(grid + t[0], t, meas[:, j]) for j in range(meas.shape[1])], 1)
    return DriveLog(path.stem, grid, meas, start, resampled=not uniform)


def write_log(path: str | Path, t, measurements, start_pose) -> Path:
    """Write measurements (T, 9) SI at times t (T,) s in the log format (full precision)."""
    path = Path(path)
    x, y, yaw = start_pose
    with path.open("w", newline="") as f:
        f.write(f"# start_pose: {x!r} {y!r} {math.degrees(yaw)!r}\n")
        w = csv.writer(f)
        w.writerow(["t", *SIGNALS])
        w.writerow(["s", "m/s", "m/s", "m/s", "m/s", "rad/s", "rad", "rad", "rad", "rad"])
        for ti, row in zip(t, measurements, strict=True):
            w.writerow([repr(float(ti)), *(repr(float(v)) for v in row)])
    return path


def read_geometry(spec: str | Path) -> tuple[np.ndarray, float]:
    """``model`` (the MJCF vehicle) or a TOML file -> (r_xy (4, 2) m, tyre radius m)."""
    if str(spec) == "model":
        from sim.drive import default_vehicle

        g = default_vehicle().geometry
        return g.r_xy, g.tyre_radius
    path = Path(spec)
    if not path.is_file():
        raise OdobenchError(f"--geometry: '{spec}' is neither 'model' nor a file")
    try:
        doc = tomllib.loads(path.read_text())
        r_xy = np.array([doc["wheels"][w] for w in ("fl", "fr", "rl", "rr")], dtype=float)
        radius = float(doc["tyre_radius_m"])
    except (tomllib.TOMLDecodeError, KeyError, TypeError, ValueError) as e:
        raise OdobenchError(f"geometry '{path}': {e}") from None
    if r_xy.shape != (4, 2) or not np.all(np.isfinite(r_xy)) or not radius > 0:
        raise OdobenchError(f"geometry '{path}': wheels need [x, y] in m and tyre_radius_m > 0")
    return r_xy, radius


def write_geometry(path: Path, r_xy: np.ndarray, tyre_radius: float) -> Path:
    lines = [
        "# contact points relative to the COG, vehicle frame (x forward, y left), m",
        f"tyre_radius_m = {float(tyre_radius)!r}",
        "",
        "[wheels]",
    ]
    lines += [
        f"{w} = [{float(r_xy[i, 0])!r}, {float(r_xy[i, 1])!r}]"
        for i, w in enumerate(("fl", "fr", "rl", "rr"))
    ]
    path.write_text("\n".join(lines) + "\n")
    return path


@dataclass(frozen=True)
class Marks:
    """The end-pose measurement: reference points (world frame, m), the side of the line
    Ref 1 → Ref 2 the marks lie on (+1: its right), mark offsets from the COG (m), the four
    measured distances (m) and their 1σ accuracy (m)."""

    ref1: np.ndarray
    ref2: np.ndarray
    side: int
    front_m: float
    rear_m: float
    front: tuple[float, float]
    rear: tuple[float, float]
    accuracy_m: float

    @property
    def axes(self):
        """(baseline m, x̂, ŷ) of the reference frame in world coordinates."""
        d = self.ref2 - self.ref1
        baseline = float(np.hypot(*d))
        y_hat = d / baseline
        return baseline, np.array([y_hat[1], -y_hat[0]]), y_hat


def read_marks(path: str | Path) -> Marks:
    path = Path(path)
    if not path.is_file():
        raise OdobenchError(f"--marks: no such file '{path}'")
    try:
        doc = tomllib.loads(path.read_text())
        return Marks(
            ref1=np.array(doc["reference"]["ref1"], float),
            ref2=np.array(doc["reference"]["ref2"], float),
            side=int(doc.get("side", 1)),
            front_m=float(doc["marks"]["front_m"]),
            rear_m=float(doc["marks"]["rear_m"]),
            front=tuple(map(float, doc["end"]["front"])),
            rear=tuple(map(float, doc["end"]["rear"])),
            accuracy_m=float(doc.get("accuracy_m", 0.0)),
        )
    except (tomllib.TOMLDecodeError, KeyError, TypeError, ValueError) as e:
        raise OdobenchError(f"marks '{path}': {e}") from None
