"""Logs of real drives: the CSV format, vehicle geometry and marks files (TOML).

Log (CSV): an optional comment line ``# start_pose: x_m y_m yaw_deg`` (default 0 0 0), then a
header with the columns ``t, wheel_speed_fl, wheel_speed_fr, wheel_speed_rl, wheel_speed_rr,
yaw_rate, steer_fl, steer_fr, steer_rl, steer_rr`` (any order, extra columns ignored), then an
optional units row (``s``; ``m/s`` or ``km/h``; ``rad/s`` or ``deg/s``; ``rad`` or ``deg``;
default SI), then one row per sample.

Timing: timestamps (``s`` or ``ms``) must increase strictly. The filter runs at a fixed
Δt = 10 ms: a log already on that grid (within 1 µs) is used as it is; otherwise every signal is
interpolated linearly onto the grid from the first timestamp. A gap longer than ``GAP_LIMIT_S``
(dropped samples) is refused, naming the row, rather than bridged. These rules live here once
(``check_timing``, ``onto_grid``, ``interpolate``); ROS 2 bags (``rosbag``) obey them per topic.

Range checks (``LIMITS``, in SI; messages name the row, the column and the user's own unit):
wheel speeds within ±20 m/s, yaw rate within ±5 rad/s, steering angles within ±100° (a rad
column beyond that is most likely in degrees), a finite start pose within 10 km. Geometry:
contact points 0.1–5 m from the COG in their own quadrant (fl front left, fr front right, rl
rear left, rr rear right), tyre radius 0.1–1 m. Marks: finite distances up to 1 km, distinct
2-D reference points, ``side`` exactly +1 or −1, mark offsets 0–10 m, accuracy 0–1 m.
"""

import csv
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from odobench.conventions import MEAS_NAMES, SAMPLE_TIME, WHEELS
from odobench.errors import OdobenchError
from odobench.optimize.realdrive.trilateration import distances, pose_from_marks
from odobench.sim.drive import default_vehicle
from odobench.sim.files import atomic_target, write_text_atomic

GAP_LIMIT_S = 0.05
SIGNALS = MEAS_NAMES  # the observation order of eq. 2
UNITS = {
    "t": {"s": 1.0, "ms": 1e-3},
    "wheel_speed": {"m/s": 1.0, "km/h": 1 / 3.6},
    "yaw_rate": {"rad/s": 1.0, "deg/s": math.pi / 180},
    "steer": {"rad": 1.0, "deg": math.pi / 180},
}


# |value| limits in SI per kind of column: far beyond a parking vehicle, small enough to catch
# a wrong unit or a corrupt sample
LIMITS = {"wheel_speed": 20.0, "yaw_rate": 5.0, "steer": math.radians(100.0)}
START_LIMIT_M = 1e4
GEOMETRY_M = (0.1, 5.0)
TYRE_RADIUS_M = (0.1, 1.0)
MARK_DISTANCE_M = 1000.0
MARK_OFFSET_M = 10.0
ACCURACY_M = 1.0
QUADRANTS = dict(zip(WHEELS, [(1, 1), (1, -1), (-1, 1), (-1, -1)], strict=True))  # x, y signs


def _kind(column: str) -> str:
    return (
        "t" if column == "t" else column.rsplit("_", 1)[0] if column != "yaw_rate" else "yaw_rate"
    )


def _read_rows(path: Path) -> list[list[str]]:
    """The CSV's rows (UTF-8, a byte-order mark allowed); undecodable bytes or a broken row
    raise OdobenchError naming the file and where."""
    try:
        with path.open(newline="", encoding="utf-8-sig") as f:
            reader = csv.reader(f)
            try:
                return list(reader)
            except csv.Error as e:
                raise OdobenchError(f"log '{path}': row {reader.line_num}: {e}") from None
    except UnicodeDecodeError as e:
        raise OdobenchError(
            f"log '{path}': not UTF-8 text (byte {e.start}: {e.object[e.start : e.start + 1]!r})"
        ) from None


