"""Criterion, objective, PSO, tuning and validation: known answers and small real runs."""

import itertools
import json
import os
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.estimator.noise import TABLE1, TUNED
from odobench.optimize.tuning import tune as tune_module
from odobench.optimize.tuning.attribution import attribute
from odobench.optimize.tuning.evaluation import Evaluator, noise_seed
from odobench.optimize.tuning.metrics import (
    PENALTY_M,
    criteria,
    distance_grid,
    grid_samples,
    pose_errors,
    quantile_line,
    relative_criterion,
)
from odobench.optimize.tuning.pso import PSO, Bounds
from odobench.optimize.tuning.results import (
    FORMAT_VERSION,
    ComparisonResult,
    TuneResult,
    ValidationResult,
)
from odobench.optimize.tuning.tune import (
    REPS_TOL,
    TuneSettings,
    choose_reps,
    load_sigmas,
    tune,
)
from odobench.sim.files import write_json_atomic
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.world import load_world

ROOT = Path(__file__).resolve().parents[2]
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


def test_quantile_line_equals_numpys_nanpercentile_of_the_masked_errors_bit_for_bit():
    """The oracle: np.nanpercentile over the cases that reach each grid point, per configuration
    (cases of different lengths reach nested sets of grid points, as in DSA and DSE)."""
    rng = np.random.default_rng(3)
    grid = np.arange(40)
    case_ends = np.append(rng.integers(5, 39, 6), 39)  # 7 cases × 3 repetitions, shuffled
    reached = np.repeat(grid[None, :] <= case_ends[:, None], 3, axis=0)[rng.permutation(21)]
    reached[:, 0] = True
    errors = np.cumsum(rng.random((4, 21, 40)), axis=-1)  # 4 configurations
    for q in (50.0, 95.0, 99.0):
        oracle = np.nanpercentile(np.where(reached, errors, np.nan), q, axis=-2)
        np.testing.assert_array_equal(quantile_line(errors, reached, q), oracle)
    errors[1, np.argmax(reached[:, 3]), 3] = np.nan
    with pytest.raises(OdobenchError, match="NaN error"):
        quantile_line(errors, reached)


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


def test_a_tuners_evaluation_without_the_nees_scores_the_same_bits(evaluator):
    """The NEES is a read-out against the truth: skipping it (as tune's cost does) leaves
    every pose and criterion as they were, and only nees_mean becomes NaN."""
    sigmas = np.stack([TABLE1.tuned(), TABLE1.tuned() * 3])
    full = evaluator.evaluate_sigmas(sigmas)
    bare = evaluator.evaluate_sigmas(sigmas, nees=False)
    np.testing.assert_array_equal(bare.poses, full.poses)
    for key in ("e_rp", "e_rtheta_deg_per_m", "nis_mean", "lost_share", "end_pos_p95_m"):
        np.testing.assert_array_equal(getattr(bare.criteria, key), getattr(full.criteria, key))
    assert np.all(full.criteria.nees_mean > 0) and np.all(np.isnan(bare.criteria.nees_mean))


def test_swapping_the_one_sigma_that_differs_gives_the_reference_bit_for_bit(
    evaluator, small_cases, vehicle
):
    """attribute(): a reference that differs in σ k only — the swap of k is the reference
    (the same bits: common random numbers), every other swap is the σ's themselves; each
    case's end error is that of an evaluation of the case alone (its noise is its own)."""
    sigmas = TABLE1.tuned()
    k = TUNED.index("sigma_wheel_speed")
    reference = sigmas.copy()
    reference[k] *= 0.1
    found = attribute(evaluator, sigmas, reference)
    assert found.swapped[TUNED[k]] == found.e_rp_reference != found.e_rp
    assert all(v == found.e_rp for name, v in found.swapped.items() if name != TUNED[k])
    assert found.e_rp == evaluator.evaluate_sigmas(sigmas).criteria.e_rp[0]
    gains = [c["end_pos_mean_m"] - c["end_pos_mean_m_reference"] for c in found.cases]
    assert gains == sorted(gains, reverse=True) and len(gains) == len(small_cases)
    first = next(c for c in small_cases if c.meta.maneuver == found.cases[0]["case"])
    alone = Evaluator(
        [first], UM7, reps=evaluator.reps, seed=0, purpose="tune", r_xy=vehicle.geometry.r_xy
    )
    both = alone.evaluate_sigmas(np.stack([sigmas, reference])).criteria.end_pos_mean_m
    np.testing.assert_allclose(
        [found.cases[0]["end_pos_mean_m"], found.cases[0]["end_pos_mean_m_reference"]],
        both,
        rtol=1e-12,
    )
    same = attribute(evaluator, sigmas, sigmas)
    assert set(same.swapped.values()) == {same.e_rp == same.e_rp_reference and same.e_rp}


