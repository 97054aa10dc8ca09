"""Bad inputs end in an OdobenchError that names the file, row or field and the valid range,
and leave nothing half-written: logs, geometry and marks files, Drive files and the cache."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.optimize.realdrive.reallog import read_geometry, read_log, read_marks, write_log
from odobench.sim.files import write_json_atomic
from odobench.sim.record import Drive

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples"
GEOMETRY = (EXAMPLE / "geometry.toml").read_text()
MARKS = """accuracy_m = 0.002
side = 1

[reference]
ref1 = [12.590783591984977, -1.3216939427261867]
ref2 = [15.420866848398678, -4.148463965520194]

[marks]
front_m = 2.25
rear_m = 2.25

[end]
front = [5.202163011671202, 3.010398644698075]
rear = [3.010398644698073, 5.202163011671204]
"""  # a consistent set: the marks 4.5 m apart


def good_log(tmp_path: Path) -> Path:
    t = np.arange(50) * 0.01
    return write_log(tmp_path / "log.csv", t, np.full((50, 9), 0.1), (0.0, 0.0, 0.0))


def edit_log(tmp_path: Path, edit) -> Path:
    path = good_log(tmp_path)
    data = path.read_bytes()
    path.write_bytes(edit(data))
    return path


def replace_line(data: bytes, k: int, new: bytes) -> bytes:
    lines = data.split(b"\n")
    lines[k] = new
    return b"\n".join(lines)


SAMPLE = b"0.05," + b",".join([b"0.1"] * 9)
LOG_CASES = {
    "wheel speed 1e300": (
        lambda d: replace_line(d, 8, b"0.05,1e300," + b",".join([b"0.1"] * 8)),
        r"row 9, column 'wheel_speed_fl': 1e\+300 m/s is outside ±20 m/s",
    ),
    "yaw rate 1e6": (
        lambda d: replace_line(d, 8, b"0.05,0.1,0.1,0.1,0.1,1e6,0.1,0.1,0.1,0.1"),
        r"column 'yaw_rate': 1e\+06 rad/s is outside ±5 rad/s",
    ),
    "steering in degrees as radians": (
        lambda d: replace_line(d, 8, b"0.05,0.1,0.1,0.1,0.1,0.1,45,0.1,0.1,0.1"),
        r"column 'steer_fl': 45 rad is outside ±1.74533 rad \(degrees given as radians\?\)",
    ),
    "start pose nan": (
        lambda d: replace_line(d, 0, b"# start_pose: nan 0 0"),
        r"row 1: start_pose must be finite",
    ),
    "not utf-8": (lambda d: d + b"\xff\xfe,1\n", r"not UTF-8 text"),
    "a 200 kB field": (lambda d: d + b"1" * 200_000 + b"\n", r"row \d+: field larger than"),
    "time unit min": (lambda d: d.replace(b"s,m/s", b"min,m/s", 1), r"unit 'min' not one of"),
    "nan sample": (
        lambda d: replace_line(d, 8, b"0.05,nan," + b",".join([b"0.1"] * 8)),
        r"row 9, column 'wheel_speed_fl': nan",
    ),
}


@pytest.mark.parametrize("case", LOG_CASES, ids=str)
def test_bad_log(tmp_path, case):
    edit, match = LOG_CASES[case]
    with pytest.raises(OdobenchError, match=match):
        read_log(edit_log(tmp_path, edit))


def test_bom_and_milliseconds_are_read(tmp_path):
    path = edit_log(tmp_path, lambda d: b"\xef\xbb\xbf" + d)
    assert read_log(path).measurements.shape == (50, 9)
    ms = good_log(tmp_path).read_text().splitlines()
    ms[2] = ms[2].replace("s,", "ms,", 1)
    ms[3:] = [",".join([repr(float(r.split(",")[0]) * 1000), *r.split(",")[1:]]) for r in ms[3:]]
    (tmp_path / "ms.csv").write_text("\n".join(ms) + "\n")
    np.testing.assert_allclose(np.diff(read_log(tmp_path / "ms.csv").t), 0.01)


GEOMETRY_CASES = {
    "in mm": (GEOMETRY.replace("[1.25, 0.8]", "[1250, 800]"), r"wheels.fl = \[1250, 800\] must be"),
    "swapped wheels": (
        GEOMETRY.replace("fl = [1.25, 0.8]", "fl = [1.25, -0.8]"),
        r"wheels.fl .* left of the COG",
    ),
    "tyre radius inf": (GEOMETRY.replace("0.32", "inf"), r"tyre_radius_m must be finite"),
    "tyre radius in mm": (GEOMETRY.replace("0.32", "320"), r"tyre_radius_m = 320 must lie in"),
    "one coordinate": (GEOMETRY.replace("[1.25, 0.8]", "[1.25]"), r"wheels.fl must be a list of 2"),
    "bool": (GEOMETRY.replace("0.32", "true"), r"tyre_radius_m must be a number"),
    "a 400-digit radius": (GEOMETRY.replace("0.32", "1" * 400), r"tyre_radius_m is too large"),
    "an unknown key": (GEOMETRY + "mass_kg = 1500\n", r"unknown 'mass_kg' in \[wheels\]"),
    "wheels not a table": (
        "tyre_radius_m = 0.32\nwheels = [1, 2]\n",
        r"wheels must be a table",
    ),
    "deep nesting": (GEOMETRY + "junk = " + "[" * 5000 + "]" * 5000 + "\n", r"geometry"),
}


@pytest.mark.parametrize("case", GEOMETRY_CASES, ids=str)
def test_bad_geometry(tmp_path, case):
    text, match = GEOMETRY_CASES[case]
    (tmp_path / "g.toml").write_text(text)
    with pytest.raises(OdobenchError, match=match):
        read_geometry(tmp_path / "g.toml")


MARKS_CASES = {
    "distance 1e200": (
        MARKS.replace("front = [5.202163011671202", "front = [1e200"),
        r"end.front distances .* must lie in \(0, 1000\] m",
    ),
    "negative accuracy": (
        MARKS.replace("accuracy_m = 0.002", "accuracy_m = -0.5"),
        r"accuracy_m = -0.5 must lie in \[0, 1\] m",
    ),
    "nan accuracy": (
        MARKS.replace("accuracy_m = 0.002", "accuracy_m = nan"),
        r"accuracy_m must be finite",
    ),
    "side 1.9": (MARKS.replace("side = 1", "side = 1.9"), r"side must be \+1 or -1, got 1.9"),
    "one distance": (
        MARKS.replace("front = [5.202163011671202, 3.010398644698075]", "front = [5.2]"),
        r"end.front must be a list of 2 numbers",
    ),
    "3-D reference": (
        MARKS.replace("ref1 = [12.590783591984977, -1.3216939427261867]", "ref1 = [1.0, 2.0, 3.0]"),
        r"reference.ref1 must be a list of 2 numbers",
    ),
    "a misspelt accuracy": (
        MARKS.replace("accuracy_m", "acuracy_m"),
        r"unknown 'acuracy_m' in the top level",
    ),
    "reference not a table": (
        'reference = "x"\n' + MARKS[MARKS.index("[marks]") :],
        r"reference must be a table",
    ),
    "distances that do not meet": (
        MARKS.replace("front = [5.202163011671202, 3.010398644698075]", "front = [0.5, 0.5]"),
        r"m.toml': \[end\] front, rear: .*triangle inequality",
    ),
}


@pytest.mark.parametrize("case", MARKS_CASES, ids=str)
def test_bad_marks(tmp_path, case):
    text, match = MARKS_CASES[case]
    (tmp_path / "m.toml").write_text(text)
    with pytest.raises(OdobenchError, match=match):
        read_marks(tmp_path / "m.toml")


def test_marks_spacing_must_match_the_offsets(tmp_path):
    from odobench.optimize.realdrive.reallog import measured_end_pose

    (tmp_path / "m.toml").write_text(MARKS.replace("front_m = 2.25", "front_m = 4.25"))
    with pytest.raises(OdobenchError, match=r"marks 4.500 m apart, but front_m \+ rear_m = 6.500"):
        measured_end_pose(read_marks(tmp_path / "m.toml"))


def test_realdrive_with_a_bad_sample_writes_nothing(tmp_path, odobench_cli):
    log = edit_log(tmp_path, lambda d: replace_line(d, 8, b"0.05,1e300," + b",".join([b"0.1"] * 8)))
    out = tmp_path / "out"
    r = odobench_cli("realdrive", log, "--sigmas", "table1", "--geometry", "model", "--out", out)
    assert r.returncode == 2, r.stderr
    assert "outside ±20 m/s" in r.stderr and "Traceback" not in r.stderr
    assert not out.exists() or not any(out.iterdir())


def test_json_never_holds_nan(tmp_path):
    with pytest.raises(OdobenchError, match="non-finite"):
        write_json_atomic(tmp_path / "r.json", {"end_x": float("nan")})
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("content", "match"),
    [(b"garbage", "not a Drive file"), (b"PK\x03\x04broken", "not a Drive file")],
)
def test_corrupt_drive_file(tmp_path, content, match):
    (tmp_path / "d.npz").write_bytes(content)
    with pytest.raises(OdobenchError, match=match):
        Drive.load(tmp_path / "d.npz")


def test_a_damaged_cache_file_is_rebuilt(tmp_path, vehicle):
    from odobench.sim.cache import cached_simulate
    from odobench.sim.library import maneuver_by_name

    maneuver = maneuver_by_name("spin")
    drive, hit = cached_simulate(maneuver, directory=tmp_path)
    assert not hit
    (path,) = tmp_path.glob("spin-*.npz")
    path.write_bytes(path.read_bytes()[:100])  # truncated
    with pytest.warns(UserWarning, match="rebuilding"):
        again, hit = cached_simulate(maneuver, directory=tmp_path)
    assert not hit
    np.testing.assert_array_equal(again.x, drive.x)
    assert Drive.load(path).name == "spin"


@pytest.mark.parametrize(
    ("column", "value", "match"),
    [("t", np.array([0.0, 0.0]), "t must increase"), ("x", np.array(["a", "b"]), "float array")],
)
def test_bad_drive_columns(drives, column, value, match):
    _, d = drives["spin"]
    cols = {f: getattr(d, f)[:2] for f in d.__dataclass_fields__ if f != "meta"}
    cols[column] = value
    with pytest.raises(OdobenchError, match=match):
        Drive(meta=d.meta, **cols)


SUBCOMMAND = {"make_datasets": "datasets", "compare_datasets": "compare"}  # script -> command


def command(name: str, *args, cwd=None) -> subprocess.CompletedProcess:
    """``python -m odobench COMMAND`` in its own process (where a second process is the point:
    locks)."""
    cmd = [sys.executable, "-m", "odobench", name, *map(str, args)]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=cwd)


def sigmas_file(tmp_path: Path, **override) -> Path:
    from odobench.estimator.noise import TABLE1, TUNED

    record = {"sigmas": {**dict(zip(TUNED, TABLE1.tuned().tolist(), strict=True)), **override}}
    path = tmp_path / "result.json"
    path.write_text(json.dumps(record))
    return path


CLI_CASES = {
    "seed beyond 32 bits": (
        lambda tmp: ("tune", "--sensors", "real-um7", "--dataset", "DSE", "--out", tmp / "o",
                     "--seed", 2**32),
        r"seed must be an integer in 0\.\.4294967295, got 4294967296",
    ),
    "a million particles": (
        lambda tmp: ("tune", "--sensors", "real-um7", "--dataset", "DSE", "--out", tmp / "o",
                     "--particles", 1_000_000),
        r"particles must be an integer in 1\.\.4096",
    ),
    "a million repetitions": (
        lambda tmp: ("validate", "--sensors", "real-um7", "--sigmas", "table1", "--dataset",
                     "DSA", "--reps", 1_000_000),
        r"reps .* GiB|reps must be",
    ),
    "out below a file": (
        lambda tmp: ("tune", "--sensors", "real-um7", "--dataset", "DSE", "--out",
                     tmp / "file" / "o"),
        r"--out: cannot write into",
    ),
    "export-tum below a file": (
        lambda tmp: ("validate", "--sensors", "real-um7", "--sigmas", "table1", "--dataset",
                     "DSA", "--export-tum", tmp / "file" / "tum"),
        r"--export-tum: cannot write into",
    ),
    "view into a missing folder": (
        lambda tmp: ("view", "--maneuver", "spin", "--sensors", "real-um7", "--save",
                     tmp / "missing" / "v.rrd"),
        r"--save: the folder .*missing' does not exist",
    ),
    "sigma 1e200": (
        lambda tmp: ("validate", "--sensors", "real-um7", "--dataset", "DSA", "--sigmas",
                     sigmas_file(tmp, sigma_v=1e200)),
        r"result.json': sigma_v = 1e\+200 must be finite and in \[1e-09, 1000\]",
    ),
    "sigma true": (
        lambda tmp: ("validate", "--sensors", "real-um7", "--dataset", "DSA", "--sigmas",
                     sigmas_file(tmp, sigma_steer=True)),
        r"sigma_steer = True is not a number",
    ),
    "empty sensors": (
        lambda tmp: ("simulate", "spin", "--out", tmp / "o", "--sensors", ""),
        r"--sensors: empty",
    ),
    "a 5000-digit sensor class": (
        lambda tmp: ("simulate", "spin", "--out", tmp / "o", "--sensors", f"W{'5' * 5000}-S2-G4"),
        r"sensor|class",
    ),
    "a class range to 10**10": (
        lambda tmp: ("sweep", "--out", tmp / "o", "--gyro", "1-10000000000"),
        r"--gyro: malformed class list",
    ),
    "a cache that is a file": (
        lambda tmp: ("tune", "--sensors", "real-um7", "--dataset", "DSE", "--out", tmp / "o",
                     "--cache", tmp / "file"),
        r"--cache .*is not a directory",
    ),
    "more repetitions than the limit": (
        lambda tmp: ("simulate", "spin", "--out", tmp / "o", "--sensors", "W5-S2-G4", "--reps",
                     1001),
        r"--reps must be an integer in 1\.\.1000",
    ),
    "repetitions without sensors": (
        lambda tmp: ("simulate", "spin", "--out", tmp / "o", "--reps", 5),
        r"give --sensors too",
    ),
    "validate --reps 0 before loading data": (
        lambda tmp: ("validate", "--sensors", "real-um7", "--sigmas", "table1", "--dataset", "DSA",
                     "--reps", 0, "--cache", tmp / "cache"),
        r"--reps must be an integer in 1\.\.1000, got 0",
    ),
    "a σ file holding a list": (
        lambda tmp: ("validate", "--sensors", "real-um7", "--dataset", "DSA", "--sigmas",
                     _write(tmp / "l.json", "[1, 2, 3]")),
        r'needs an object "sigmas"',
    ),
    "a σ file nested 100 000 deep": (
        lambda tmp: ("validate", "--sensors", "real-um7", "--dataset", "DSA", "--sigmas",
                     _write(tmp / "d.json", "[" * 100_000 + "]" * 100_000)),
        r"not a tune result.json",
    ),
    "a σ of 400 digits": (
        lambda tmp: ("validate", "--sensors", "real-um7", "--dataset", "DSA", "--sigmas",
                     sigmas_file(tmp, sigma_v=10**400)),
        r"result.json': sigma_v = 10{39}… must be finite and in \[1e-09, 1000\]",
    ),
    "a nested out whose command fails": (
        lambda tmp: ("simulate", "nope", "--out", tmp / "a" / "b" / "c"),
        r"unknown name 'nope'",
    ),
    "an argparse error is one line": (
        lambda tmp: ("simulate", "spin", "--out", tmp / "o", "--seed", "1.5"),
        r"^error: odobench simulate: argument --seed: invalid int value: '1.5' \(see --help\)\n$",
    ),
}  # fmt: skip


@pytest.mark.parametrize("case", CLI_CASES, ids=str)
def test_bad_command_line_fails_fast_and_writes_nothing(tmp_path, case, odobench_cli):
    make_args, match = CLI_CASES[case]
    (tmp_path / "file").write_text("not a directory")
    name, *args = make_args(tmp_path)
    before = sorted(p.name for p in tmp_path.iterdir())
    r = odobench_cli(SUBCOMMAND.get(name, name), *args)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert re.search(match, r.stderr), r.stderr
    assert "Traceback" not in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written


def test_a_run_directory_has_one_writer(tmp_path):
    from odobench.sim.files import claim_directory, release_directory

    out = tmp_path / "busy"
    claim_directory(out)
    try:
        r = command("simulate", "spin", "--out", out)
        assert r.returncode == 2 and "in use by another odobench run" in r.stderr
        assert not any(out.iterdir())
    finally:
        release_directory(out)
    assert command("simulate", "spin", "--out", out).returncode == 0


def test_a_log_with_two_time_columns(tmp_path):
    path = good_log(tmp_path)
    lines = path.read_text().splitlines()
    lines[1] += ",t"
    lines[2] += ",s"
    lines[3:] = [row + ",0" for row in lines[3:]]
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(OdobenchError, match=r"column 't' appears twice"):
        read_log(path)


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path
