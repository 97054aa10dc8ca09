"""What a person sees: the rerun recording read back, the demo end to end with its per-case
table, figures that mark what they clip, TUM export."""

import json
import re
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
import rerun.chunk

from odobench.estimator.noise import TABLE1
from odobench.optimize.report.plots import bundle_frame, clip_band, clip_tracks
from odobench.optimize.report.recording import WHEEL_COLOURS, layout
from odobench.optimize.report.tum import read_lost, read_tum, sigmas_label, tum_path, write_tum
from odobench.optimize.studies.views import case_rows, export_tum
from odobench.optimize.tuning.evaluation import Evaluator
from odobench.optimize.tuning.metrics import PENALTY_M, pose_errors
from odobench.sim.figures import pyplot
from odobench.sim.sensors.config import SensorConfig

ROOT = Path(__file__).resolve().parents[2]


def read_columns(path: Path, store=None) -> dict:
    """entity path -> {column name: values} over all chunks of the recording (or of
    ``store``, e.g. the blueprint's)."""
    out: dict = {}
    for chunk in rerun.chunk.RrdReader(path).stream(store=store):
        batch = chunk.to_record_batch()
        entity = out.setdefault(chunk.entity_path, {})
        for name, column in zip(batch.schema.names, batch.columns, strict=True):
            if pa.types.is_temporal(column.type):  # ns durations, times: keep integers
                column = column.cast(pa.int64())
            entity.setdefault(name, []).extend(column.to_pylist())
    return out


def read_blueprint(path: Path) -> tuple[list[str], dict]:
    """The blueprint saved with the recording: its containers' names and, per view, its
    (class, origin)."""
    reader = rerun.chunk.RrdReader(path)
    [store] = reader.blueprints()
    data = read_columns(path, store)
    names = [n for e in data.values() for n in e.get("ContainerBlueprint:display_name", [])]
    views = {
        e: (v["ViewBlueprint:class_identifier"][0][0], v["ViewBlueprint:space_origin"][0][0])
        for e, v in data.items()
        if "ViewBlueprint:space_origin" in v
    }
    return [n[0] for n in names if n], views