def test_attribute_command_small_real_run(tmp_path, datasets, odobench_cli, monkeypatch):
    from odobench.optimize.studies import attribute as attribute_study

    few_cases(monkeypatch, attribute_study, datasets)
    reference = tmp_path / "ref.json"
    sigmas = TABLE1.tuned() * np.array([1, 1, 1, 1, 0.1, 1, 1])
    write_json_atomic(reference, {"sigmas": dict(zip(TUNED, sigmas.tolist(), strict=True))})
    args = (*ATTRIBUTE, "--against", reference, "--reps", 2, "--seed", 3)
    r = odobench_cli(*args, "--json", "--out", tmp_path / "a")
    assert r.returncode == 0, r.stderr
    record = json.loads(r.stdout)
    assert json.loads((tmp_path / "a" / "attribute.json").read_text()) == record
    assert (record["sensors"], record["dataset"], record["seed"], record["reps"]) == (
        "real-um7",
        "DSE",
        3,
        2,
    )
    assert record["swapped"]["sigma_wheel_speed"] == record["e_rp_reference"]
    assert record["swapped"]["sigma_v"] == record["e_rp"] and len(record["cases"]) == 2
    text = odobench_cli(*args, "--cases", 1)
    assert text.returncode == 0, text.stderr
    assert "sigma_wheel_speed" in text.stdout  # the σ that makes the difference, named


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
    a = tune(small_cases, UM7, settings, r_xy=r_xy, dataset="DSE").record
    b = tune(small_cases, UM7, settings, r_xy=r_xy, dataset="DSE").record
    np.testing.assert_array_equal(a.sigmas, b.sigmas)
    assert a.criterion_after["e_rp"] <= a.criterion_before["e_rp"]
    assert a.filter_steps > 0 and len(a.cost_history) == 2
    np.testing.assert_array_equal(a.sigmas, 10.0**a.log10_sigmas)
    # the JSON form: σ's by name in TUNED order, and back the same, whatever the key order
    record = a.to_json()
    assert record["format_version"] == FORMAT_VERSION
    assert list(record["sigmas"]) == list(TUNED)
    shuffled = {**record, "sigmas": dict(reversed(record["sigmas"].items()))}
    back = TuneResult.from_json(json.loads(json.dumps(shuffled)))
    np.testing.assert_array_equal(back.sigmas, a.sigmas)
    assert back.to_json() == record


class BandByReps:
    """A stand-in for the Evaluator in ``choose_reps``: Table 1's quantile line for n
    repetitions is ``LINE * peaks[n]`` (a known answer for the 5 % rule)."""

    SHAPE = np.linspace(0.0, 1.0, 11)

    def __init__(self, peaks: dict, calls: list):
        self.peaks, self.calls = peaks, calls

    def __call__(self, cases, config, *, reps, seed, purpose, r_xy):
        self.calls.append((reps, seed, purpose))
        line = self.SHAPE * self.peaks[reps]
        self.line = line
        return self

    def evaluate_sigmas(self, sigmas, *, nees=True):
        np.testing.assert_array_equal(sigmas, TABLE1.tuned())  # the band of Table 1
        return SimpleNamespace(criteria=SimpleNamespace(pos_line=self.line[None]))


