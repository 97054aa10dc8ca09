"""The Drive: ground truth and ideal sensor signals of one simulated maneuver, and its file.

File format (``NAME.npz``, readable with numpy alone: ``np.load(path)``): one 1-D float64
array per named column, all of length T, sampled every ``sample_time`` s, plus ``meta``, a
0-d unicode array holding a JSON object. Columns:

- ``t`` (s), ``x``, ``y`` (m, COG in the world frame), ``yaw`` (rad, unwrapped, CCW),
  ``v`` (m/s, signed COG speed), ``beta`` (rad, ±π/2), ``omega`` (rad/s), ``dist`` (m,
  travelled distance of the COG);
- for each wheel w in fl, fr, rl, rr: ``eps_w`` (rad, direction of the contact point's
  velocity, ε = δ ± α with the tyre slip angle α, + rolling forwards, − backwards; within
  ±π/2 but for the slip at the steering stops), ``steer_w`` (rad, steering joint angle),
  ``steer_deflection_w`` (rad, the road wheel's angle beyond the steering joint's: the
  steering linkage's compliance and backlash, 0 where the world has none), ``wheel_angle_w``
  (rad, cumulative rotation), ``wheel_speed_w`` (m/s, rotation rate × tyre radius),
  ``slip_angle_w`` (rad, the tyre's α = atan(v_y / |v_x|) of its contact velocity in the wheel
  frame, 0 at rest), ``slip_ratio_w`` (–, κ = (wheel speed − v_x) / max(|v_x|, 0.01 m/s));
- ``yaw_rate`` (rad/s, the gyro's z axis).

Every row describes one instant: the state and the sensor readings of that state.
"""

import json
import zipfile
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from odobench.conventions import WHEELS
from odobench.errors import OdobenchError

SCALAR_COLUMNS = ("t", "x", "y", "yaw", "v", "beta", "omega", "dist", "yaw_rate")
WHEEL_COLUMNS = (
    "eps", "steer", "steer_deflection", "wheel_angle", "wheel_speed", "slip_angle", "slip_ratio",
)  # fmt: skip
# the file layout's version: a file of another one is refused on load (a cache simulates anew)
FORMAT_VERSION = 4


@dataclass(frozen=True)
class DriveMeta:
    """maneuver: name; model_hash: of the MJCF files; physics_step, sample_time: s;
    tyre_radius: m (turns wheel angles into distance); wheel_angle_before: (4,) rad, the
    cumulative wheel angles (fl, fr, rl, rr) one sample before the first row, so that the
    first sample's encoder count has its interval too; None where the Drive starts at rest
    (no rotation before its first row, which then reads 0). world: the record
    (``World.record``: name, content hash, the world) of the world it was simulated in, whose
    calibration errors and latencies its measurements get; None: the ideal world."""

    maneuver: str
    model_hash: str
    physics_step: float
    sample_time: float
    tyre_radius: float
    versions: dict
    maneuver_definition: dict
    format_version: int = FORMAT_VERSION
    wheel_angle_before: tuple[float, float, float, float] | None = None
    world: dict | None = None

    def __post_init__(self):
        if self.wheel_angle_before is not None:
            # JSON gives a list; keep an immutable tuple of plain floats
            angles = tuple(float(a) for a in self.wheel_angle_before)
            if len(angles) != len(WHEELS) or not all(np.isfinite(angles)):
                raise OdobenchError(
                    f"DriveMeta: wheel_angle_before must be {len(WHEELS)} finite angles (rad), "
                    f"got {self.wheel_angle_before!r}"
                )
            object.__setattr__(self, "wheel_angle_before", angles)


