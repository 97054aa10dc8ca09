"""Rerun recordings of test cases: the world view (reference path, the true vehicle with its
wheels turned, the estimated vehicles beside it, Monte-Carlo bundles before and after tuning),
signals, errors and the 95th-quantile band. Plain arrays in; every series is sent as whole
columns (``send_columns``), never row by row. rerun-sdk 0.41: quaternions are xyzw.

Layout (``layout``, from which ``blueprint`` is built): a tab "all cases" with the world of
every case and the error band, then one tab per test case with its world, its signals (one
colour per wheel) and its position (m) and orientation (°) errors on separate plots. Every
time series is on the one timeline ``time`` (s since the start of its case); the error band,
a function of distance rather than of time, is drawn as a static 2-D plot, so it shows on
any timeline.
"""

import math
import uuid
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from odobench.conventions import WHEELS
from odobench.optimize.tuning.metrics import orientation_error_deg
from odobench.sim.drive import default_vehicle
from odobench.sim.vehicle import Shape

COLOURS = {
    "truth": [20, 20, 20],
    "table1": [214, 39, 40],
    "tuned": [44, 160, 44],
    "ideal": [31, 119, 180],
    "measured": [255, 127, 14],
}
WHEEL_COLOURS = {
    "fl": [31, 119, 180],
    "fr": [214, 39, 40],
    "rl": [44, 160, 44],
    "rr": [148, 103, 189],
}
OTHER = [120, 120, 120]
BAND_HEIGHT = 0.5  # the band plot's height over its width


@dataclass(frozen=True)
class CaseView:
    """One test case to show. t (T,) s; truth (T, 3) x, y, yaw; steer (T, 4) rad; ideal,
    measured (T, 9) signals in the observation order; estimates: label -> poses (R, T, 3)."""

    name: str
    t: np.ndarray
    truth: np.ndarray
    steer: np.ndarray
    ideal: np.ndarray
    measured: np.ndarray
    estimates: dict


@dataclass(frozen=True)
class Panel:
    """One view of the layout: kind "3d", "2d" or "series", the entity it shows, its title."""

    kind: str
    origin: str
    name: str


def layout(case_names: list[str], band: bool = True) -> list[tuple[str, list[list[Panel]]]]:
    """The tabs: (tab name, columns of panels). What ``blueprint`` is built from."""
    overview = [[Panel("3d", "world", "world: every test case")]]
    if band:
        overview.append(
            [Panel("2d", "band", "95th-quantile position error (m) against distance (m)")]
        )
    tabs = [("all cases", overview)]
    for name in case_names:
        tabs.append(
            (
                name,
                [
                    [Panel("3d", f"world/{name}", f"{name}: true (dark) and estimated vehicles")],
                    [
                        Panel("series", f"signals/{name}/wheel_speed", "wheel speeds (m/s)"),
                        Panel("series", f"signals/{name}/steer", "steering angles (rad)"),
                        Panel("series", f"signals/{name}/yaw_rate", "yaw rate (rad/s)"),
                    ],
                    [
                        Panel("series", f"errors/{name}/position_m", "position error (m)"),
                        Panel("series", f"errors/{name}/orientation_deg", "orientation error (°)"),
                    ],
                ],
            )
        )
    return tabs


def blueprint(case_names: list[str], band: bool = True):
    import rerun.blueprint as rrb

    kinds = {"3d": rrb.Spatial3DView, "2d": rrb.Spatial2DView, "series": rrb.TimeSeriesView}
    tabs = []
    for tab, columns in layout(case_names, band):
        views = [
            rrb.Vertical(*(kinds[p.kind](origin=p.origin, name=p.name) for p in column))
            for column in columns
        ]
        shares = [2] + [1] * (len(views) - 1)
        tabs.append(rrb.Horizontal(*views, column_shares=shares, name=tab))
    return rrb.Blueprint(
        rrb.Tabs(*tabs, active_tab=1 if len(tabs) > 1 else 0),
        rrb.TimePanel(timeline="time"),
        collapse_panels=True,
    )


def new_recording_id(prefix: str) -> str:
    """A recording id unique to this run (two recordings opened together stay apart)."""
    return f"{prefix}-{uuid.uuid4().hex[:12]}"


def _quat_z(yaw: np.ndarray) -> np.ndarray:
    """(T, 4) xyzw quaternions of rotations about z."""
    return np.stack([np.zeros_like(yaw), np.zeros_like(yaw), np.sin(yaw / 2), np.cos(yaw / 2)], 1)