@pytest.mark.parametrize(
    ("peaks", "expected", "changes"),
    [
        # 4 -> 8 grows the band by 20 % of its peak, 8 -> 16 by 5.3 %, 16 -> 32 by 4.3 %:
        # the first doubling that moves it by less than 5 % is 16 -> 32, so n = 16
        ({4: 1.0, 8: 1.25, 16: 1.32, 32: 1.38, 64: 9.0}, 16, [0.2, 0.053, 0.0435]),
        # exactly 5 % (19 -> 20 of a peak of 20) is not less than 5 %: doubling goes on
        ({4: 19.0, 8: 20.0, 16: 20.5, 32: 99.0, 64: 99.0}, 8, [REPS_TOL, 0.0244]),
        # a band that settles at once: the smallest n
        ({4: 1.0, 8: 1.01, 16: 5.0, 32: 5.0, 64: 5.0}, 4, [0.0099]),
        # a band that never settles: the most repetitions, every doubling traced
        ({4: 1.0, 8: 2.0, 16: 4.0, 32: 8.0, 64: 16.0}, 64, [0.5, 0.5, 0.5, 0.5]),
    ],
    ids=["settles at 16", "exactly 5 % goes on", "settled at 4", "never settles"],
)
def test_choose_reps_doubles_until_the_band_moves_less_than_5_percent(
    monkeypatch, peaks, expected, changes
):
    """The rule (tune.py, after the paper's 'the banded area no longer extends after n
    repetitions'): double n from 4 while doubling moves Table 1's 95th-quantile position line
    by 5 % of its peak or more; n is the count whose doubling moved it less than 5 %."""
    calls = []
    monkeypatch.setattr(tune_module, "Evaluator", BandByReps(peaks, calls))
    n, trace = choose_reps(["case"], UM7, seed=7, r_xy=None)
    assert n == expected
    assert [t["reps"] for t in trace] == [4 * 2**k for k in range(len(changes))]
    assert all(t["next"] == 2 * t["reps"] for t in trace)
    assert [t["line_change"] for t in trace] == pytest.approx(changes, abs=1e-4)
    evaluated = [reps for reps, _, _ in calls]
    assert evaluated == [4 * 2**k for k in range(len(changes) + 1)]  # never beyond the stop
    assert all(seed == 7 and purpose == "tune" for _, seed, purpose in calls)


def test_auto_reps_on_a_real_band_is_a_doubling_count(small_cases, vehicle):
    n, trace = choose_reps(small_cases[:1], UM7, seed=0, r_xy=vehicle.geometry.r_xy)
    assert n in (4, 8, 16, 32, 64)
    assert (trace and trace[-1]["reps"] == n) or n == 64
    assert all(t["next"] == 2 * t["reps"] for t in trace)
    assert all(t["line_change"] >= REPS_TOL for t in trace[:-1])
    assert n == 64 or trace[-1]["line_change"] < REPS_TOL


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
    # σ's by name, whatever the key order
    named = dict(reversed(list(zip(TUNED, TABLE1.tuned() * 2, strict=True))))
    (tmp_path / "shuffled.json").write_text(json.dumps({"sigmas": named}))
    np.testing.assert_array_equal(
        load_sigmas(str(tmp_path / "shuffled.json"))[0], 2 * TABLE1.tuned()
    )
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"format_version": 99, "sigmas": named}))
    with pytest.raises(OdobenchError, match=r"other\.json.*format_version 99"):
        load_sigmas(str(other))


@pytest.mark.parametrize(
    ("cls", "payload"),
    [
        (TuneResult, {"sigmas": {}}),
        (TuneResult, {"format_version": 0, "sigmas": {}}),
        (ValidationResult, {"format_version": "1", "e_rp": 0.1}),
        (ComparisonResult, {"format_version": 1}),  # before seeds and intervals
    ],
)
def test_results_of_another_format_version_are_refused(cls, payload):
    with pytest.raises(OdobenchError, match=r"runs/x\.json: .*format_version"):
        cls.from_json(payload, "runs/x.json")


