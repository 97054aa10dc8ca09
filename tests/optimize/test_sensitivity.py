"""The sensitivity report: the paper's findings on tables with known answers, the seed band,
the cheapest classes, and the command end to end on a tiny real sweep."""

import csv
import json
from dataclasses import replace

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.optimize.report.claims import INCONCLUSIVE, NOT_REPRODUCED, REPRODUCED
from odobench.optimize.report.sensitivity import (
    PARTLY,
    PENDING,
    SeedBand,
    chance_beyond,
    cheapest,
    cheapest_table,
    class_steps,
    class_steps_table,
    dsa_worse_on_dse,
    dse_as_good_on_dsa,
    gyro_dominates,
    missed_above,
    paper_findings,
    seed_band,
    standing_out,
    tuning_can_hurt_poor_gyros,
    variance_shares,
    wheel_stops_mattering,
)
from odobench.optimize.studies import sensitivity as study
from odobench.optimize.studies.probes import explanations
from odobench.optimize.tuning.sweep_rows import SweepRow


def row(w, s, g, tuned_on, on, e_rp, e_rtheta=None) -> SweepRow:
    """A sweep row with the two metrics the findings read (the other criteria 0)."""
    criteria = dict.fromkeys(("end_pos_mean_m", "end_pos_p95_m", "end_yaw_mean_deg"), 0.0)
    criteria |= dict.fromkeys(("end_yaw_p95_deg", "diverged_share", "lost_share"), 0.0)
    criteria |= {"nis_mean": 9.0, "nees_mean": 3.0, "e_rp": e_rp}
    criteria["e_rtheta_deg_per_m"] = 10 * e_rp if e_rtheta is None else e_rtheta
    return SweepRow.of((w, s, g), tuned_on, on, criteria)


WHEELS, STEERS, GYROS = (1, 2, 3), (1, 2), (1, 2, 3, 4, 5)
BAND = SeedBand(single=1.1, tunings=1.2, untuned=1.2, n_single=10, n_tunings=10, n_untuned=10)
BANDS = {"e_rp": BAND, "e_rtheta_deg_per_m": BAND}  # the findings weigh each metric by its own


def table(
    dse_over_none_poor: float = 1.5,
    tuned_wheel_1: float = 1.0,
    tuned_gyro_gap: float = 1.0,
    tuned_steer_1: float = 1.0,
) -> list[SweepRow]:
    """A sweep table with known answers: untuned e_r,p falls with the gyro class (2× per
    class) and, from gyro class 3 on, with the wheel class; tuned (on either dataset) it
    depends on the gyro alone (by 2 · ``tuned_gyro_gap`` per class; wheel class 1 times
    ``tuned_wheel_1``, steering class 1 times ``tuned_steer_1``); DSA-tuned is 5 % better on
    DSA and 30 % worse on DSE than DSE-tuned; on DSE, DSE-tuning makes gyro classes 1–2
    worse than untuned by ``dse_over_none_poor``."""
    rows = []
    for w in WHEELS:
        for s in STEERS:
            for g in GYROS:
                none = 0.02 * 2.0**-g * ((1 + 2.0 / w) if g > 2 else 5 / 3)
                tuned = 0.01 * (2.0 * tuned_gyro_gap) ** -(g - 1) / 2
                tuned *= tuned_wheel_1 if w == 1 else 1.0
                tuned *= tuned_steer_1 if s == 1 else 1.0
                values = {
                    ("none", "DSA"): none,
                    ("none", "DSE"): none,
                    ("DSE", "DSA"): tuned,
                    ("DSA", "DSA"): tuned / 1.05,
                    ("DSE", "DSE"): none * dse_over_none_poor if g <= 2 else tuned,
                }
                values[("DSA", "DSE")] = values[("DSE", "DSE")] * 1.3
                for (t, on), e in values.items():
                    rows.append(row(w, s, g, t, on, e))
    return rows