def _series(rec, path: str, index, values, colour, name: str, width: float = 1.5) -> None:
    import rerun as rr

    rec.log(path, rr.SeriesLines(colors=[colour], names=[name], widths=[width]), static=True)
    rec.send_columns(path, indexes=[index], columns=rr.Scalars.columns(scalars=values))


def _nice(x: float) -> float:
    """1, 2 or 5 × a power of ten, at least x."""
    e = 10.0 ** math.floor(math.log10(x))
    return next(m * e for m in (1, 2, 5, 10) if m * e >= x)


def _band(rec, band: dict) -> None:
    """The band as a static 2-D plot: x distance (m), y error (m) scaled to BAND_HEIGHT of
    the width (the scale is in the axis labels), with ticks on both axes."""
    import rerun as rr

    grid = np.asarray(band["grid"], dtype=float)
    lines = {k: np.asarray(v, dtype=float) for k, v in band.items() if k != "grid"}
    top = max([np.nanmax(v) for v in lines.values() if np.isfinite(v).any()] + [1e-3])
    width = float(grid[-1]) if grid[-1] > 0 else 1.0
    y_tick, x_tick = _nice(top / 4), _nice(width / 5)
    y_top = y_tick * math.ceil(top / y_tick)
    scale = BAND_HEIGHT * width / y_top  # plot units per metre of error; y points down in 2-D
    for label, line in lines.items():
        ok = np.isfinite(line)
        rec.log(
            f"band/{label}",
            rr.LineStrips2D(
                [np.c_[grid[ok], -scale * line[ok]]],
                colors=[COLOURS.get(label, OTHER)],
                radii=[width / 400],
                labels=[f"{label}: 95th-quantile position error"],
            ),
            static=True,
        )
    xs = np.arange(0.0, width + x_tick / 2, x_tick)
    ys = np.arange(0.0, y_top + y_tick / 2, y_tick)
    rec.log(
        "band/axes",
        rr.LineStrips2D(
            [[[0, 0], [width, 0]], [[0, 0], [0, -scale * y_top]]],
            colors=[[0, 0, 0]],
            radii=[width / 800],
        ),
        static=True,
    )
    rec.log(
        "band/ticks",
        rr.Points2D(
            np.r_[np.c_[xs, np.zeros_like(xs)], np.c_[np.zeros_like(ys), -scale * ys]],
            labels=[f"{x:g} m" for x in xs] + [f"{y:g} m" for y in ys],
            colors=[[0, 0, 0]],
            radii=[width / 300],
        ),
        static=True,
    )


