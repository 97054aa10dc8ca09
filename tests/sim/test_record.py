"""The Drive file: named columns readable with numpy alone, metadata, exact round trip."""

import dataclasses
import json

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.sim.record import FORMAT_VERSION, Drive

EXPECTED_COLUMNS = {"t", "x", "y", "yaw", "v", "beta", "omega", "dist", "yaw_rate"} | {
    f"{q}_{w}"
    for q in (
        "eps",
        "steer",
        "steer_deflection",
        "wheel_angle",
        "wheel_speed",
        "slip_angle",
        "slip_ratio",
    )
    for w in ("fl", "fr", "rl", "rr")
}


def test_file_has_the_documented_columns_and_metadata(drives, tmp_path):
    _, d = drives["circle"]
    path = d.save(tmp_path / "circle.npz")
    with np.load(path) as f:  # plain numpy, no pickle
        assert set(f.files) == EXPECTED_COLUMNS | {"meta"}
        assert all(f[c].shape == (len(d.t),) and f[c].dtype == np.float64 for c in EXPECTED_COLUMNS)
        meta = json.loads(str(f["meta"]))
    assert meta["maneuver"] == "circle"
    assert meta["physics_step"] == pytest.approx(0.005)
    assert meta["sample_time"] == pytest.approx(0.01)
    assert len(meta["model_hash"]) == 16
    assert {"mujoco", "numpy", "odobench"} <= set(meta["versions"])
    assert meta["maneuver_definition"]["steps"]


def test_round_trip_is_exact(drives, tmp_path):
    _, d = drives["spin"]
    back = Drive.load(d.save(tmp_path / "spin.npz"))
    assert back.meta == d.meta
    for name, col in d.columns().items():
        np.testing.assert_array_equal(back.columns()[name], col)


def test_missing_file_and_column(drives, tmp_path):
    with pytest.raises(OdobenchError, match="no such file"):
        Drive.load(tmp_path / "nothing.npz")
    _, d = drives["spin"]
    cols = d.columns()
    del cols["yaw_rate"]
    np.savez(tmp_path / "broken.npz", meta=np.array(json.dumps({})), **cols)
    with pytest.raises(OdobenchError):
        Drive.load(tmp_path / "broken.npz")


def test_non_finite_column_is_refused(drives):
    _, d = drives["spin"]
    x = d.x.copy()
    x[3] = np.nan
    with pytest.raises(OdobenchError, match="'x'"):
        Drive(**{**{f: getattr(d, f) for f in d.__dataclass_fields__}, "x": x})


def test_segment_keeps_the_wheel_angles_before_it_through_the_file(drives, tmp_path):
    _, d = drives["circle"]
    seg = d.segment(500, 1500, "circle-cut")
    assert seg.meta.wheel_angle_before == tuple(d.wheel_angle[499])
    back = Drive.load(seg.save(tmp_path / "circle-cut.npz"))
    assert back.meta == seg.meta
    # a cut at the first row of a cut keeps the angles before that one
    assert seg.segment(0, 100, "again").meta.wheel_angle_before == seg.meta.wheel_angle_before
    assert d.segment(0, 100, "head").meta.wheel_angle_before is None


def test_older_format_and_bad_angles_are_refused(drives, tmp_path):
    _, d = drives["spin"]
    meta = {**dataclasses.asdict(d.meta), "format_version": 1}
    del meta["wheel_angle_before"]
    np.savez(tmp_path / "old.npz", meta=np.array(json.dumps(meta)), **d.columns())
    with pytest.raises(OdobenchError, match=f"format_version 1, expected {FORMAT_VERSION}"):
        Drive.load(tmp_path / "old.npz")
    with pytest.raises(OdobenchError, match="wheel_angle_before"):
        dataclasses.replace(d.meta, wheel_angle_before=(0.0, 1.0))
