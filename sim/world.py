"""The world: what the filter does not know about the vehicle and its sensors.

A world file (TOML, ``models/worlds/NAME.toml`` or any path) holds the plant–filter mismatch
and the sensors' systematic errors, each with its size in datasheet units (°, ms, mm, %),
converted here to SI. Three kinds of source:

- gyro error terms beyond the class's white noise and 1/f bias: the band of the 1/f bias
  (its lowest frequency), rate random walk, a residual constant bias and a scale-factor error
  (their sizes are the gyro's, ``GyroSpec.bias_sd`` and ``scale_sd``; the world switches
  them on);
- calibration errors, drawn per repetition when measurements are made from a Drive (so the
  repetitions are a fleet of vehicles): each wheel's rolling radius, the wheel positions the
  filter assumes, each wheel's steering-sensor offset, the gyro's mounting tilt; and the
  sensors' latencies and jitter;
- physical effects, which act inside MuJoCo (one Drive per maneuver and world): the rolling
  radius's change with wheel load through the tyre's vertical stiffness, compliance steer
  (the tyre's aligning torque against a steering stiffness), backlash, and the floor's μ.

Every source can be switched off (``World.without``) or switched on alone over the paper's
sensor models (``World.only``); ``SOURCES`` names them. The sizes and their sources are in
docs/world.md.
"""

import hashlib
import json
import math
import tomllib
from dataclasses import asdict, dataclass, replace
from importlib.resources import files
from pathlib import Path

from odobench.errors import OdobenchError

WORLDS_DIR = Path(str(files("odobench.models"))) / "worlds"
NAMED = ("ideal", "paper", "realistic")
DEFAULT_WORLD = "realistic"


@dataclass(frozen=True)
class Latency:
    """One channel's timing (s): the measured value at sample time t is the signal at
    t − (base + phase · u_rep + jitter · z_k), u_rep uniform on [0, 1) per repetition (the
    sensor's bus cycle runs asynchronously to the filter's), z_k standard normal per sample."""

    base: float = 0.0
    phase: float = 0.0
    jitter: float = 0.0

    @property
    def off(self) -> bool:
        return self.base == 0.0 and self.phase == 0.0 and self.jitter == 0.0


