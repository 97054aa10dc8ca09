"""Criterion, objective, PSO, tuning and validation: known answers and small real runs."""

import itertools
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from odobench.estimator.noise import TABLE1, TUNED
from odobench.optimize.tuning.evaluation import PENALTY_M, Evaluator, noise_seed, pose_errors
from odobench.optimize.tuning.metrics import (
    criteria,
    distance_grid,
    grid_samples,
    quantile_line,
    relative_criterion,
)
from odobench.optimize.tuning.pso import PSO, Bounds
from odobench.optimize.tuning.tune import (
    TuneSettings,
    choose_reps,
    load_sigmas,
    tune,
    write_json_atomic,
)
from odobench.sim.sensors.config import SensorConfig

from odobench.errors import OdobenchError

ROOT = Path(__file__).resolve().parents[1]
UM7 = SensorConfig.parse("real-um7")


def test_criterion_equals_a_hand_computation():
    """Linear error curves e_k(L) = a_k L: the 95th-quantile line is q95(a) L and its area over
    [0, L_max] is q95(a) L_max² / 2, so e_r,p = q95(a) / 2."""
    grid = distance_grid(10.0, 0.5)
    slopes = np.linspace(0.0, 0.1, 21)
    errors = slopes[:, None] * grid[None, :]
    reached = np.ones_like(errors, bool)
    line = quantile_line(errors, reached)
    q95 = np.percentile(slopes, 95)
    np.testing.assert_allclose(line, q95 * grid, atol=1e-15)
    assert relative_criterion(line, grid) == pytest.approx(q95 / 2, rel=1e-12)


def test_quantile_line_uses_only_cases_that_reach_the_distance():
    errors = np.array([[0.0, 1.0, 9.0], [0.0, 3.0, 5.0]])
    reached = np.array([[True, True, False], [True, True, True]])
    line = quantile_line(errors, reached, q=100)
    np.testing.assert_array_equal(line, [0.0, 3.0, 5.0])
    with pytest.raises(OdobenchError, match="no test case reaches"):
        quantile_line(errors, np.zeros_like(reached))


def test_quantile_line_is_monotone_in_the_quantile():
    rng = np.random.default_rng(0)
    errors = np.cumsum(rng.random((50, 40)), axis=1)
    reached = np.ones_like(errors, bool)
    lines = [quantile_line(errors, reached, q) for q in (50, 90, 95, 99)]
    for lo, hi in itertools.pairwise(lines):
        assert np.all(lo <= hi)


def test_perfect_estimate_has_zero_errors_and_criteria():
    rng = np.random.default_rng(1)
    truth = rng.normal(size=(6, 11, 3))
    pos, yaw = pose_errors(truth[None], truth)
    assert not pos.any() and not yaw.any()
    grid = np.linspace(0, 5, 10)
    c = criteria(
        pos[..., :-1],
        yaw[..., :-1],
        np.ones((6, 10), bool),
        pos[..., -1],
        yaw[..., -1],
        np.zeros((1, 6), bool),
        grid,
    )
    assert c.row() == {key: 0.0 for key in c.row()}


def test_orientation_error_is_the_wrapped_heading_difference():
    poses = np.array([[[0.0, 0.0, 2 * np.pi + 0.1], [0.0, 0.0, -0.2]]])
    _, yaw = pose_errors(poses, np.zeros((2, 3)))
    np.testing.assert_allclose(yaw[0], np.degrees([0.1, 0.2]), atol=1e-9)


def test_divergence_scores_a_finite_penalty():
    truth = np.zeros((2, 4, 3))
    poses = truth[None].copy()
    poses[0, 1, 2:] = np.nan
    pos, yaw = pose_errors(poses, truth)
    assert np.all(np.isfinite(pos)) and pos[0, 1, 3] == PENALTY_M
    assert np.all(np.isfinite(yaw))


def test_grid_samples_point_at_the_first_sample_reaching_each_distance():
    dist = np.array([0.0, 0.3, 0.6, 0.9, 1.2])
    idx, reached = grid_samples(dist, np.array([0.0, 0.5, 1.0, 1.5]))
    np.testing.assert_array_equal(idx, [0, 2, 4, 4])
    np.testing.assert_array_equal(reached, [True, True, True, False])


@pytest.fixture(scope="module")
def small_cases(datasets):
    return datasets["DSE"].cases[:3]


@pytest.fixture(scope="module")
def evaluator(small_cases, vehicle):
    return Evaluator(small_cases, UM7, reps=3, seed=0, purpose="tune", r_xy=vehicle.geometry.r_xy)