def test_variance_shares_of_a_table_that_one_factor_explains():
    rows = table()
    tuned = variance_shares(rows, "DSA", "DSA", "e_rp")
    untuned = variance_shares(rows, "none", "DSA", "e_rp")
    assert tuned["steer"] == pytest.approx(0, abs=1e-12)
    assert tuned["gyro"] == pytest.approx(1.0) and 0.01 < untuned["wheel"] < 0.2
    assert untuned["steer"] == pytest.approx(0, abs=1e-12)


def test_findings_a_to_d_on_a_known_table():
    rows = table()
    band = BANDS
    # gyro classes 1 and 5 lie 13.3× apart untuned (wheel class 2's factor 2 at gyro 5),
    # 16× tuned: the gap widens
    a = gyro_dominates(rows)
    assert a.verdict == REPRODUCED and "13.3× untuned, 16× DSE-tuned" in a.ours
    narrower = gyro_dominates(table(tuned_gyro_gap=0.8))  # 1.6⁴ = 6.55× tuned: it narrows
    assert narrower.verdict == PARTLY and "6.55× DSE-tuned" in narrower.ours
    # tuned, steering class 1 costs 100×: of log10 e_r,p's variance on DSA (steering ±1, gyro
    # classes 1–5 by log10 2 each) it explains 1 / (1 + 2 (log10 2)²) = 85 %, the gyro 15 %;
    # the gyro's gap, paired at the same wheel and steering classes, still widens (16×): partly
    steered = gyro_dominates(table(tuned_steer_1=100.0))
    assert steered.verdict == PARTLY and "exceeds the gyro's in 4 of 6" in steered.reason
    assert "(median) 13.3× untuned, 16× DSE-tuned" in steered.ours
    assert "on DSA DSA-tuned the steering sensor's 85 % against 15 %" in steered.reason
    b = wheel_stops_mattering(rows)  # tuned, the wheel class does not matter at all
    assert b.verdict == REPRODUCED and "DSE-tuned on DSA 1 [1, 1]" in b.ours
    assert "untuned on DSA 1.8" in b.ours  # (1 + 2/1) / (1 + 2/3): it mattered untuned
    coarse = wheel_stops_mattering(table(tuned_wheel_1=2.0))
    assert coarse.verdict == NOT_REPRODUCED and "DSA-tuned on DSA 2 [2, 2]" in coarse.ours
    assert "e_r,p not reproduced: beyond 1.2× either way" in coarse.reason
    assert wheel_stops_mattering(table(tuned_wheel_1=1.15)).verdict == REPRODUCED
    c = dse_as_good_on_dsa(rows)  # ratio exactly 1.05 in every cell with w > 1, g > 3
    assert c.verdict == REPRODUCED and "1.05 [1.05, 1.05]" in c.ours
    assert "100 % of the cells within 20 % either way" in c.ours
    d = dsa_worse_on_dse(rows, band)  # 1.3 everywhere: above 1 and above the band 1.2
    assert d.verdict == REPRODUCED and "> 1 in 100 % of 30 cells" in d.ours
    assert "beyond the seed band 1.20× in 100 %" in d.ours and "median 1.3 [1.3, 1.3]" in d.ours


def scaled(
    rows: list[SweepRow],
    tuned_on: str,
    on: str,
    factor: float,
    keep=lambda r: True,
    keys=("e_rp", "e_rtheta_deg_per_m"),
):
    """The rows with ``keys`` (both metrics) of one tuning and validation times ``factor``
    where ``keep``."""
    return [
        replace(r, **{key: r.value(key) * factor for key in keys})
        if r.tuned_on == tuned_on and r.validated_on == on and keep(r)
        else r
        for r in rows
    ]