def test_view_recording_reads_back(tmp_path, drive_cache, datasets, odobench_cli):
    rrd = tmp_path / "crab.rrd"
    r = odobench_cli(
        "view",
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
        "--world",
        "ideal",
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
    # the estimated vehicle moves beside the true one, on the same timeline
    estimated = data[f"{base}/estimated_table1"]
    assert estimated["time"] == vehicle["time"][: len(estimated["time"])]
    assert f"{base}/estimated_table1/body" in data
    # a colour per wheel, signals and errors with units in their names
    colours = {
        w: data[f"/signals/crab-right-2m/wheel_speed/{w}/measured"]["SeriesLines:colors"][0][0]
        for w in WHEEL_COLOURS
    }
    assert len(set(colours.values())) == 4
    names = [
        data[f"/errors/crab-right-2m/{e}/table1"]["SeriesLines:names"][0][0]
        for e in ("position_m", "orientation_deg")
    ]
    assert names[0].endswith("(m)") and names[1].endswith("(°)")
    # every series is on "time": no other timeline left to empty the views
    timelines = {c for e in data.values() for c in e if c in ("time", "distance_mm")}
    assert timelines == {"time"}
    band = data["/band/table1"]
    assert "time" not in band and len(band["LineStrips2D:strips"][0][0]) > 10  # static
    # recording properties and a recording id of this run
    setup = data["/__properties/setup"]
    assert (setup["sensors"], setup["seed"], setup["reps"]) == ([["real-um7"]], [[0]], [[3]])
    assert len(setup["sigmas_table1"][0]) == 7 and "tuned" not in str(setup)
    [store] = rerun.chunk.RrdReader(rrd).recordings()
    assert store.recording_id.startswith("view-crab-right-2m-")
    # the blueprint: a tab per case, and every view's origin holds logged entities
    tabs, views = read_blueprint(rrd)
    assert "all cases" in tabs and "crab-right-2m" in tabs
    planned = {p.origin for _, cols in layout(["crab-right-2m"]) for col in cols for p in col}
    assert {origin for _, origin in views.values()} == planned
    for origin in planned:
        assert any(e == f"/{origin}" or e.startswith(f"/{origin}/") for e in data), origin
    assert {kind for kind, _ in views.values()} == {"3D", "2D", "TimeSeries"}


def test_demo_quick_end_to_end(tmp_path, drive_cache, datasets, odobench_cli):
    out = tmp_path / "demo"
    r = odobench_cli("demo", "--out", out, "--quick", "--cache", drive_cache, "--export-tum")
    assert r.returncode == 0, r.stderr
    report = (out / "report.md").read_text()
    linked = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", report)
    assert len(linked) >= 6
    for name in linked:
        assert (out / name).stat().st_size > 10000, name
    result = json.loads((out / "result.json").read_text())
    assert result["format_version"] == 1
    # every number says which noise it was computed on
    assert result["tuning"]["noise"] == "tuning" and result["validation"]["noise"] == "validation"
    validated = result["validation"]["datasets"]
    for on in ("DSA", "DSE"):
        for label in ("table1", "tuned"):
            assert np.isfinite(validated[on]["criteria"][label]["e_rp"])
            for name in ("pos_m", "yaw_deg"):
                for stat in ("mean", "median", "p95"):
                    e = validated[on]["end_errors"][label][name][stat]
                    assert 0 <= e["lo"] <= e["value"] <= e["hi"]
            # the end errors' mean is the criteria's (the same series)
            mean = validated[on]["end_errors"][label]["pos_m"]["mean"]["value"]
            assert mean == pytest.approx(validated[on]["criteria"][label]["end_pos_mean_m"])
    tuning = result["tuning"]
    assert tuning["criterion_after"]["e_rp"] <= tuning["criterion_before"]["e_rp"]
    assert result["sigmas"] == tuning["sigmas"]
    assert (out / "demo.rrd").stat().st_size > 100000
    tum = out / "tum"  # --export-tum without DIR: under --out
    assert len(list(tum.glob("*.reference.tum"))) == 35
    for label in ("table1", "tuned"):  # every repetition (QUICK: 2)
        assert len(list(tum.glob(f"*.rep0[01].{label}.tum"))) == 70
    assert "TUM: 175 TUM files" in r.stdout
    # lost filters and consistency next to their χ² expectations
    for on in ("DSA", "DSE"):
        for label in ("table1", "tuned"):
            row = validated[on]["criteria"][label]
            assert 0 <= row["lost_share"] <= 1 and row["nis_mean"] > 0 and row["nees_mean"] > 0
    assert "χ²: 9" in report and "χ²: 3" in report  # each beside its expectation
    # the per-case tables name every test case, worst (tuned mean end error) first
    for on, n in (("DSA", 35), ("DSE", len(datasets["DSE"].cases))):
        rows = validated[on]["cases"]["tuned"]
        assert len(rows) == n == len(validated[on]["cases"]["table1"])
        worst = max(rows, key=lambda r: r["end_pos_mean_m"])
        section = report.split(f"## Per test case on {on}")[1]
        first_row = next(
            line
            for line in section.splitlines()
            if line.startswith("| ") and "---" not in line and "test case" not in line
        )
        assert first_row.startswith(f"| {worst['case']} |")
        assert all(f"| {r['case']} |" in section for r in rows)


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


def test_tum_marks_the_lost_tail_of_a_diverged_filter(tmp_path):
    t = np.arange(5.0)
    x = np.array([0, 1, 2, np.nan, np.nan])
    path = write_tum(tmp_path / "b.tum", t, x, x, x)
    back = read_tum(path)
    assert len(back[0]) == 3
    assert read_lost(path) == 3.0
    assert "# lost from t = 3 s: 2 of 5 poses not written" in path.read_text()
    assert read_lost(write_tum(tmp_path / "c.tum", t, t, t, t)) is None
    lost_at_once = write_tum(tmp_path / "d.tum", t, x * np.nan, x, x)  # nothing to write
    assert len(read_tum(lost_at_once)[0]) == 0 and read_lost(lost_at_once) == 0.0


def test_tum_names_and_labels(tmp_path):
    assert tum_path(tmp_path, "DSE-03", "tuned", 7).name == "DSE-03.rep07.tuned.tum"
    assert tum_path(tmp_path, "DSE-03", "tuned").name == "DSE-03.reference.tum"
    assert (sigmas_label("table1"), sigmas_label("TABLE1")) == ("table1", "table1")
    assert sigmas_label("runs/tune/result.json") == "tuned"


def test_export_tum_writes_every_repetition_and_counts_lost_tails(tmp_path, scored):
    ev, _ = scored
    poses = ev.tracks(TABLE1.tuned()[None])[0]  # (K, T_max, 3), K = 3 cases × 3 reps
    poses[4, 50:] = np.nan  # case 1, repetition 1 lost at its 51st pose
    exported = export_tum(tmp_path, ev, {"tuned": poses})
    assert len(exported.files) == 3 * (1 + 3)
    name = ev.cases[1].name
    assert exported.lost == {f"{name}.rep01.tuned.tum": ev.cases[1].t[50]}
    back = read_tum(tmp_path / f"{name}.rep01.tuned.tum")
    np.testing.assert_allclose(back[1], poses[4, :50, 0], atol=1e-12, rtol=0)
    assert read_lost(tmp_path / f"{name}.rep01.tuned.tum") == pytest.approx(ev.cases[1].t[50])
    whole = read_tum(tmp_path / f"{name}.rep02.tuned.tum")
    assert len(whole[0]) == len(ev.cases[1].t)


@pytest.mark.parametrize("args", [("--maneuver", "nope"), ("--dataset", "DSX")])
def test_view_refuses_unknown_cases(tmp_path, args, odobench_cli):
    r = odobench_cli("view", *args, "--sensors", "real-um7", "--save", tmp_path / "x.rrd")
    assert r.returncode == 2 and "error:" in r.stderr
    assert not (tmp_path / "x.rrd").exists()


def test_view_lists_the_valid_names_on_a_typo(tmp_path, drive_cache, datasets, odobench_cli):
    r = odobench_cli(
        "view",
        "--maneuver",
        "crab-rigth-2m",
        "--sensors",
        "real-um7",
        "--save",
        tmp_path / "x.rrd",
        "--cache",
        drive_cache,
    )
    assert r.returncode == 2
    assert "did you mean crab-right-2m" in r.stderr
    assert "reference maneuvers: straight" in r.stderr and "DSE segments: DSE-" in r.stderr


@pytest.fixture(scope="module")
def scored(datasets, vehicle):
    cases = datasets["DSA"].cases[:3]
    ev = Evaluator(
        cases,
        SensorConfig.parse("real-um7"),
        reps=3,
        seed=0,
        purpose="validate",
        r_xy=vehicle.geometry.r_xy,
    )
    return ev, ev.evaluate_sigmas(TABLE1.tuned())


def test_case_rows_are_the_end_errors_of_each_case(scored):
    ev, evaluation = scored
    rows = case_rows(ev, evaluation)
    assert [r.case for r in rows] == [d.name for d in ev.cases]
    for c, r in enumerate(rows):
        drive = ev.cases[c]
        end = evaluation.poses[0, c * 3 : (c + 1) * 3, -1]
        truth = (drive.x[-1], drive.y[-1], drive.yaw[-1])
        pos, yaw = pose_errors(end, np.array(truth))
        assert (r.end_pos_mean_m, r.end_pos_max_m) == (pos.mean(), pos.max())
        assert (r.end_yaw_mean_deg, r.end_yaw_max_deg) == (yaw.mean(), yaw.max())
        assert r.reps == 3 and r.lost == 0
    # equal repetitions: the mean over the cases is the criteria's mean end error
    assert np.mean([r.end_pos_mean_m for r in rows]) == pytest.approx(
        evaluation.criteria.end_pos_mean_m[0], rel=1e-12
    )


def test_a_diverged_repetition_is_counted_at_the_penalty(scored):
    ev, evaluation = scored
    poses = evaluation.poses.copy()
    poses[0, 4, -5:] = np.nan  # case 1, repetition 1: a filter that diverged near its end
    rows = case_rows(ev, type(evaluation)(**{**evaluation.__dict__, "poses": poses}))
    assert [r.lost for r in rows] == [0, 1, 0]
    assert rows[1].end_pos_max_m == PENALTY_M


def test_error_band_marks_and_counts_curves_above_its_top():
    plt = pyplot()
    fig, ax = plt.subplots()
    grid = np.linspace(0.0, 10.0, 41)
    curves = np.stack([grid * 0.01, grid * 0.02, np.where(grid > 6.0, 1e9, grid * 0.03)])
    curves[1, 30:] = np.nan  # a case that ends before the grid does
    clip_band(ax, grid, curves, top=0.5)
    [marker] = [line for line in ax.get_lines() if line.get_marker() == "^"]
    np.testing.assert_array_equal(marker.get_xdata(), [grid[np.argmax(grid > 6.0)]])
    np.testing.assert_array_equal(marker.get_ydata(), [0.5])
    assert marker.get_label().startswith("1 of 3 curves above the top (max 1e+09")
    assert max(np.nanmax(line.get_ydata()) for line in ax.get_lines()) == 0.5
    plt.close(fig)


def test_bundle_frame_marks_tracks_that_leave_it_or_diverge():
    plt = pyplot()
    fig, ax = plt.subplots()
    x = np.linspace(0.0, 6.0, 61)
    reference = np.stack([x, np.zeros_like(x)], axis=1)
    frame = bundle_frame(reference[:, 0], reference[:, 1])  # 2 m margin
    np.testing.assert_allclose(frame, [[-2.0, -2.0], [8.0, 2.0]])
    stays = reference + np.array([0.0, 0.5])
    leaves = reference * [1.0, 0.0] + np.stack([np.zeros_like(x), x], axis=1)  # y = x
    diverges = reference.copy()
    diverges[40:] = np.nan
    note = clip_tracks(ax, np.stack([stays, leaves, diverges]), frame, "tab:green", "tuned")
    assert note == "tuned: 1 of 3 leave the frame (×), 1 of 3 lost or diverged (■)"
    [exit_mark] = [line for line in ax.get_lines() if line.get_marker() == "x"]
    assert (exit_mark.get_xdata()[0], exit_mark.get_ydata()[0]) == pytest.approx((2.1, 2.0))
    [last] = [line for line in ax.get_lines() if line.get_marker() == "s"]
    assert last.get_xdata()[0] == pytest.approx(x[39])
    assert clip_tracks(ax, stays[None], frame, "k", "Table 1") == ""
    plt.close(fig)