def test_common_random_numbers_a_particle_scores_the_same_in_any_swarm(evaluator):
    a = TABLE1.tuned()
    b = a * np.array([1, 1, 1, 1, 0.1, 0.1, 10])
    alone = evaluator.evaluate_sigmas(a).criteria.e_rp[0]
    in_swarm = evaluator.evaluate_sigmas(np.stack([b, a, b])).criteria.e_rp
    assert in_swarm[1] == alone
    assert in_swarm[0] == in_swarm[2] != alone


def test_tuning_and_validation_noise_differ(small_cases, vehicle):
    r_xy = vehicle.geometry.r_xy
    tune_ev = Evaluator(small_cases, UM7, reps=2, seed=0, purpose="tune", r_xy=r_xy)
    again = Evaluator(small_cases, UM7, reps=2, seed=0, purpose="tune", r_xy=r_xy)
    held_out = Evaluator(small_cases, UM7, reps=2, seed=0, purpose="validate", r_xy=r_xy)
    other_seed = Evaluator(small_cases, UM7, reps=2, seed=1, purpose="tune", r_xy=r_xy)
    assert np.array_equal(tune_ev.measurements, again.measurements)
    assert not np.array_equal(tune_ev.measurements, held_out.measurements)
    assert not np.array_equal(tune_ev.measurements, other_seed.measurements)
    assert noise_seed(0, "tune") != noise_seed(0, "validate")


def test_pso_finds_a_known_minimum_reproducibly_without_side_effects(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    state = np.random.get_state()  # noqa: NPY002 (pyswarms' global RNG must be left as found)
    bounds = Bounds(np.full(3, -5.0), np.full(3, 5.0))

    def sphere(x):
        return ((x - np.array([1.0, -2.0, 0.5])) ** 2).sum(axis=1)

    first = PSO(particles=20).minimize(sphere, bounds, iterations=60, seed=3)
    again = PSO(particles=20).minimize(sphere, bounds, iterations=60, seed=3)
    other = PSO(particles=20).minimize(sphere, bounds, iterations=60, seed=4)
    np.testing.assert_allclose(first.best_x, [1.0, -2.0, 0.5], atol=0.05)
    np.testing.assert_array_equal(first.best_x, again.best_x)
    assert not np.array_equal(first.best_x, other.best_x)
    assert list(tmp_path.iterdir()) == [], "no report.log or other file"
    after = np.random.get_state()  # noqa: NPY002
    assert after[0] == state[0] and np.array_equal(after[1], state[1]), "global RNG restored"
    assert all(a >= b for a, b in itertools.pairwise(first.history))


def test_tune_is_reproducible_and_never_worse_than_table1(small_cases, vehicle):
    settings = TuneSettings(particles=4, iterations=2, reps=2, seed=5)
    r_xy = vehicle.geometry.r_xy
    a = tune(small_cases, UM7, settings, r_xy=r_xy, dataset="DSE")
    b = tune(small_cases, UM7, settings, r_xy=r_xy, dataset="DSE")
    assert a.result["sigmas"] == b.result["sigmas"]
    assert a.result["criterion_after"]["e_rp"] <= a.result["criterion_before"]["e_rp"]
    assert a.result["filter_steps"] > 0 and len(a.result["cost_history"]) == 2


def test_auto_reps_doubles_until_the_band_settles(small_cases, vehicle):
    n, trace = choose_reps(small_cases[:2], UM7, seed=0, r_xy=vehicle.geometry.r_xy)
    assert n in (4, 8, 16, 32, 64)
    assert (trace and trace[-1]["reps"] == n) or n == 64
    assert all(t["next"] == 2 * t["reps"] for t in trace)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Bounds(np.zeros(7), np.zeros(7)), "lower"),
        (lambda: Bounds(np.ones(7), -np.ones(7)), "lower"),
        (lambda: PSO(particles=0), "particles"),
        (lambda: TuneSettings(particles=0), "particles"),
        (lambda: TuneSettings(iterations=0), "iterations"),
        (lambda: TuneSettings(reps="many"), "reps"),
        (lambda: TuneSettings(seed=-1), "seed"),
        (lambda: noise_seed(0, "other"), "purpose"),
    ],
)
def test_bad_settings(make, match):
    with pytest.raises(OdobenchError, match=match):
        make()


def test_load_sigmas(tmp_path):
    np.testing.assert_array_equal(load_sigmas("table1")[0], TABLE1.tuned())
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"cost_history": []}))
    with pytest.raises(OdobenchError, match="not a tune result"):
        load_sigmas(str(bad))
    with pytest.raises(OdobenchError, match="neither"):
        load_sigmas(str(tmp_path / "missing.json"))