def test_findings_c_and_d_decide_on_the_median_not_on_single_cells():
    # (c): DSE-tuned 1.5× DSA-tuned on DSA in every cell: the median's interval lies beyond
    assert dse_as_good_on_dsa(scaled(table(), "DSA", "DSA", 1.05 / 1.5)).verdict == NOT_REPRODUCED
    # (d): DSA-tuned 1/1.3 of DSE-tuned everywhere: better beyond the band 1.2 in every cell
    better = dsa_worse_on_dse(scaled(table(), "DSA", "DSE", 1 / 1.3**2), BANDS)
    assert better.verdict == NOT_REPRODUCED and "below it in 100 %" in better.ours
    # 12 of the 30 cells (gyro 1–2) at 0.9, inside the band: fewer than 90 % above 1 is not
    # evidence against a real effect that noise blurs
    mixed = scaled(table(), "DSA", "DSE", 0.9 / 1.3, keep=lambda r: r.gyro <= 2)
    assert dsa_worse_on_dse(mixed, BANDS).verdict == INCONCLUSIVE
    # 18 cells at 1.1, 12 at 0.95: the median's whole interval within 20 %, the same accuracy
    same = scaled(table(), "DSA", "DSE", 1.1 / 1.3, keep=lambda r: r.gyro > 2)
    same = scaled(same, "DSA", "DSE", 0.95 / 1.3, keep=lambda r: r.gyro <= 2)
    alike = dsa_worse_on_dse(same, BANDS)
    assert alike.verdict == NOT_REPRODUCED and "the same accuracy" in alike.reason


def test_a_finding_that_holds_in_one_metric_only_is_partly_reproduced():
    # DSE-tuned 1.5× DSA-tuned on DSA in position, 1.05× in orientation
    rows = scaled(table(), "DSA", "DSA", 1.05 / 1.5, keys=("e_rp",))
    c = dse_as_good_on_dsa(rows)
    assert c.verdict == PARTLY
    assert "e_r,p not reproduced" in c.reason and "e_r,θ reproduced" in c.reason


def test_finding_e_by_the_seed_band():
    band = BANDS
    assert tuning_can_hurt_poor_gyros(table(1.5), band).verdict == REPRODUCED
    assert tuning_can_hurt_poor_gyros(table(1.1), band).verdict == INCONCLUSIVE
    assert tuning_can_hurt_poor_gyros(table(0.5), band).verdict == NOT_REPRODUCED
    unweighed = tuning_can_hurt_poor_gyros(table(1.5), None)
    assert unweighed.verdict == INCONCLUSIVE and "no seed band yet" in unweighed.ours
    # as far beyond the band with gyro 3–8 (every DSE-tuned cell 1.5× untuned): the cells
    # exist, but they are not the poor gyros'
    untuned = {r.cell: r.e_rp for r in table() if r.tuned_on == "none" and r.validated_on == "DSE"}
    everywhere = [
        replace(r, e_rp=1.5 * untuned[r.cell], e_rtheta_deg_per_m=15 * untuned[r.cell])
        if r.tuned_on == "DSE" and r.validated_on == "DSE"
        else r
        for r in table()
    ]
    common = tuning_can_hurt_poor_gyros(everywhere, band)
    assert common.verdict == PARTLY and "12 and 18 (Fisher p = 1)" in common.ours


def test_the_cells_beyond_the_seed_band_and_the_commands_that_trace_them(tmp_path):
    """The known table against a band of 1.2: DSA-tuned / DSE-tuned on DSE is 1.3 in all 30
    cells, DSE-tuned / untuned on DSE 1.5 in the 12 cells with gyro 1–2 (further beyond:
    listed first); the others stay inside. Each names the attribute command of its cell."""
    from odobench.optimize.tuning.sweep_rows import cell_seed

    found = standing_out(table(), BAND, tmp_path / "tasks", seed=7, reps=4)
    assert len(found) == 42 and standing_out(table(), None, tmp_path, seed=7, reps=4) == []
    assert chance_beyond(table(), None) == (0, 0.0)  # none weighed without a band
    assert {o["ratio"] for o in found[:12]} == {"DSE-tuned / untuned on DSE"}
    assert {o["ratio"] for o in found[12:]} == {"DSA-tuned / DSE-tuned on DSE"}
    assert [o["value"] for o in found] == pytest.approx([1.5] * 12 + [1.3] * 30)
    first = found[0]
    assert first["cell"] == "W1-S1-G1" and first["band"] == 1.2
    assert first["trace"] == (
        f"odobench attribute --sensors W1-S1-G1 --sigmas {tmp_path}/tasks/W1-S1-G1.DSE.json "
        f"--against table1 --dataset DSE --seed {cell_seed(7, (1, 1, 1))} --reps 4"
    )


