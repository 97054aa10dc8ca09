"""What a person sees: the rerun recording read back, the demo end to end, TUM export."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
import rerun.chunk

from optimize.tum import read_tum, write_tum

ROOT = Path(__file__).resolve().parents[1]


def script(name, *args):
    return subprocess.run(
        [sys.executable, str(ROOT / "scripts" / name), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=900,
    )


def read_columns(path: Path) -> dict:
    """entity path -> {column name: values} over all chunks of the recording."""
    out: dict = {}
    for chunk in rerun.chunk.RrdReader(path).stream():
        batch = chunk.to_record_batch()
        entity = out.setdefault(chunk.entity_path, {})
        for name, column in zip(batch.schema.names, batch.columns, strict=True):
            if pa.types.is_duration(column.type):  # ns durations: keep them as integers
                column = column.cast(pa.int64())
            entity.setdefault(name, []).extend(column.to_pylist())
    return out


def test_view_recording_reads_back(tmp_path, drive_cache, datasets):
    rrd = tmp_path / "crab.rrd"
    r = script(
        "view.py",
        "--maneuver",
        "crab-right-2m",
        "--sensors",
        "real-um7",
        "--reps",
        3,
        "--save",
        rrd,
        "--cache",
        drive_cache,
    )
    assert r.returncode == 0, r.stderr
    data = read_columns(rrd)
    drive = next(d for d in datasets["DSA"].cases if d.name == "crab-right-2m")
    n = len(drive.t)
    base = "/world/crab-right-2m"
    for entity in (
        f"{base}/reference",
        f"{base}/vehicle",
        f"{base}/vehicle/wheel_fl",
        f"{base}/estimates/table1",
        "/signals/crab-right-2m/yaw_rate/ideal",
        "/errors/crab-right-2m/position_m/table1",
        "/band/table1",
    ):
        assert entity in data, entity
    vehicle = data[f"{base}/vehicle"]
    assert len(vehicle["time"]) == n
    np.testing.assert_allclose(
        np.array(vehicle["Transform3D:translation"])[:, 0, :2], np.c_[drive.x, drive.y], atol=1e-5
    )  # float32 in rerun
    ideal = data["/signals/crab-right-2m/yaw_rate/ideal"]
    assert len(ideal["time"]) == n
    np.testing.assert_array_equal(np.array(ideal["Scalars:scalars"])[:, 0], drive.yaw_rate)
    steer = data[f"{base}/vehicle/wheel_fl"]["Transform3D:quaternion"]
    np.testing.assert_allclose(
        2 * np.arctan2(np.array(steer)[:, 0, 2], np.array(steer)[:, 0, 3]),
        drive.steer[:, 0],
        atol=1e-6,
    )
    assert len(data[f"{base}/estimates/table1"]["LineStrips3D:strips"][0]) == 3  # one per rep


def test_demo_quick_end_to_end(tmp_path, drive_cache, datasets):
    out = tmp_path / "demo"
    r = script(
        "demo.py", "--out", out, "--quick", "--export-tum", tmp_path / "tum", "--cache", drive_cache
    )
    assert r.returncode == 0, r.stderr
    report = (out / "report.md").read_text()
    linked = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", report)
    assert len(linked) >= 6
    for name in linked:
        assert (out / name).stat().st_size > 10000, name
    result = json.loads((out / "result.json").read_text())
    for on in ("DSA", "DSE"):
        for label in ("table1", "tuned"):
            assert np.isfinite(result["validation"][on][label]["e_rp"])
    assert result["criterion_after"]["e_rp"] <= result["criterion_before"]["e_rp"]
    assert (out / "demo.rrd").stat().st_size > 100000
    assert len(list((tmp_path / "tum").glob("*.reference.tum"))) == 35


def test_tum_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    t = np.arange(500) * 0.01
    x, y = np.cumsum(rng.normal(size=(2, 500)), axis=1)
    yaw = np.cumsum(rng.normal(0, 0.05, 500))
    back = read_tum(write_tum(tmp_path / "a.tum", t, x, y, yaw))
    for a, b in zip((t, x, y), back[:3], strict=True):
        np.testing.assert_allclose(b, a, atol=1e-9, rtol=0)
    np.testing.assert_allclose(np.unwrap(back[3]) - (yaw[0] - back[3][0]), yaw, atol=1e-9)
    lines = (tmp_path / "a.tum").read_text().splitlines()
    assert lines[0].startswith("#") and len(lines[1].split()) == 8


def test_tum_drops_the_nan_tail_of_a_diverged_filter(tmp_path):
    t = np.arange(5.0)
    x = np.array([0, 1, 2, np.nan, np.nan])
    back = read_tum(write_tum(tmp_path / "b.tum", t, x, x, x))
    assert len(back[0]) == 3


@pytest.mark.parametrize("args", [("--maneuver", "nope"), ("--dataset", "DSX")])
def test_view_refuses_unknown_cases(tmp_path, args):
    r = script("view.py", *args, "--sensors", "real-um7", "--save", tmp_path / "x.rrd")
    assert r.returncode == 2 and "error:" in r.stderr
    assert not (tmp_path / "x.rrd").exists()