def _check_ranges(path: Path, data: np.ndarray, columns: list[str], units: dict, first_row: int):
    """Every sample within LIMITS; the message names row, column and the column's unit."""
    for j, c in enumerate(columns):
        kind = _kind(c)
        if kind not in LIMITS:
            continue
        bad = np.flatnonzero(np.abs(data[:, j]) > LIMITS[kind])
        if bad.size:
            k = int(bad[0])
            unit, scale = units[c]
            hint = " (degrees given as radians?)" if kind == "steer" and unit == "rad" else ""
            raise OdobenchError(
                f"log '{path}': row {first_row + k}, column '{c}': {data[k, j] / scale:g} {unit} "
                f"is outside ±{LIMITS[kind] / scale:g} {unit}{hint}"
            )


@dataclass(frozen=True)
class DriveLog:
    """t (T,) s on the 10 ms grid; measurements (T, 9) SI in the observation order; start pose;
    stamp0_ns: the absolute time of t = 0 where the log has one (a ROS 2 bag's), else 0."""

    name: str
    t: np.ndarray
    measurements: np.ndarray
    start_pose: tuple[float, float, float]
    resampled: bool
    stamp0_ns: int = 0


def read_log(path: str | Path) -> DriveLog:
    path = Path(path)
    if not path.is_file():
        raise OdobenchError(f"log: no such file '{path}'")
    start = (0.0, 0.0, 0.0)
    lines = _read_rows(path)
    row = 0
    while row < len(lines) and (not lines[row] or lines[row][0].lstrip().startswith("#")):
        text = ",".join(lines[row])
        if "start_pose:" in text:
            start = _start_pose(path, row, text.split("start_pose:")[1].split())
        row += 1
    if row >= len(lines):
        raise OdobenchError(f"log '{path}': no header row")
    header = [h.strip() for h in lines[row]]
    for column in ("t", *SIGNALS):
        if column not in header:
            raise OdobenchError(f"log '{path}': missing column '{column}'")
        if header.count(column) > 1:
            raise OdobenchError(f"log '{path}': row {row + 1}: column '{column}' appears twice")
    index = {c: header.index(c) for c in ("t", *SIGNALS)}
    row += 1
    units = {c: (next(iter(UNITS[_kind(c)])), 1.0) for c in index}
    if row < len(lines) and lines[row] and not _is_number(lines[row][index["t"]]):
        for c, i in index.items():
            unit = lines[row][i].strip() if i < len(lines[row]) else ""
            options = UNITS[_kind(c)]
            if unit not in options:
                raise OdobenchError(
                    f"log '{path}': row {row + 1}, column '{c}': unit '{unit}' not one of "
                    f"{list(options)}"
                )
            units[c] = (unit, options[unit])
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
            data[k, j] = value * units[c][1]
    if len(data) < 2:
        raise OdobenchError(f"log '{path}': needs at least 2 samples")
    _check_ranges(path, data, list(index), units, row + 1)
    t, meas = data[:, 0], data[:, 1:]
    check_timing(t, lambda k: f"log '{path}': row {row + k + 1}")
    grid, meas, resampled = onto_grid(t, meas)
    return DriveLog(path.stem, grid, meas, start, resampled=resampled)


def check_timing(t: np.ndarray, where) -> None:
    """The gap rules every log obeys: timestamps t (T,) s increase strictly, and no step exceeds
    GAP_LIMIT_S (dropped samples are refused, not bridged). ``where(k)`` names sample k (the
    later one of a bad pair) in the message, e.g. the CSV row or the bag topic and message."""
    dt = np.diff(t)
    if np.any(dt <= 0):
        k = int(np.argmax(dt <= 0))
        raise OdobenchError(
            f"{where(k + 1)}: timestamp {t[k + 1]} does not increase (previous {t[k]})"
        )
    if dt.size and dt.max() > GAP_LIMIT_S:
        k = int(np.argmax(dt > GAP_LIMIT_S))
        raise OdobenchError(
            f"{where(k + 1)}: a gap of {dt[k]:.3f} s exceeds the {GAP_LIMIT_S} s limit"
        )