def test_how_many_ratios_noise_alone_puts_beyond_the_band():
    """Every e_r,p alike: all 4 kinds × 30 ratios are 1, and normal noise whose difference
    between two seeds has the band as its 90 % point puts 1 % of them beyond it; DSA-tuned
    1.2× (the band) on DSE puts half of that kind's 30 there."""
    flat = [replace(r, e_rp=0.01) for r in table()]
    assert chance_beyond(flat, BAND) == (120, pytest.approx(1.2, rel=1e-3))
    shifted = scaled(flat, "DSA", "DSE", 1.2)
    assert chance_beyond(shifted, BAND) == (120, pytest.approx(15 + 0.9, rel=1e-3))


def test_a_cell_beyond_the_band_is_traced_to_the_sigma_that_differs(tmp_path, datasets):
    """Two σ sets that differ in σ_v alone: the trace names σ_v (its swap gives the other's
    e_rp to the last bit), keeps the record, reuses it while the σ's stay, and computes it
    again when a task file changes."""
    from odobench.estimator.noise import TABLE1, TUNED
    from odobench.optimize.tuning.results import sigmas_by_name
    from odobench.sim.files import write_json_atomic

    frozen = TABLE1.tuned()
    frozen[TUNED.index("sigma_v")] = 1e-5
    (tmp_path / "tasks").mkdir()
    write_json_atomic(tmp_path / "tasks" / "bad.json", {"sigmas": sigmas_by_name(frozen)})
    entry = {
        "cell": "W3-S3-G4",
        "ratio": "DSE-tuned / untuned on DSE",
        "tuned_on": "DSE",
        "against": "none",
        "validated_on": "DSE",
        "band": 1.5,
        "sigmas": "tasks/bad.json",
        "against_sigmas": "table1",
        "seed": 5,
        "trace": "odobench attribute …",
    }
    few = {"DSE": datasets["DSE"].cases[:2]}
    from odobench.optimize.report.sensitivity import explained

    (tmp_path / "attributions").mkdir()
    gone = tmp_path / "attributions" / "W1-S1-G1.DSA-over-DSE.on-DSE.json"
    gone.write_text("{}")  # a cell no longer beyond the band: its record goes
    (record,) = explanations([entry], tmp_path, reps=2, cases=few.get).values()
    traced = explained(entry, record)
    assert not gone.exists() and traced["trace"] == entry["trace"] and record["format"] == 1
    assert traced["best"]["sigma"] == "sigma_v" and traced["best"]["within_band"]
    assert traced["best"]["e_rp"] == traced["e_rp_reference"] != traced["e_rp"]
    assert traced["worst_case"] == traced["cases"][0] and len(traced["cases"]) == 2
    (kept,) = list((tmp_path / "attributions").iterdir())
    stamp = kept.stat().st_mtime_ns
    assert list(explanations([entry], tmp_path, reps=2, cases=few.get).values()) == [record]
    assert kept.stat().st_mtime_ns == stamp  # reused, not computed again
    frozen[TUNED.index("sigma_v")] = 1e-4  # the task was computed again
    write_json_atomic(tmp_path / "tasks" / "bad.json", {"sigmas": sigmas_by_name(frozen)})
    (again,) = explanations([entry], tmp_path, reps=2, cases=few.get).values()
    assert again["sigmas_values"] == frozen.tolist() and kept.stat().st_mtime_ns != stamp