@dataclass(frozen=True)
class Drive:
    """Truth and ideal signals: (T,) per scalar, (T, 4) per wheel quantity (fl, fr, rl, rr)."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    v: np.ndarray
    beta: np.ndarray
    omega: np.ndarray
    dist: np.ndarray
    yaw_rate: np.ndarray
    eps: np.ndarray
    steer: np.ndarray
    steer_deflection: np.ndarray
    wheel_angle: np.ndarray
    wheel_speed: np.ndarray
    slip_angle: np.ndarray
    slip_ratio: np.ndarray
    meta: DriveMeta

    def __post_init__(self):
        n = len(self.t)
        if n < 2:
            raise OdobenchError(f"Drive: needs at least 2 samples, has {n}")
        for f in fields(self):
            if f.name == "meta":
                continue
            a = getattr(self, f.name)
            if not isinstance(a, np.ndarray) or a.dtype.kind != "f":
                raise OdobenchError(
                    f"Drive: column '{f.name}' must be a float array, got "
                    f"{getattr(a, 'dtype', type(a).__name__)}"
                )
            shape = (n, 4) if f.name in WHEEL_COLUMNS else (n,)
            if a.shape != shape:
                raise OdobenchError(
                    f"Drive: column '{f.name}' has shape {a.shape}, expected {shape}"
                )
            if not np.all(np.isfinite(a)):
                raise OdobenchError(f"Drive: column '{f.name}' holds non-finite values")
        if np.any(np.diff(self.t) <= 0):
            k = int(np.argmax(np.diff(self.t) <= 0))
            raise OdobenchError(f"Drive: t must increase, but t[{k + 1}] <= t[{k}]")

    @property
    def name(self) -> str:
        return self.meta.maneuver

    @property
    def duration(self) -> float:
        """Time from the first row to the last (s)."""
        return float(self.t[-1] - self.t[0])

    @property
    def distance(self) -> float:
        """Distance the COG travelled by the last row (m)."""
        return float(self.dist[-1])

    def segment(self, first: int, last: int, name: str) -> "Drive":
        """Rows first … last (inclusive) as a Drive of its own named ``name``: time and
        travelled distance restart at 0, the pose stays in world coordinates. The wheel
        angles of row first − 1 go into ``meta.wheel_angle_before``: a test case cut out of a
        moving drive reads its first wheel speeds from the pulses of the interval before."""
        if not 0 <= first < last < len(self.t):
            raise OdobenchError(f"Drive.segment: need 0 <= first < last < {len(self.t)}")
        rows = slice(first, last + 1)
        cols = {
            f.name: getattr(self, f.name)[rows].copy() for f in fields(self) if f.name != "meta"
        }
        cols["t"] -= cols["t"][0]
        cols["dist"] -= cols["dist"][0]
        before = self.meta.wheel_angle_before if first == 0 else tuple(self.wheel_angle[first - 1])
        meta = DriveMeta(**{**asdict(self.meta), "maneuver": name, "wheel_angle_before": before})
        return Drive(meta=meta, **cols)

    def columns(self) -> dict[str, np.ndarray]:
        """Named 1-D columns as in the file."""
        out = {name: getattr(self, name) for name in SCALAR_COLUMNS}
        for name in WHEEL_COLUMNS:
            for i, w in enumerate(WHEELS):
                out[f"{name}_{w}"] = getattr(self, name)[:, i]
        return out

    def save(self, path: str | Path) -> Path:
        """Write the Drive as ``path`` (.npz); returns the path written."""
        path = Path(path)
        np.savez(path, meta=np.array(json.dumps(asdict(self.meta))), **self.columns())
        return path

    @classmethod
    def load(cls, path: str | Path) -> "Drive":
        path = Path(path)
        if not path.is_file():
            raise OdobenchError(f"drive file: no such file '{path}'")
        try:
            with np.load(path, allow_pickle=False) as f:
                try:
                    meta = DriveMeta(**json.loads(str(f["meta"])))
                    cols = {name: f[name] for name in SCALAR_COLUMNS}
                    for name in WHEEL_COLUMNS:
                        cols[name] = np.stack([f[f"{name}_{w}"] for w in WHEELS], axis=1)
                except KeyError as e:
                    raise OdobenchError(f"drive file '{path}': missing column {e}") from None
                except (TypeError, ValueError) as e:
                    raise OdobenchError(f"drive file '{path}': bad metadata ({e})") from None
        except OdobenchError:
            raise
        except (OSError, EOFError, ValueError, zipfile.BadZipFile) as e:
            raise OdobenchError(f"drive file '{path}': not a Drive file ({e})") from None
        if meta.format_version != FORMAT_VERSION:
            raise OdobenchError(
                f"drive file '{path}': format_version {meta.format_version}, "
                f"expected {FORMAT_VERSION}"
            )
        try:
            return cls(meta=meta, **cols)
        except OdobenchError as e:
            raise OdobenchError(f"drive file '{path}': {e}") from None