def test_an_interrupted_write_leaves_no_half_file(tmp_path):
    target = tmp_path / "result.json"
    write_json_atomic(target, {"ok": 1})
    with pytest.raises(TypeError):
        write_json_atomic(target, {"bad": object()})
    assert json.loads(target.read_text()) == {"ok": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["result.json"]


def test_tune_and_validate_commands_small_real_run(
    tmp_path, drive_cache, datasets, odobench_cli, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "tune"
    r = odobench_cli(
        "tune",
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
    )
    assert r.returncode == 0, r.stderr
    result = json.loads((out / "result.json").read_text())
    assert json.loads(r.stdout) == result
    keys = {
        "format_version",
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
    assert TuneResult.from_json(result).to_json() == result
    for name in ("convergence.png", "error_bands.png", "bundles.png"):
        assert (out / name).stat().st_size > 10000
    assert not (tmp_path / "report.log").exists()
    v = odobench_cli(
        "validate",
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
        "--out",
        tmp_path / "validated",
    )
    assert v.returncode == 0, v.stderr
    n_cases = len(datasets["DSE"].cases)
    assert len(list((tmp_path / "tum").glob("DSE-*.rep0[01].tuned.tum"))) == 2 * n_cases
    row = json.loads(v.stdout)
    assert json.loads((tmp_path / "validated" / "validate.json").read_text()) == row
    assert row.pop("format_version") == FORMAT_VERSION
    about = {k: row.pop(k) for k in ValidationResult.ABOUT}  # what was validated
    assert about == {
        "sensors": "real-um7",
        "world": {"name": "realistic", "hash": load_world("realistic").content_hash},
        "dataset": "DSE",
        "sigmas": str(out / "result.json"),
        "seed": 1,
        "reps": 2,
        "reps_trace": [],
        "test_cases": n_cases,
    }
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
    stale = tmp_path / "stale.json"
    stale.write_text(json.dumps({**result, "format_version": FORMAT_VERSION + 1}))
    r = odobench_cli("validate", "--sensors", "real-um7", "--sigmas", stale, "--dataset", "DSE")
    assert r.returncode == 2 and "stale.json" in r.stderr and "format_version" in r.stderr


def few_cases(monkeypatch, module, datasets, n={"DSE": 2, "DSA": 3}):  # noqa: B006
    """The study in ``module`` loads the first few cases of each dataset (fast runs)."""
    few = {d: SimpleNamespace(cases=datasets[d].cases[:k]) for d, k in n.items()}
    monkeypatch.setattr(
        module, "load_dataset", lambda name, **kw: few[getattr(name, "value", name)]
    )
    return few


def test_compare_over_seeds_is_paired_and_summarized(
    tmp_path, drive_cache, datasets, odobench_cli, monkeypatch
):
    """compare --seeds 2 (few cases): the JSON's shape as specified; per seed the
    three candidates are validated in one call on that seed's validation noise, each dataset
    with the repetitions its tuning chose (--reps auto); seeds differ; intervals bracket the
    medians; the typed result reads its own JSON back."""
    from odobench.optimize.studies import common
    from odobench.optimize.studies import compare as compare_study
    from odobench.optimize.tuning.results import COMPARISON_FORMAT_VERSION

    datasets = few_cases(monkeypatch, common, datasets)
    chosen = {len(datasets["DSE"].cases): 1, len(datasets["DSA"].cases): 2}
    monkeypatch.setattr(tune_module, "choose_reps", lambda cases, *a, **k: (chosen[len(cases)], []))
    calls = []

    def spy(cases, config, sigmas, *, reps, seed, **kwargs):
        calls.append((config.name, len(cases), reps, seed, sigmas.shape))
        return tune_module.validate(cases, config, sigmas, reps=reps, seed=seed, **kwargs)

    monkeypatch.setattr(compare_study, "validate", spy)
    out = tmp_path / "cmp"
    cfgs = ("W5-S3-G6",)  # --sensors repeated: test_commands_refuse_bad_input, and the study
    r = odobench_cli(
        "compare",
        *("--sensors", cfgs[0]),
        *("--seeds", 2, "--seed", 7, "--out", out, "--particles", 3, "--iters", 1),
        *("--reps", "auto", "--json", "--cache", drive_cache),
    )
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert report == json.loads((out / "compare.json").read_text())
    assert ComparisonResult.from_json(report).to_json() == report
    assert report["format_version"] == COMPARISON_FORMAT_VERSION
    assert report["seeds"] == 2
    assert {"particles": 3, "iterations": 1, "reps": "auto"}.items() <= report["budget"].items()
    assert set(report["sensors"]) == set(cfgs)
    metrics = {
        "e_rp",
        "e_rtheta_deg_per_m",
        "end_pos_mean_m",
        "end_pos_median_m",
        "end_pos_p95_m",
        "end_yaw_mean_deg",
        "lost_share",
    }
    # one call per configuration, seed and validation set, with all three candidates
    n_dsa, n_dse = len(datasets["DSA"].cases), len(datasets["DSE"].cases)
    assert sorted(calls) == sorted(
        (cfg, n, chosen[n], seed, (3, 7)) for cfg in cfgs for seed in (7, 8) for n in (n_dsa, n_dse)
    )
    for cfg, entry in report["sensors"].items():
        assert {"validation", "paired", "tuning"} <= set(entry)
        assert set(entry["validation"]) == {"DSA", "DSE"}
        for on, table in entry["validation"].items():
            assert set(table) == {"table1", "DSE-tuned", "DSA-tuned"}
            for cand in table.values():
                assert set(cand) == metrics
                for v in cand.values():
                    assert v["lo"] <= v["median"] <= v["hi"] and len(v["per_seed"]) == 2
            pr = entry["paired"][on]
            assert pr["ratio"]["lo"] <= pr["ratio"]["median"] <= pr["ratio"]["hi"]
            assert 0 <= pr["within_20pct_share"] <= 1
            dse = [s["validation"][on]["DSE-tuned"]["e_rp"] for s in entry["per_seed"]]
            dsa = [s["validation"][on]["DSA-tuned"]["e_rp"] for s in entry["per_seed"]]
            assert pr["ratios"] == pytest.approx([a / b for a, b in zip(dse, dsa, strict=True)])
            # seeds differ: Table 1 (the same σ's) scores differently on each seed's noise
            t1 = table["table1"]["e_rp"]["per_seed"]
            assert t1[0] != t1[1]
        assert set(entry["tuning"]) == {"DSE", "DSA"}
        for t in entry["tuning"].values():
            assert t["filter_steps"] > 0 and t["wall_s"] >= 0
            assert len(t["filter_steps_per_seed"]) == 2
        assert entry["tuning"]["DSE"]["filter_steps"] < entry["tuning"]["DSA"]["filter_steps"]
        for seed in (7, 8):
            for d in ("DSE", "DSA"):
                rec = json.loads(
                    (out / cfg / f"seed-{seed}" / f"tune-{d}" / "result.json").read_text()
                )
                assert (rec["seed"], rec["noise_seed"]) == (seed, noise_seed(seed, "tune"))
                assert rec["reps"] == chosen[len(datasets[d].cases)]
        assert (out / f"compare-{cfg}.png").exists()
    md = (out / "compare.md").read_text()
    assert "## W5-S3-G6" in md and "compare-W5-S3-G6.png" in md
    assert md.count("| **") == 4  # four claims, each with a verdict
    assert report["chi2_expectations"] == {"nis_mean": 9, "nees_mean": 3}


def test_a_longer_pso_run_passes_through_the_shorter_one(datasets):
    """Same seed: the best σ's after 2 of 4 iterations are a 2-iteration run's result."""
    cases = datasets["DSE"].cases[:2]
    config = SensorConfig.parse("real-um7")
    from odobench.sim.drive import default_vehicle

    r_xy = default_vehicle().geometry.r_xy
    runs = {
        n: tune(
            cases,
            config,
            TuneSettings(particles=3, iterations=n, reps=1, seed=3),
            r_xy=r_xy,
            dataset="DSE",
        ).record
        for n in (2, 4)
    }
    long, short = runs[4], runs[2]
    assert len(long.trajectory) == 4 and len(short.trajectory) == 2
    np.testing.assert_array_equal(long.sigmas_at(2), short.sigmas)
    np.testing.assert_array_equal(short.sigmas_at(2), short.sigmas)
    np.testing.assert_array_equal(long.sigmas_at(4), long.sigmas)
    same = ("iteration", "best_cost", "filter_steps", "sigmas")  # all but the wall time
    for a, b in zip(long.trajectory[:2], short.trajectory, strict=True):
        assert {k: a[k] for k in same} == {k: b[k] for k in same}
    assert [t["best_cost"] for t in long.trajectory] == list(long.cost_history)
    assert TuneResult.from_json(long.to_json()).to_json() == long.to_json()


def test_budget_study_small_real_run(tmp_path, drive_cache, datasets, odobench_cli, monkeypatch):
    from odobench.optimize.studies import common
    from odobench.optimize.tuning.results import BUDGETS, BudgetStudyResult

    few_cases(monkeypatch, common, datasets)

    out = tmp_path / "budget"
    r = odobench_cli(
        "budget",
        *("--sensors", "W5-S3-G6", "--seeds", 2, "--out", out, "--particles", 2),
        *("--iters", 2, "--reps", 2, "--json", "--cache", drive_cache),
    )
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert report == json.loads((out / "budget.json").read_text())
    assert BudgetStudyResult.from_json(report).to_json() == report
    assert report["seeds"] == 2 and list(report["budgets"]) == list(BUDGETS)
    shape = {n: (b["iterations"], b["reps"]) for n, b in report["budgets"].items()}
    assert shape == {
        "iters/2": (1, 2),
        "default": (2, 2),
        "iters*2": (4, 2),
        "reps/2": (2, 1),
        "reps*2": (2, 4),
    }
    for name, b in report["budgets"].items():
        for on in ("DSA", "DSE"):
            v = b["validation"][on]["e_rp"]
            assert v["lo"] <= v["median"] <= v["hi"]
            ratio = b["paired_to_default"][on]["ratio"]
            if name == "default":
                assert ratio["median"] == 1.0
        assert b["filter_steps"]["median"] > 0
    steps = {n: b["filter_steps"]["median"] for n, b in report["budgets"].items()}
    assert steps["iters/2"] < steps["default"] < steps["iters*2"]
    assert steps["reps/2"] < steps["default"] < steps["reps*2"]
    for seed in (0, 1):
        for run in ("tune-iters-x2", "tune-reps-half", "tune-reps-x2"):
            assert (out / f"seed-{seed}" / run / "result.json").exists()
    assert (out / "convergence.png").exists() and (out / "budget.png").exists()
    md = (out / "budget.md").read_text()
    assert all(f"| {name} |" in md for name in BUDGETS) and "budget.png" in md


ATTRIBUTE = ("attribute", "--sensors", "real-um7", "--sigmas", "table1", "--dataset", "DSE")


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (("tune", "--sensors", "W9-S1-G1", "--dataset", "DSE", "--out", "X"), "wheel class"),
        (("tune", "--sensors", "real-um7", "--dataset", "DSX", "--out", "X"), "DSA or DSE"),
        (
            ("tune", "--sensors", "real-um7", "--dataset", "DSE", "--out", "X", "--particles", 0),
            "particles",
        ),
        (
            ("validate", "--sensors", "real-um7", "--sigmas", "nope.json", "--dataset", "DSA"),
            "neither",
        ),
        (("compare", "--out", "X", "--seeds", 0), "--seeds must be an integer in 1..100"),
        (("compare", "--out", "X", "--seeds", 101), "--seeds must be an integer in 1..100"),
        (("compare", "--out", "X", "--sensors", "real-um7", "--sensors", "W9-S1-G1"), "wheel"),
        (("compare", "--out", "X", "--sensors", "W1-S1-G1", "--sensors", "W1-S1-G1"), "twice"),
        (("compare", "--out", "X", "--seed", 2**32 - 1, "--seeds", 2), "seed must be"),
        (("budget", "--out", "X", "--seeds", 0), "--seeds must be"),
        (
            ("budget", "--out", "X", "--reps", "auto"),
            "--reps: invalid int value: 'auto'",
        ),  # a count
        (("budget", "--out", "X", "--sensors", "nope"), "sensor"),
        (
            (*ATTRIBUTE, "--against", "nope.json", "--out", "X"),
            "--against: 'nope.json' is neither",
        ),
        ((*ATTRIBUTE, "--against", "table1", "--cases", -1, "--out", "X"), "--cases must be"),
    ],
)
def test_commands_refuse_bad_input(tmp_path, monkeypatch, odobench_cli, args, match):
    monkeypatch.chdir(tmp_path)
    r = odobench_cli(*args)
    assert r.returncode == 2 and match in r.stderr
    assert not (tmp_path / "X").exists()
    assert os.listdir(tmp_path) == []