def test_a_partial_runs_findings_are_pending_with_their_numbers():
    full, partial = paper_findings(table(), BANDS), paper_findings(table(), BANDS, complete=False)
    assert {c.verdict for c in partial} == {PENDING}
    assert [c.ours for c in partial] == [c.ours for c in full]
    # beside it what the cells so far give, verdict and reason
    assert [c.reason for c in partial] == [
        f"a partial run; so far {c.verdict}: {c.reason}" for c in full
    ]


def test_seed_band_of_known_ratios():
    a = table()
    # half the cells 10 % up, the others down to 1/1.2, every row of a cell alike
    b = [replace(r, e_rp=r.e_rp * (1.1 if sum(r.cell) % 2 == 0 else 1 / 1.2)) for r in a]
    band = seed_band(a, b)
    assert seed_band(a, b, "e_rtheta_deg_per_m").single == 1.0  # e_r,θ stayed where it was
    assert band.single == pytest.approx(1.2)
    assert band.tunings == pytest.approx(1.0)  # a cell scaled alike keeps its paired ratios
    assert band.untuned == pytest.approx(1.0)
    assert band.n_single == len(a) and band.n_tunings == band.n_untuned == 30 * 2
    # now the DSA-tuned rows alone move, by 1.5: only that pair's band sees it
    b = [replace(r, e_rp=r.e_rp * 1.5) if r.tuned_on == "DSA" else r for r in b]
    band = seed_band(a, b)
    assert band.tunings == pytest.approx(1.5) and band.untuned == pytest.approx(1.0)


def test_zero_or_nan_errors_are_refused_by_name():
    rows = table()
    rows[7] = replace(rows[7], e_rp=0.0)
    with pytest.raises(OdobenchError, match=r"W1-S1-G2\.none on DSE: e_rp = 0\.0"):
        paper_findings(rows, BANDS)
    rows[7] = replace(rows[7], e_rp=float("nan"))
    with pytest.raises(OdobenchError, match="e_rp = nan"):
        seed_band(rows, table())


def test_a_grid_with_one_class_of_a_sensor_is_inconclusive_not_a_verdict():
    one_wheel = [r for r in table() if r.wheel == 3]
    assert wheel_stops_mattering(one_wheel).verdict == INCONCLUSIVE
    one_gyro = [r for r in table() if r.gyro == 4]
    assert gyro_dominates(one_gyro).verdict == INCONCLUSIVE
    # a partial run: DSA-tuned rows of one wheel and steering class only (every gyro)
    partial = [r for r in table() if r.tuned_on != "DSA" or r.wheel == r.steer == 1]
    assert gyro_dominates(partial).verdict == INCONCLUSIVE


def test_the_cheapest_classes_are_the_pareto_minimal_ones():
    rows = table()
    assert cheapest(rows, 0.0026) == [(1, 1, 2)]  # DSE-tuned on DSA: 0.01 · 2^-g
    rows = table(tuned_wheel_1=1.5)  # wheel class 1 costs a factor 1.5
    # 0.0026: wheel 1 needs gyro 3 (0.00188), wheels 2–3 gyro 2 (0.0025): two ways to reach it
    assert cheapest(rows, 0.0026) == [(1, 1, 3), (2, 1, 2)]
    assert cheapest(rows, 0.0004) == [(2, 1, 5)]  # 0.00031; wheel 1's 0.00047 misses it
    assert cheapest(rows, 1e-9) == []
    # above (1, 1, 3) or (2, 1, 2): gyro ≥ 3 at every wheel and steering class (18), and
    # wheels 2–3 at gyro 2 (4); all reach it, until one of them is made to miss
    assert missed_above(rows, 0.0026) == (22, 0)
    (k,) = [i for i, r in enumerate(rows) if r.key == (3, 2, 5, "DSE", "DSA")]
    rows[k] = replace(rows[k], e_rp=0.01)
    assert missed_above(rows, 0.0026) == (22, 1)
    assert cheapest(rows, 0.0026) == [(1, 1, 3), (2, 1, 2)]  # a miss above moves no floor
    # one that reaches its target by less than the seed band is marked: another seed may miss
    rows = table()  # DSE-tuned on DSA gyro 2: 0.0025 against 0.003; DSA-tuned: 0.00238
    assert "| 0.3 % | W1-S1-G2 | W1-S1-G2 |" in cheapest_table(rows, near=1.1)
    assert "| 0.3 % | W1-S1-G2* | W1-S1-G2 |" in cheapest_table(rows, near=1.22)