def on_grid(t: np.ndarray, start: float = 0.0) -> bool:
    """Whether timestamps t (T,) s already lie on the 10 ms grid from ``start`` (within 1 µs),
    one per step."""
    return bool(np.abs(t - start - np.arange(len(t)) * SAMPLE_TIME).max() < 1e-6)


def onto_grid(t: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """Checked timestamps t (T,) s and values (T, k) -> (grid, values on it, resampled): the grid
    runs from t[0] every SAMPLE_TIME to t[-1]; a log already on it (within 1 µs) is used as it
    is, otherwise each column is interpolated linearly onto it."""
    uniform = np.abs(np.diff(t) - SAMPLE_TIME).max() < 1e-6
    if uniform:
        return t - t[0], values, False
    grid = np.arange(0.0, t[-1] - t[0] + 1e-12, SAMPLE_TIME)
    return grid, interpolate(grid + t[0], t, values), True


def interpolate(grid: np.ndarray, t: np.ndarray, values: np.ndarray) -> np.ndarray:
    """values (T, k) at times t (T,), interpolated linearly at ``grid`` (G,) -> (G, k)."""
    return np.stack([np.interp(grid, t, values[:, j]) for j in range(values.shape[1])], 1)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _start_pose(path: Path, row: int, fields: list[str]) -> tuple[float, float, float]:
    """``x_m y_m yaw_deg`` -> (x, y, yaw rad), finite and within START_LIMIT_M."""
    try:
        x, y, yaw_deg = (float(v) for v in fields)
    except ValueError:
        raise OdobenchError(f"log '{path}': row {row + 1}: start_pose needs x y yaw_deg") from None
    if not all(math.isfinite(v) for v in (x, y, yaw_deg)):
        raise OdobenchError(f"log '{path}': row {row + 1}: start_pose must be finite")
    if max(abs(x), abs(y)) > START_LIMIT_M or abs(yaw_deg) > 3600:
        raise OdobenchError(
            f"log '{path}': row {row + 1}: start_pose must lie within ±{START_LIMIT_M:g} m "
            f"and ±3600°"
        )
    return x, y, math.radians(yaw_deg)


def write_log(path: str | Path, t, measurements, start_pose) -> Path:
    """Write measurements (T, 9) SI at times t (T,) s in the log format (full precision)."""
    path = Path(path)
    x, y, yaw = start_pose
    with atomic_target(path) as tmp, tmp.open("w", newline="") as f:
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
        g = default_vehicle().geometry
        return g.r_xy, g.tyre_radius
    path = Path(spec)
    if not path.is_file():
        raise OdobenchError(f"--geometry: '{spec}' is neither 'model' nor a file")
    try:
        doc = _load_toml(path)
        top = _table(doc, "", {"tyre_radius_m", "wheels"})
        wheels = _table(doc, "wheels", set(QUADRANTS))
        r_xy = np.array([_number_list(wheels[w], 2, f"wheels.{w}") for w in QUADRANTS])
        radius = _number(top["tyre_radius_m"], "tyre_radius_m")
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, RecursionError, ValueError) as e:
        raise OdobenchError(f"geometry '{path}': {e}") from None
    if not TYRE_RADIUS_M[0] <= radius <= TYRE_RADIUS_M[1]:
        raise OdobenchError(
            f"geometry '{path}': tyre_radius_m = {radius:g} must lie in {list(TYRE_RADIUS_M)} m"
        )
    lo, hi = GEOMETRY_M
    for (w, (sx, sy)), (x, y) in zip(QUADRANTS.items(), r_xy, strict=True):
        if not (lo <= sx * x <= hi and lo <= sy * y <= hi):
            raise OdobenchError(
                f"geometry '{path}': wheels.{w} = [{x:g}, {y:g}] must be {lo:g}–{hi:g} m "
                f"{'ahead' if sx > 0 else 'behind'} and {'left' if sy > 0 else 'right'} of the "
                f"COG (x forward, y left, in m; wheels swapped or in mm?)"
            )
    return r_xy, radius