def write_recording(
    path: str | Path,
    cases: list[CaseView],
    r_xy: np.ndarray,
    *,
    band: dict | None = None,
    recording_id: str | None = None,
    properties: dict | None = None,
    shape: Shape | None = None,
) -> Path:
    """Write ``cases`` into an .rrd file. band: {"grid": (G,) m, label: (G,) m} optional;
    recording_id: unique per run if None (``new_recording_id``); properties: name -> value
    (sensors, σ's, seed, …), the recording's properties ("setup" in rerun's recording panel);
    shape: the vehicle's picture (sizes from the MJCF; the default vehicle's if None).

    Every case runs on ``time`` from its own start; the world view offsets cases 25 m apart
    along y where they would overlap (every DSA maneuver starts at the origin). Next to the
    true vehicle, each label's estimate of repetition 0 drives a translucent vehicle of its
    colour, cleared where that filter diverged or lost its track."""
    import rerun as rr

    if shape is None:
        shape = default_vehicle().shape
    wheel_half = [shape.tyre_radius, shape.tyre_half_width, shape.tyre_radius]
    wheel_z = shape.tyre_radius  # wheel centres above the ground
    path = Path(path)
    rec = rr.RecordingStream("odobench", recording_id=recording_id or new_recording_id("odobench"))
    rec.save(path, default_blueprint=blueprint([c.name for c in cases], band=bool(band)))
    if properties:
        rec.send_property("setup", rr.AnyValues(**{k: _plain(v) for k, v in properties.items()}))
    for k, case in enumerate(cases):
        offset = np.array([0.0, 25.0 * k]) if len(cases) > 1 else np.zeros(2)
        time = rr.TimeColumn("time", duration=case.t)
        xy = case.truth[:, :2] + offset
        base = f"world/{case.name}"
        rec.log(
            f"{base}/reference",
            rr.LineStrips3D(
                [np.c_[xy, np.zeros(len(xy))]], colors=[COLOURS["truth"]], radii=[0.03]
            ),
            static=True,
        )
        _vehicle(rec, f"{base}/vehicle", time, xy, case.truth[:, 2], shape, [70, 120, 200, 255])
        for i, w in enumerate(WHEELS):
            wheel = f"{base}/vehicle/wheel_{w}"
            rec.log(
                wheel,
                rr.Boxes3D(half_sizes=[wheel_half], centers=[[0, 0, 0]], colors=[WHEEL_COLOURS[w]]),
                static=True,
            )
            rec.send_columns(
                wheel,
                indexes=[time],
                columns=rr.Transform3D.columns(
                    translation=np.tile([r_xy[i, 0], r_xy[i, 1], wheel_z], (len(case.t), 1)),
                    quaternion=_quat_z(case.steer[:, i]),
                ),
            )
        for label, poses in case.estimates.items():
            colour = COLOURS.get(label, OTHER)
            strips = [
                np.c_[
                    p[np.isfinite(p[:, 0]), :2] + offset, np.full(np.isfinite(p[:, 0]).sum(), 0.02)
                ]
                for p in poses
            ]
            rec.log(
                f"{base}/estimates/{label}",
                rr.LineStrips3D(strips, colors=[colour], radii=[0.01]),
                static=True,
            )
            first = poses[0]
            ok = np.isfinite(first).all(axis=1)
            if ok.any():
                n_ok = int(np.argmin(ok)) if not ok.all() else len(ok)  # blanked from loss on
                vehicle = f"{base}/estimated_{label}"
                t_ok = rr.TimeColumn("time", duration=case.t[:n_ok])
                _vehicle(
                    rec,
                    vehicle,
                    t_ok,
                    first[:n_ok, :2] + offset,
                    first[:n_ok, 2],
                    shape,
                    [*colour, 110],
                )
                if n_ok < len(ok):
                    rec.set_time("time", duration=float(case.t[n_ok]))
                    rec.log(vehicle, rr.Clear(recursive=True))
                    rec.reset_time()
            err_pos = np.hypot(*(first[:, :2] - case.truth[:, :2]).T)
            err_yaw = orientation_error_deg(first[:, 2], case.truth[:, 2])
            for sub, values, unit in (
                ("position_m", err_pos, "m"),
                ("orientation_deg", err_yaw, "°"),
            ):
                _series(
                    rec,
                    f"errors/{case.name}/{sub}/{label}",
                    time,
                    values,
                    colour,
                    f"{label}, repetition 0 ({unit})",
                )
        for kind, cols, unit in (
            ("wheel_speed", range(4), "m/s"),
            ("yaw_rate", [4], "rad/s"),
            ("steer", range(5, 9), "rad"),
        ):
            for c in cols:
                wheel = WHEELS[c if c < 4 else c - 5] if kind != "yaw_rate" else None
                sub = f"/{wheel}" if wheel else ""
                for source, data in (("ideal", case.ideal), ("measured", case.measured)):
                    colour = WHEEL_COLOURS[wheel] if wheel else COLOURS[source]
                    if wheel and source == "ideal":
                        colour = [v // 2 for v in colour]  # the ideal: darker and wider
                    _series(
                        rec,
                        f"signals/{case.name}/{kind}{sub}/{source}",
                        time,
                        data[:, c],
                        colour,
                        f"{wheel or kind} {source} ({unit})",
                        width=2.5 if source == "ideal" else 1.0,
                    )
    if band:
        _band(rec, band)
    rec.flush()
    rec.disconnect()
    return path


def _vehicle(rec, entity, time, xy, yaw, shape: Shape, colour) -> None:
    """A body box at entity, moved along (xy, yaw) on ``time``."""
    import rerun as rr

    rec.log(
        f"{entity}/body",
        rr.Boxes3D(
            half_sizes=[shape.body_half], centers=[[0, 0, shape.chassis_height]], colors=[colour]
        ),
        static=True,
    )
    rec.send_columns(
        entity,
        indexes=[time],
        columns=rr.Transform3D.columns(
            translation=np.c_[xy, np.zeros(len(xy))], quaternion=_quat_z(yaw)
        ),
    )


def _plain(value):
    """A property value rerun's AnyValues takes: numbers, strings or lists of them."""
    if isinstance(value, dict):
        return [
            f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}" for k, v in value.items()
        ]
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value