@dataclass(frozen=True)
class World:
    """A world in SI units; see the module docstring and docs/world.md for every field.

    flicker_band_s: the 1/f bias spans [1 / flicker_band_s, Nyquist] (s). gyro_rrw,
    gyro_bias, gyro_scale: the gyro's rate random walk, residual bias and scale error on.
    rolling_radius_sd: relative; wheel_position_sd: m per coordinate; steering_offset_sd,
    gyro_tilt_sd: rad (the tilt per axis); vertical_stiffness: N/m (0: a rigid radius);
    deflection_share: the part of the tyre's vertical deflection the effective rolling radius
    follows; steering_stiffness: N m/rad at the road wheel (0: rigid); pneumatic_trail: m;
    backlash: rad (the whole free play); friction: the floor's μ (None: the tyre's own);
    wheel, steering, gyro: the channels' Latency.
    """

    name: str
    flicker_band_s: float = 3600.0
    gyro_rrw: bool = False
    gyro_bias: bool = False
    gyro_scale: bool = False
    rolling_radius_sd: float = 0.0
    wheel_position_sd: float = 0.0
    steering_offset_sd: float = 0.0
    gyro_tilt_sd: float = 0.0
    vertical_stiffness: float = 0.0
    deflection_share: float = 1.0 / 3.0
    steering_stiffness: float = 0.0
    pneumatic_trail: float = 0.0
    backlash: float = 0.0
    friction: float | None = None
    wheel: Latency = Latency()
    steering: Latency = Latency()
    gyro: Latency = Latency()
    description: str = ""

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise OdobenchError(f"world: name must be a non-empty string, got {self.name!r}")
        _positive(self.name, "flicker_band_s", self.flicker_band_s, strict=True)
        for name in ("gyro_rrw", "gyro_bias", "gyro_scale"):
            if not isinstance(getattr(self, name), bool):
                raise OdobenchError(f"world '{self.name}': {name} must be true or false")
        for name in (
            "rolling_radius_sd", "wheel_position_sd", "steering_offset_sd", "gyro_tilt_sd",
            "vertical_stiffness", "steering_stiffness", "pneumatic_trail", "backlash",
        ):  # fmt: skip
            _positive(self.name, name, getattr(self, name))
        if not 0.0 <= self.deflection_share <= 1.0:
            raise OdobenchError(
                f"world '{self.name}': deflection_share must lie in [0, 1], "
                f"got {self.deflection_share!r}"
            )
        if self.friction is not None and not (
            _number(self.friction) and 0.05 <= self.friction <= 3.0
        ):
            raise OdobenchError(
                f"world '{self.name}': friction must lie in [0.05, 3], got {self.friction!r}"
            )
        if (self.backlash > 0 or self.pneumatic_trail > 0) and self.steering_stiffness == 0:
            raise OdobenchError(
                f"world '{self.name}': backlash and pneumatic_trail need a steering_stiffness "
                f"(the linkage they act on)"
            )
        for channel in ("wheel", "steering", "gyro"):
            lat = getattr(self, channel)
            for part in ("base", "phase", "jitter"):
                _positive(self.name, f"{channel} latency {part}", getattr(lat, part))

    # the physical part: what the simulation needs (the Drive cache keys on it)
    @property
    def physics(self) -> dict:
        return {
            "vertical_stiffness": self.vertical_stiffness,
            "deflection_share": self.deflection_share if self.vertical_stiffness else 0.0,
            "steering_stiffness": self.steering_stiffness,
            "pneumatic_trail": self.pneumatic_trail,
            "backlash": self.backlash,
            "friction": self.friction,
        }

    @property
    def has_compliance(self) -> bool:
        return self.steering_stiffness > 0

    def to_dict(self) -> dict:
        return asdict(self)

    @property
    def content_hash(self) -> str:
        """sha256 (16 hex) of everything but the name and description: worlds that do the same
        share it."""
        body = {k: v for k, v in self.to_dict().items() if k not in ("name", "description")}
        return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()[:16]

    def label(self) -> dict:
        """What a result records of its world: name and content hash."""
        return {"name": self.name, "hash": self.content_hash}

    def record(self) -> dict:
        """What Drives, measurement files and results carry of their world."""
        return {"name": self.name, "hash": self.content_hash, "world": self.to_dict()}

    @classmethod
    def from_record(cls, record: dict | None) -> "World":
        """The world of a ``record()`` (None: the ideal world, a Drive simulated without
        one)."""
        if record is None:
            return load_world("ideal")
        w = dict(record["world"])
        for channel in ("wheel", "steering", "gyro"):
            w[channel] = Latency(**w[channel])
        return cls(**w)

    def without(self, source: str) -> "World":
        """This world with ``source`` (one of SOURCES) switched off."""
        _check_source(source)
        changes = {f: _OFF[f] for f in SOURCES[source]}
        return _with_linkage(self, self, name=f"{self.name}-without-{source}", **changes)

    def only(self, source: str) -> "World":
        """The paper's world with this world's ``source`` switched on."""
        _check_source(source)
        changes = {f: getattr(self, f) for f in SOURCES[source]}
        return _with_linkage(load_world("paper"), self, name=f"paper-with-{source}", **changes)

    def sources_on(self) -> list[str]:
        """The SOURCES this world has switched on."""
        return [
            s for s, names in SOURCES.items() if any(getattr(self, f) != _OFF[f] for f in names)
        ]


def _with_linkage(base: World, origin: World, **changes) -> World:
    """``base`` with ``changes``; the steering linkage is the vehicle's, not a source: a world
    with an aligning torque or backlash gets ``origin``'s linkage stiffness, one with neither
    no linkage."""
    merged = {**base.to_dict(), **changes}
    needed = merged["pneumatic_trail"] > 0 or merged["backlash"] > 0
    changes["steering_stiffness"] = origin.steering_stiffness if needed else 0.0
    return replace(base, **changes)


# Each source and the fields that make it; switched off, a field takes its _OFF value.
# Compliance steer is the aligning torque against the linkage (its stiffness comes with it).
SOURCES = {
    "gyro_rrw": ("gyro_rrw",),
    "gyro_bias": ("gyro_bias",),
    "gyro_scale": ("gyro_scale",),
    "gyro_tilt": ("gyro_tilt_sd",),
    "rolling_radius": ("rolling_radius_sd",),
    "wheel_positions": ("wheel_position_sd",),
    "steering_offset": ("steering_offset_sd",),
    "load_radius": ("vertical_stiffness",),
    "compliance": ("pneumatic_trail",),
    "backlash": ("backlash",),
    "latency": ("wheel", "steering", "gyro"),
    "low_mu": ("friction",),
}
_OFF = {
    "gyro_rrw": False, "gyro_bias": False, "gyro_scale": False, "gyro_tilt_sd": 0.0,
    "rolling_radius_sd": 0.0, "wheel_position_sd": 0.0, "steering_offset_sd": 0.0,
    "vertical_stiffness": 0.0, "steering_stiffness": 0.0, "pneumatic_trail": 0.0,
    "backlash": 0.0, "wheel": Latency(), "steering": Latency(), "gyro": Latency(),
    "friction": None,
}  # fmt: skip


