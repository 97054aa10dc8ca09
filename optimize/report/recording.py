"""Rerun recordings of test cases: the world view (reference path, the vehicle with its wheels
turned, Monte-Carlo bundles before and after tuning), signals, errors and the 95th-quantile
band. Plain arrays in; every series is sent as whole columns (``send_columns``), never row by
row. rerun-sdk 0.41: quaternions are xyzw.
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from odobench.conventions import WHEELS
from odobench.optimize.tuning.metrics import orientation_error_deg
from odobench.sim.vehicle import Shape

COLOURS = {
    "truth": [20, 20, 20],
    "table1": [214, 39, 40],
    "tuned": [44, 160, 44],
    "ideal": [31, 119, 180],
    "measured": [255, 127, 14],
}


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


def _quat_z(yaw: np.ndarray) -> np.ndarray:
    """(T, 4) xyzw quaternions of rotations about z."""
    return np.stack([np.zeros_like(yaw), np.zeros_like(yaw), np.sin(yaw / 2), np.cos(yaw / 2)], 1)


def _series(rec, path: str, index, values: np.ndarray, colour, name: str) -> None:
    import rerun as rr

    rec.log(path, rr.SeriesLines(colors=[colour], names=[name], widths=[1.5]), static=True)
    rec.send_columns(path, indexes=[index], columns=rr.Scalars.columns(scalars=values))


def blueprint(case_names: list[str]):
    import rerun.blueprint as rrb

    first = case_names[0]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="world", name="world: reference, vehicle, estimates"),
            rrb.Vertical(
                rrb.TimeSeriesView(origin=f"signals/{first}/wheel_speed", name="wheel speeds"),
                rrb.TimeSeriesView(origin=f"signals/{first}/steer", name="steering angles"),
                rrb.TimeSeriesView(origin=f"signals/{first}/yaw_rate", name="yaw rate"),
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(origin=f"errors/{first}", name="errors against time"),
                rrb.TimeSeriesView(origin="band", name="95th-quantile error band"),
            ),
            column_shares=[2, 1, 1],
        ),
        collapse_panels=True,
    )


def write_recording(
    path: str | Path,
    cases: list[CaseView],
    r_xy: np.ndarray,
    *,
    band: dict | None = None,
    recording_id: str = "odobench",
    shape: Shape | None = None,
) -> Path:
    """Write ``cases`` into an .rrd file. band: {"grid": (G,) m, label: (G,) m} optional;
    shape: the vehicle's picture (sizes from the MJCF; the default vehicle's if None).

    Cases share one time axis, one after the other; the world view offsets them 25 m apart
    along y where they would overlap (every DSA maneuver starts at the origin)."""
    import rerun as rr

    if shape is None:
        from odobench.sim.drive import default_vehicle

        shape = default_vehicle().shape
    wheel_half = [shape.tyre_radius, shape.tyre_half_width, shape.tyre_radius]
    wheel_z = shape.tyre_radius  # wheel centres above the ground
    path = Path(path)
    rec = rr.RecordingStream("odobench", recording_id=recording_id)
    rec.save(path, default_blueprint=blueprint([c.name for c in cases]))
    t0 = 0.0
    for k, case in enumerate(cases):
        offset = np.array([0.0, 25.0 * k]) if len(cases) > 1 else np.zeros(2)
        time = rr.TimeColumn("time", duration=case.t + t0)
        t0 += case.t[-1] + 1.0
        xy = case.truth[:, :2] + offset
        base = f"world/{case.name}"
        rec.log(
            f"{base}/reference",
            rr.LineStrips3D(
                [np.c_[xy, np.zeros(len(xy))]], colors=[COLOURS["truth"]], radii=[0.03]
            ),
            static=True,
        )
        rec.log(
            f"{base}/vehicle/body",
            rr.Boxes3D(
                half_sizes=[shape.body_half],
                centers=[[0, 0, shape.chassis_height]],
                colors=[[70, 120, 200]],
            ),
            static=True,
        )
        rec.send_columns(
            f"{base}/vehicle",
            indexes=[time],
            columns=rr.Transform3D.columns(
                translation=np.c_[xy, np.zeros(len(xy))], quaternion=_quat_z(case.truth[:, 2])
            ),
        )
        for i, w in enumerate(WHEELS):
            wheel = f"{base}/vehicle/wheel_{w}"
            rec.log(
                wheel,
                rr.Boxes3D(half_sizes=[wheel_half], centers=[[0, 0, 0]], colors=[[30, 30, 30]]),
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
            strips = [
                np.c_[
                    p[np.isfinite(p[:, 0]), :2] + offset, np.full(np.isfinite(p[:, 0]).sum(), 0.02)
                ]
                for p in poses
            ]
            rec.log(
                f"{base}/estimates/{label}",
                rr.LineStrips3D(strips, colors=[COLOURS.get(label, [120, 120, 120])], radii=[0.01]),
                static=True,
            )
            err_pos = np.hypot(*(poses[0, :, :2] - case.truth[:, :2]).T)
            err_yaw = orientation_error_deg(poses[0, :, 2], case.truth[:, 2])
            colour = COLOURS.get(label, [120, 120, 120])
            _series(
                rec,
                f"errors/{case.name}/position_m/{label}",
                time,
                err_pos,
                colour,
                f"{label} position (m)",
            )
            _series(
                rec,
                f"errors/{case.name}/orientation_deg/{label}",
                time,
                err_yaw,
                colour,
                f"{label} yaw (°)",
            )
        for kind, cols in (("wheel_speed", range(4)), ("yaw_rate", [4]), ("steer", range(5, 9))):
            for c in cols:
                sub = "" if kind == "yaw_rate" else f"/{WHEELS[c if c < 4 else c - 5]}"
                for source, data in (("ideal", case.ideal), ("measured", case.measured)):
                    _series(
                        rec,
                        f"signals/{case.name}/{kind}{sub}/{source}",
                        time,
                        data[:, c],
                        COLOURS[source],
                        f"{kind}{sub} {source}",
                    )
    if band:
        grid = np.asarray(band["grid"])
        index = rr.TimeColumn("distance_mm", sequence=np.round(grid * 1000).astype(np.int64))
        for label, line in band.items():
            if label != "grid":
                _series(
                    rec,
                    f"band/{label}",
                    index,
                    np.asarray(line),
                    COLOURS.get(label, [120, 120, 120]),
                    f"95th-quantile position error, {label} (m)",
                )
    rec.flush()
    rec.disconnect()
    return path