def test_the_command_end_to_end_on_a_tiny_real_sweep(tmp_path, datasets, odobench_cli):
    out = tmp_path / "sens"
    args = (
        "--out", out, "--wheel", "5", "--steer", "2", "--gyro", "3", "--subset", "W5-S2",
        "--particles", "2", "--iters", "1", "--reps", "1", "--workers", "2", "--json",
    )  # fmt: skip
    r = odobench_cli("sensitivity", *args)
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    assert result["progress"] == {
        "grid_tasks": 3,
        "grid_tasks_done": 3,
        "subset_tasks": 3,
        "subset_tasks_done": 3,
    }
    assert result["complete_cells"] == 1 and result["seed_band"]["n_single"] == 6
    assert [c["claim"][:3] for c in result["findings"]][:5] == ["(a)", "(b)", "(c)", "(d)", "(e)"]
    with (out / "results.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 6 and all(float(r["e_rp"]) > 0 for r in rows)
    assert "lost_share" in rows[0]
    with (out / "seed_variation.csv").open() as f:
        seeds = sorted({r["seed"] for r in csv.DictReader(f)})
    assert seeds == ["0", "1"]
    report = (out / "report.md").read_text()
    for text in ("## The paper's findings and ours", "sweep_DSA.png", "Seed band", "classes_DSA"):
        assert text in report
    assert (out / "sweep_DSE.png").stat().st_size > 10_000
    # what the tuning chose, and its σ's common scale probed on the validation noise: at k = 1
    # the validation's own e_r,p to the last bit
    assert "## What the tuning chose" in report and (out / "tuned_sigmas.png").is_file()
    scale = result["common_scale"]
    assert {s["tuned_on"] for s in scale} == {"DSE", "DSA"}
    assert all(s["closure"] == 0.0 for s in scale) and (out / "common_scale.png").is_file()
    wheel = [t for t in result["tuned_sigmas"] if t["sigma"] == "sigma_wheel_speed"]
    assert [t["class"] for t in wheel] == [5] and wheel[0]["DSE"]["cells"] == 1
    matched = result["matched_steering"]  # one cell: no wheel pair, but the closure
    assert matched["cells"] == 1 and matched["closure"] == 0.0 and not matched["per_steer"]
    assert "median over the gyro classes" not in report  # no pair, no table announced
    runs = json.loads((out / "sensitivity-runs.json").read_text())
    assert len(runs) == 1 and runs[0]["completed"] and runs[0]["wall_s"] > 0
    verdicts = [c["verdict"] for c in result["findings"]]
    # one cell: no sensor has two classes, there is no gyro 1–2 cell and none with gyro > 3
    assert verdicts[0] == verdicts[1] == verdicts[2] == verdicts[4] == INCONCLUSIVE
    # a report from the results there runs nothing and says the same
    again = odobench_cli("sensitivity", *args, "--report-only")
    assert again.returncode == 0, again.stderr
    assert json.loads(again.stdout)["findings"] == result["findings"]
    assert len(json.loads((out / "sensitivity-runs.json").read_text())) == 1
    assert np.isfinite(result["wall"]["tuning_summed_over_tasks_s"])
    assert set(result["cheapest"]["0.01"]) == {"DSE-tuned on DSA", "DSA-tuned on DSA"}
    for entry in result["standing_out"]:  # (when any) each names the task files as seen from DIR
        assert entry["trace"].startswith("odobench attribute --sensors W5-S2-G3 --sigmas ")
        for word in entry["trace"].split():
            assert not word.endswith(".json") or (out / word).is_file()


@pytest.mark.parametrize(
    "extra, match",
    [
        (("--subset", "W3S3"), "--subset must look like W3-S3"),
        (("--subset", "W9-S3"), "no such wheel or steering class"),
        (("--second-seed", "0"), "--second-seed must differ"),
        (("--wheel", "5"), "not among the grid's classes"),
    ],
)
def test_bad_arguments_fail_before_any_work(tmp_path, odobench_cli, extra, match):
    r = odobench_cli("sensitivity", "--out", tmp_path / "x", *extra)
    assert r.returncode == 2 and match in r.stderr
    assert not (tmp_path / "x").exists()


def test_a_run_cut_short_keeps_its_wall_time_and_says_it_did_not_complete(
    tmp_path, monkeypatch, odobench_cli
):
    import contextlib

    from odobench.errors import OdobenchError as Error

    def cut_short(*args, **kwargs):
        raise Error("cut short")

    monkeypatch.setattr(study, "connect", lambda *a: contextlib.nullcontext(None))
    monkeypatch.setattr(study, "run_sweep", cut_short)
    out = tmp_path / "sens"
    r = odobench_cli("sensitivity", "--out", out, "--gyro", "3")
    assert r.returncode == 2 and "cut short" in r.stderr
    (run,) = json.loads((out / "sensitivity-runs.json").read_text())
    assert run["completed"] is False and run["wall_s"] >= 0


def test_a_killed_run_records_its_wall_time_too(tmp_path, monkeypatch, odobench_cli):
    """SIGTERM (a plain kill) ends the run through the same bookkeeping as an error."""
    import contextlib
    import os
    import signal

    def killed(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGTERM)

    before = signal.getsignal(signal.SIGTERM)
    monkeypatch.setattr(study, "connect", lambda *a: contextlib.nullcontext(None))
    monkeypatch.setattr(study, "run_sweep", killed)
    out = tmp_path / "sens"
    r = odobench_cli("sensitivity", "--out", out, "--gyro", "3")
    assert r.returncode == 128 + signal.SIGTERM
    (run,) = json.loads((out / "sensitivity-runs.json").read_text())
    assert run["completed"] is False and run["wall_s"] >= 0
    assert signal.getsignal(signal.SIGTERM) is before


def test_what_one_class_better_buys_on_a_known_table():
    # tuned: the gyro halves the error per class, wheel class 1 is 3× worse than 2, the rest
    # of the wheel and the steering buy nothing; untuned from gyro 2 to 3 it depends on the
    # wheel (10/9, 5/3, 2 at wheel 1, 2, 3): the median over the six pairs is 5/3
    rows = table(tuned_wheel_1=3.0)
    steps = {(s["factor"], s["from"]): s for s in class_steps(rows, "DSE", "DSA")}
    assert steps[("wheel", 1)]["median"] == pytest.approx(3.0)
    assert steps[("wheel", 2)]["median"] == pytest.approx(1.0)
    assert steps[("steer", 1)]["median"] == pytest.approx(1.0)
    assert all(steps[("gyro", g)]["median"] == pytest.approx(2.0) for g in (1, 2, 3, 4))
    assert steps[("gyro", 1)]["pairs"] == len(WHEELS) * len(STEERS)
    untuned = {(s["factor"], s["from"]): s for s in class_steps(rows, "none", "DSA")}
    assert untuned[("gyro", 2)]["median"] == pytest.approx(5 / 3)
    text = class_steps_table(rows)
    assert "| gyro | 1 → 2 | 2 [2, 2] | 2 [2, 2] | 2 [2, 2] | 6 |" in text
    # a partial run: one DSA-tuned cell missing leaves that tuning one pair fewer, said per tuning
    partial = [r for r in rows if r.key != (1, 1, 1, "DSA", "DSA")]
    assert "| gyro | 1 → 2 | 2 [2, 2] | 2 [2, 2] | 2 [2, 2] | 6 / 6 / 5 |" in class_steps_table(
        partial
    )