def _number(value, field: str) -> float:
    """A TOML number (not a bool) that is finite."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{field} must be a number, got {value!r}")
    try:
        value = float(value)
    except OverflowError:
        raise ValueError(f"{field} is too large") from None
    if not math.isfinite(value):
        raise ValueError(f"{field} must be finite, got {value!r}")
    return value


def _table(doc: dict, name: str, keys: set[str], optional: set[str] = frozenset()) -> dict:
    """doc[name] (or doc itself for name ''), a TOML table holding ``keys`` and perhaps
    ``optional`` ones; a missing or unknown key is an error naming it."""
    table = doc if not name else doc.get(name)
    where = f"[{name}]" if name else "the top level"
    if not isinstance(table, dict):
        raise ValueError(f"missing table [{name}]" if table is None else f"{name} must be a table")
    missing = sorted(keys - set(table))
    if missing:
        raise ValueError(f"missing {', '.join(missing)} in {where}")
    unknown = sorted(set(table) - keys - optional)
    if unknown:
        raise ValueError(f"unknown {', '.join(map(repr, unknown))} in {where} (misspelt?)")
    return table


def _load_toml(path: Path) -> dict:
    return tomllib.loads(path.read_text(encoding="utf-8"))


def _number_list(value, n: int, field: str) -> list[float]:
    if not isinstance(value, list) or len(value) != n:
        raise ValueError(f"{field} must be a list of {n} numbers, got {value!r}")
    return [_number(v, f"{field}[{i}]") for i, v in enumerate(value)]


def write_geometry(path: Path, r_xy: np.ndarray, tyre_radius: float) -> Path:
    lines = [
        "# contact points relative to the COG, vehicle frame (x forward, y left), m",
        f"tyre_radius_m = {float(tyre_radius)!r}",
        "",
        "[wheels]",
    ]
    lines += [f"{w} = [{float(r_xy[i, 0])!r}, {float(r_xy[i, 1])!r}]" for i, w in enumerate(WHEELS)]
    return write_text_atomic(path, "\n".join(lines) + "\n")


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


def write_marks(path: str | Path, marks: Marks) -> Path:
    """The marks file ``read_marks`` reads (full precision), atomically."""
    lines = [
        "# floor marks of the end pose (paper Fig. 20, eq. 7); distances in m",
        f"accuracy_m = {marks.accuracy_m!r}",
        f"side = {marks.side}",
        "",
        "[reference]  # world coordinates of the two reference points",
        f"ref1 = [{float(marks.ref1[0])!r}, {float(marks.ref1[1])!r}]",
        f"ref2 = [{float(marks.ref2[0])!r}, {float(marks.ref2[1])!r}]",
        "",
        "[marks]  # laser marks ahead of and behind the COG, along the vehicle axis",
        f"front_m = {marks.front_m!r}",
        f"rear_m = {marks.rear_m!r}",
        "",
        "[end]  # measured distances (to ref1, to ref2)",
        f"front = [{marks.front[0]!r}, {marks.front[1]!r}]",
        f"rear = [{marks.rear[0]!r}, {marks.rear[1]!r}]",
        "",
    ]
    return write_text_atomic(path, "\n".join(lines))


def read_marks(path: str | Path) -> Marks:
    path = Path(path)
    if not path.is_file():
        raise OdobenchError(f"--marks: no such file '{path}'")
    try:
        doc = _load_toml(path)
        _table(doc, "", {"reference", "marks", "end"}, {"side", "accuracy_m"})
        reference = _table(doc, "reference", {"ref1", "ref2"})
        offsets = _table(doc, "marks", {"front_m", "rear_m"})
        end = _table(doc, "end", {"front", "rear"})
        side = doc.get("side", 1)
        if isinstance(side, bool) or side not in (1, -1):
            raise ValueError(f"side must be +1 or -1, got {side!r}")
        marks = Marks(
            ref1=np.array(_number_list(reference["ref1"], 2, "reference.ref1")),
            ref2=np.array(_number_list(reference["ref2"], 2, "reference.ref2")),
            side=int(side),
            front_m=_number(offsets["front_m"], "marks.front_m"),
            rear_m=_number(offsets["rear_m"], "marks.rear_m"),
            front=tuple(_number_list(end["front"], 2, "end.front")),
            rear=tuple(_number_list(end["rear"], 2, "end.rear")),
            accuracy_m=_number(doc.get("accuracy_m", 0.0), "accuracy_m"),
        )
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, RecursionError, ValueError) as e:
        raise OdobenchError(f"marks '{path}': {e}") from None
    problems = [
        f"end.{name} distances {list(d)} must lie in (0, {MARK_DISTANCE_M:g}] m"
        for name, d in (("front", marks.front), ("rear", marks.rear))
        if not all(0 < v <= MARK_DISTANCE_M for v in d)
    ]
    if not all(0 <= v <= MARK_OFFSET_M for v in (marks.front_m, marks.rear_m)):
        problems.append(f"marks.front_m and rear_m must lie in [0, {MARK_OFFSET_M:g}] m")
    elif marks.front_m + marks.rear_m <= 0:
        problems.append("marks.front_m + rear_m must be > 0")
    if not 0 <= marks.accuracy_m <= ACCURACY_M:
        problems.append(f"accuracy_m = {marks.accuracy_m:g} must lie in [0, {ACCURACY_M:g}] m")
    if np.hypot(*(marks.ref2 - marks.ref1)) < 0.1:
        problems.append("reference.ref1 and ref2 must be at least 0.1 m apart")
    if any(np.abs(r).max() > MARK_DISTANCE_M for r in (marks.ref1, marks.ref2)):
        problems.append(f"reference points must lie within ±{MARK_DISTANCE_M:g} m")
    if problems:
        raise OdobenchError(f"marks '{path}': {'; '.join(problems)}")
    try:
        measured_end_pose(marks)  # the distances must also solve eq. 7
    except OdobenchError as e:
        raise OdobenchError(f"marks '{path}': [end] front, rear: {e}") from None
    return marks


def measured_end_pose(marks: Marks) -> dict:
    """The end pose in the world frame from the marks, with its 1σ uncertainty."""
    baseline, x_hat, y_hat = marks.axes
    p = pose_from_marks(
        marks.front,
        marks.rear,
        baseline=baseline,
        front_m=marks.front_m,
        rear_m=marks.rear_m,
        side=marks.side,
        accuracy_m=marks.accuracy_m,
    )
    world = marks.ref1 + p.x * x_hat + p.y * y_hat
    yaw = p.yaw + math.atan2(x_hat[1], x_hat[0])
    return {
        "x": float(world[0]),
        "y": float(world[1]),
        "yaw": yaw,
        "sigma_position_m": p.sigma_position_m,
        "sigma_yaw_deg": math.degrees(p.sigma_yaw_rad),
    }


def marks_for_pose(
    pose, *, ref1, ref2, side: int, front_m: float, rear_m: float, accuracy_m: float
) -> Marks:
    """The distances a person would measure for a vehicle at pose (x, y, yaw) (world)."""
    ref1, ref2 = np.asarray(ref1, float), np.asarray(ref2, float)
    probe = Marks(ref1, ref2, side, front_m, rear_m, (1.0, 1.0), (1.0, 1.0), accuracy_m)
    baseline, x_hat, y_hat = probe.axes
    heading = np.array([math.cos(pose[2]), math.sin(pose[2])])
    cog = np.asarray(pose[:2], float)

    def local(p):
        rel = p - ref1
        return np.array([rel @ x_hat, rel @ y_hat])

    front = distances(local(cog + front_m * heading), baseline, side)
    rear = distances(local(cog - rear_m * heading), baseline, side)
    return Marks(ref1, ref2, side, front_m, rear_m, front, rear, accuracy_m)