def _check_source(source: str) -> None:
    if source not in SOURCES:
        raise OdobenchError(f"world source: expected one of {', '.join(SOURCES)}, got {source!r}")


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _positive(owner: str, name: str, value, strict: bool = False) -> None:
    if not _number(value) or value < 0 or (strict and value == 0):
        bound = "> 0" if strict else ">= 0"
        raise OdobenchError(
            f"world '{owner}': {name} must be a finite number {bound}, got {value!r}"
        )


# The file's sections and keys: (World field, factor from the file's unit to SI).
_FILE_KEYS = {
    "gyro": {
        "flicker_band_s": ("flicker_band_s", 1.0),
        "rate_random_walk": ("gyro_rrw", None),
        "residual_bias": ("gyro_bias", None),
        "scale_factor": ("gyro_scale", None),
    },
    "calibration": {
        "rolling_radius_pct": ("rolling_radius_sd", 0.01),
        "wheel_position_mm": ("wheel_position_sd", 1e-3),
        "steering_offset_deg": ("steering_offset_sd", math.pi / 180),
        "gyro_tilt_deg": ("gyro_tilt_sd", math.pi / 180),
    },
    "physics": {
        "vertical_stiffness_n_m": ("vertical_stiffness", 1.0),
        "rolling_radius_deflection_share": ("deflection_share", 1.0),
        "steering_stiffness_nm_rad": ("steering_stiffness", 1.0),
        "pneumatic_trail_m": ("pneumatic_trail", 1.0),
        "backlash_deg": ("backlash", math.pi / 180),
        "friction": ("friction", 1.0),
    },
}
_LATENCY_KEYS = {"base_ms": "base", "phase_ms": "phase", "jitter_ms": "jitter"}


def parse_world(doc: dict, origin: str) -> World:
    """A World from a parsed world file; every error names ``origin`` and the key."""

    def fail(msg: str):
        raise OdobenchError(f"world file '{origin}': {msg}")

    sections = set(_FILE_KEYS) | {"latency", "name", "description"}
    for key in doc:
        if key not in sections:
            fail(f"unknown key '{key}' (expected {', '.join(sorted(sections))})")
    if not isinstance(doc.get("name"), str):
        fail("name must be a string")
    kwargs: dict = {"name": doc["name"], "description": str(doc.get("description", ""))}
    for section, keys in _FILE_KEYS.items():
        table = doc.get(section, {})
        if not isinstance(table, dict):
            fail(f"[{section}] must be a table")
        for key, value in table.items():
            if key not in keys:
                fail(f"[{section}] unknown key '{key}' (expected {', '.join(keys)})")
            field_name, factor = keys[key]
            if factor is None:
                if not isinstance(value, bool):
                    fail(f"[{section}] {key} must be true or false, got {value!r}")
                kwargs[field_name] = value
            else:
                if not _number(value):
                    fail(f"[{section}] {key} must be a finite number, got {value!r}")
                kwargs[field_name] = value * factor
    latency = doc.get("latency", {})
    if not isinstance(latency, dict):
        fail("[latency] must be a table")
    for channel, table in latency.items():
        if channel not in ("wheel", "steering", "gyro") or not isinstance(table, dict):
            fail(f"[latency] unknown table '{channel}' (expected wheel, steering, gyro)")
        parts = {}
        for key, value in table.items():
            if key not in _LATENCY_KEYS:
                fail(
                    f"[latency.{channel}] unknown key '{key}' (expected {', '.join(_LATENCY_KEYS)})"
                )
            if not _number(value) or value < 0:
                fail(f"[latency.{channel}] {key} must be a finite number >= 0, got {value!r}")
            parts[_LATENCY_KEYS[key]] = value * 1e-3
        kwargs[channel] = Latency(**parts)
    try:
        return World(**kwargs)
    except OdobenchError as e:
        fail(str(e))


def load_world(text: "str | Path | World") -> World:
    """A named world (``ideal``, ``paper``, ``realistic``) or a world file's path."""
    if isinstance(text, World):
        return text
    path = WORLDS_DIR / f"{text}.toml" if str(text) in NAMED else Path(text)
    if not path.is_file():
        raise OdobenchError(
            f"--world: {str(text)!r} is neither one of {', '.join(NAMED)} nor a world file"
        )
    try:
        doc = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, RecursionError, ValueError) as e:
        raise OdobenchError(f"world file '{path}': not valid TOML ({e})") from None
    return parse_world(doc, str(path))