def test_an_interrupted_write_leaves_no_half_file(tmp_path):
    target = tmp_path / "result.json"
    write_json_atomic(target, {"ok": 1})
    with pytest.raises(TypeError):
        write_json_atomic(target, {"bad": object()})
    assert json.loads(target.read_text()) == {"ok": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["result.json"]


def script(name, *args, cwd=None):
    return subprocess.run(
        [sys.executable, str(ROOT / "scripts" / name), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=900,
        cwd=cwd,
    )


def test_tune_and_validate_scripts_small_real_run(tmp_path, drive_cache, datasets):
    out = tmp_path / "tune"
    r = script(
        "tune.py",
        "--sensors",
        "real-um7",
        "--dataset",
        "DSE",
        "--out",
        out,
        "--particles",
        4,
        "--iters",
        2,
        "--reps",
        2,
        "--json",
        "--cache",
        drive_cache,
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr
    result = json.loads((out / "result.json").read_text())
    assert json.loads(r.stdout) == result
    keys = {
        "sigmas",
        "cost_history",
        "criterion_before",
        "criterion_after",
        "wall_s",
        "filter_steps",
        "seed",
        "sensors",
        "dataset",
        "q_diag",
        "r_diag",
        "versions",
    }
    assert keys <= set(result)
    assert tuple(result["sigmas"]) == TUNED
    for name in ("convergence.png", "error_bands.png", "bundles.png"):
        assert (out / name).stat().st_size > 10000
    assert not (tmp_path / "report.log").exists()
    v = script(
        "validate.py",
        "--sensors",
        "real-um7",
        "--sigmas",
        out / "result.json",
        "--dataset",
        "DSE",
        "--seed",
        1,
        "--reps",
        2,
        "--json",
        "--cache",
        drive_cache,
        "--export-tum",
        tmp_path / "tum",
    )
    assert v.returncode == 0, v.stderr
    n_cases = len(datasets["DSE"].cases)
    assert len(list((tmp_path / "tum").glob("DSE-*.estimate.rep00.tum"))) == n_cases
    row = json.loads(v.stdout)
    assert {
        "e_rp",
        "e_rtheta_deg_per_m",
        "end_pos_mean_m",
        "end_pos_p95_m",
        "end_yaw_mean_deg",
        "end_yaw_p95_deg",
        "diverged_share",
        "lost_share",
        "nis_mean",
        "nees_mean",
    } <= set(row)
    assert all(np.isfinite(x) for x in row.values())
    assert (row["nis_expected"], row["nees_expected"]) == (9, 3)  # χ²: measurements, (v, ω, β)
    assert 0 <= row["lost_share"] <= 1 and row["nis_mean"] > 0 and row["nees_mean"] > 0


def test_compare_datasets_small_real_run(tmp_path, drive_cache, datasets):
    out = tmp_path / "cmp"
    r = script(
        "compare_datasets.py",
        "--sensors",
        "W5-S3-G6",
        "--out",
        out,
        "--particles",
        3,
        "--iters",
        1,
        "--reps",
        1,
        "--json",
        "--cache",
        drive_cache,
    )
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert set(report["tuning"]) == {"DSE", "DSA"}
    assert all({"wall_s", "filter_steps"} <= set(v) for v in report["tuning"].values())
    assert report["tuning"]["DSE"]["filter_steps"] < report["tuning"]["DSA"]["filter_steps"]
    for on in ("DSA", "DSE"):
        assert set(report["validation"][on]) == {"table1", "DSE-tuned", "DSA-tuned"}
        for row in report["validation"][on].values():
            assert 0 <= row["lost_share"] <= 1 and row["nis_mean"] > 0 and row["nees_mean"] > 0
    assert report["chi2_expectations"] == {"nis_mean": 9, "nees_mean": 3}
    assert (out / "compare.png").exists() and (out / "tune-DSA" / "result.json").exists()


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (("tune.py", "--sensors", "W9-S1-G1", "--dataset", "DSE", "--out", "X"), "wheel class"),
        (("tune.py", "--sensors", "real-um7", "--dataset", "DSX", "--out", "X"), "DSA or DSE"),
        (
            (
                "tune.py",
                "--sensors",
                "real-um7",
                "--dataset",
                "DSE",
                "--out",
                "X",
                "--particles",
                0,
            ),
            "particles",
        ),
        (
            ("validate.py", "--sensors", "real-um7", "--sigmas", "nope.json", "--dataset", "DSA"),
            "neither",
        ),
    ],
)
def test_scripts_refuse_bad_input(tmp_path, args, match):
    r = script(*args, cwd=tmp_path)
    assert r.returncode == 2 and match in r.stderr
    assert not (tmp_path / "X").exists()
    assert os.listdir(tmp_path) == []
