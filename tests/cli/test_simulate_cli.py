"""`odobench simulate` end to end: files, JSON summary, and errors that write nothing;
``python -m odobench`` and the console command as real processes."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def run(odobench_cli):
    return lambda *args: odobench_cli("simulate", *args)


@pytest.mark.parametrize(
    "command",
    [
        [sys.executable, "-m", "odobench", "simulate"],
        [str(Path(sys.executable).with_name("odobench")), "simulate"],
    ],
    ids=["python -m odobench", "console command"],
)
def test_the_script_and_the_console_command_run_in_their_own_process(tmp_path, command):
    r = subprocess.run(
        [*command, "spin", "--out", str(tmp_path / "sim"), "--json"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["maneuvers"][0]["maneuver"] == "spin"
    bad = subprocess.run(
        [*command, "nope", "--out", str(tmp_path / "x")], capture_output=True, text=True
    )
    assert bad.returncode == 2 and bad.stderr.startswith("error: ") and "nope" in bad.stderr


def test_writes_drives_and_prints_json(tmp_path, run):
    out = tmp_path / "sim"
    r = run("straight", "spin", "--out", out, "--json")
    assert r.returncode == 0, r.stderr
    printed = json.loads(r.stdout)
    assert {k: printed[k] for k in ("format_version", "sensors", "seed", "reps")} == {
        "format_version": 1,
        "sensors": None,
        "seed": None,
        "reps": None,
    }
    rows = printed["maneuvers"]
    assert [row["maneuver"] for row in rows] == ["straight", "spin"]
    keys = {"maneuver", "distance_m", "duration_s", "end_x", "end_y", "end_yaw", "realtime_factor"}
    assert all(set(row) == keys for row in rows)
    assert rows[0]["end_x"] == pytest.approx(10, rel=0.02)
    assert rows[1]["end_yaw"] == pytest.approx(np.pi, abs=np.radians(2))
    assert sorted(p.name for p in out.iterdir()) == ["spin.npz", "straight.npz"]


@pytest.mark.parametrize("args", [("straight", "nope"), ("--help-me",)])
def test_bad_names_write_nothing(tmp_path, args, run):
    out = tmp_path / "sim"
    r = run(*args, "--out", out)
    assert r.returncode != 0
    assert not out.exists()


def test_unknown_name_is_named_in_the_error(tmp_path, run):
    r = run("nope", "--out", tmp_path / "sim")
    assert "unknown name 'nope'" in r.stderr


def test_output_that_is_a_file_is_refused(tmp_path, run):
    target = tmp_path / "file"
    target.write_text("keep me")
    r = run("straight", "--out", target)
    assert r.returncode == 2
    assert "not a directory" in r.stderr
    assert target.read_text() == "keep me"


def test_sensors_write_measurements_next_to_the_drive(tmp_path, run):
    out = tmp_path / "sim"
    r = run("spin", "--out", out, "--sensors", "W5-S2-G4", "--reps", "3", "--seed", "4")
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["spin.W5-S2-G4.meas.npz", "spin.npz"]
    with np.load(out / "spin.W5-S2-G4.meas.npz") as f:
        assert f["meas_yaw_rate"].shape == (3, len(f["t"]))
        assert json.loads(str(f["meta"]))["seed"] == 4


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--sensors", "W9-S1-G1"), "wheel class"),
        (("--sensors", "W5-S2-G4", "--reps", "0"), "reps"),
    ],
)
def test_bad_sensor_options_write_nothing(tmp_path, args, message, run):
    out = tmp_path / "sim"
    r = run("spin", "--out", out, *args)
    assert r.returncode == 2 and message in r.stderr
    assert not out.exists()


EXAMPLE = ROOT / "examples" / "spin-reverse-crab.toml"


def test_maneuver_file_writes_its_drive(tmp_path, run):
    out = tmp_path / "sim"
    r = run("--maneuver-file", EXAMPLE, "straight", "--out", out, "--json")
    assert r.returncode == 0, r.stderr
    rows = json.loads(r.stdout)["maneuvers"]
    assert [row["maneuver"] for row in rows] == ["straight", "spin-reverse-crab"]
    assert sorted(p.name for p in out.iterdir()) == ["spin-reverse-crab.npz", "straight.npz"]
    with np.load(out / "spin-reverse-crab.npz") as f:
        steps = json.loads(str(f["meta"]))["maneuver_definition"]["steps"]
    assert [next(iter(s)) for s in steps] == ["stop", "hold"] * 3 + ["stop"]


def test_bad_maneuver_file_names_step_and_field_and_writes_nothing(tmp_path, run):
    bad = tmp_path / "bad.toml"
    bad.write_text(EXAMPLE.read_text().replace("beta_deg = 90.0", "beta_deg = 95.0"))
    out = tmp_path / "sim"
    r = run("straight", "--maneuver-file", bad, "--out", out)
    assert r.returncode == 2
    assert f"maneuver file '{bad}': step 6 (hold): beta_deg = 95 is out of range" in r.stderr
    assert not out.exists()


def test_a_maneuver_file_named_like_a_reference_maneuver_is_refused(tmp_path, run):
    twin = tmp_path / "twin.toml"
    twin.write_text(EXAMPLE.read_text().replace('"spin-reverse-crab"', '"spin"'))
    r = run("spin", "--maneuver-file", twin, "--out", tmp_path / "sim")
    assert r.returncode == 2 and "given twice" in r.stderr
    assert not (tmp_path / "sim").exists()
