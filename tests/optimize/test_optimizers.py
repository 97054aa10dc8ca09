"""PSO, CMA-ES and random search behind one interface: known minima of a cheap vectorized
cost, equal budgets, determinism, the global RNG left alone; --optimizer on the commands."""

import itertools
import json
from types import SimpleNamespace

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.estimator.noise import TUNED
from odobench.optimize.tuning.optimizers import CMAES, OPTIMIZERS, RandomSearch, make_optimizer
from odobench.optimize.tuning.pso import Bounds
from odobench.optimize.tuning.results import TuneResult
from odobench.optimize.tuning.tune import TuneSettings

NAMES = list(OPTIMIZERS)
TARGET = np.array([-1.2, -3.4, -0.5, -2.0, -4.1, -2.7, -1.6])  # log10 σ's inside the box
WEIGHTS = np.array([1.0, 2.0, 0.5, 1.0, 3.0, 1.0, 1.5])
BOX = Bounds(np.full(7, -5.0), np.zeros(7))  # tuning's box
START = np.full(7, -2.5)
# 16 × 60 evaluations: CMA-ES converges, PSO (w 0.7, c 1.5) comes near, random search only
# improves on the start (cost 14.5) by a wide margin
TOLERANCE = {"pso": 0.4, "cmaes": 0.01, "random": 1.5}


def quadratic(x):
    return (WEIGHTS * (x - TARGET) ** 2).sum(axis=1)


def optimizer(name, particles=16):
    return make_optimizer(name, particles, w=0.7, c1=1.5, c2=1.5)


def initial(particles=16, seed=0):
    init = np.random.default_rng(seed).uniform(BOX.lower, BOX.upper, (particles, 7))
    init[0] = START
    return init


class Recorder:
    """The cost, recording each call's points."""

    def __init__(self, cost=quadratic):
        self.cost, self.calls = cost, []

    def __call__(self, x):
        self.calls.append(np.array(x))
        return self.cost(x)


def same_global_rng_state(a, b) -> bool:
    return a[0] == b[0] and np.array_equal(a[1], b[1]) and a[2:] == b[2:]


@pytest.mark.parametrize("name", NAMES)
def test_each_optimizer_finds_a_known_minimum_at_equal_budget(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    state = np.random.get_state()  # noqa: NPY002
    cost = Recorder()
    r = optimizer(name).minimize(cost, BOX, iterations=60, seed=3, init_pos=initial())
    np.testing.assert_allclose(r.best_x, TARGET, atol=TOLERANCE[name])
    assert r.best_cost < 5.0 < quadratic(START[None])[0]
    # equal budget: one call of all particles per iteration
    assert len(cost.calls) == 60 and all(c.shape == (16, 7) for c in cost.calls)
    assert r.evaluations == 16 * 60
    np.testing.assert_array_equal(cost.calls[0][0], START)  # tuning's Table 1 is evaluated
    assert all(BOX.contains(c) for c in cost.calls)
    # one history row per iteration, the best so far, non-increasing
    assert len(r.history) == 60 and r.best_x_history.shape == (60, 7)
    assert all(a >= b for a, b in itertools.pairwise(r.history))
    so_far = np.minimum.accumulate([quadratic(c).min() for c in cost.calls])
    np.testing.assert_array_equal(r.history, so_far)
    np.testing.assert_array_equal(quadratic(r.best_x_history), r.history)
    np.testing.assert_array_equal(r.best_x, r.best_x_history[-1])
    assert r.best_cost == r.history[-1]
    after = np.random.get_state()  # noqa: NPY002
    assert same_global_rng_state(state, after), "numpy's global RNG left as found"
    assert list(tmp_path.iterdir()) == [], "no files left behind"


@pytest.mark.parametrize("name", NAMES)
def test_same_seed_same_run_whatever_the_global_rng(name):
    def run(seed, global_seed):
        np.random.seed(global_seed)  # noqa: NPY002
        return optimizer(name, 8).minimize(
            quadratic, BOX, iterations=10, seed=seed, init_pos=initial(8)
        )

    state = np.random.get_state()  # noqa: NPY002
    try:
        first, again, other = run(5, 0), run(5, 1), run(6, 0)
    finally:
        np.random.set_state(state)  # noqa: NPY002
    np.testing.assert_array_equal(first.best_x_history, again.best_x_history)
    assert first.history == again.history
    assert not np.array_equal(first.best_x_history, other.best_x_history)


@pytest.mark.parametrize("name", NAMES)
def test_a_longer_run_passes_through_the_shorter_one(name):
    """What the budget study relies on: the best after I of 2I iterations is the I-run's."""
    short = optimizer(name, 6).minimize(quadratic, BOX, iterations=5, seed=2, init_pos=initial(6))
    long = optimizer(name, 6).minimize(quadratic, BOX, iterations=10, seed=2, init_pos=initial(6))
    assert long.history[:5] == short.history
    np.testing.assert_array_equal(long.best_x_history[:5], short.best_x_history)


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("name", NAMES)
def test_without_a_start_each_runs_in_the_box(name):
    for particles in (2, 3, 5):  # CMA-ES' smallest populations, too, without warnings
        cost = Recorder()
        r = optimizer(name, particles).minimize(cost, BOX, iterations=3, seed=0)
        assert len(cost.calls) == 3 and all(c.shape == (particles, 7) for c in cost.calls)
        assert all(BOX.contains(c) for c in cost.calls) and r.evaluations == 3 * particles


def test_cmaes_respects_the_bounds_at_a_minimum_outside_them():
    """The minimum lies beyond the box's upper face in three dimensions: every point CMA-ES
    asks for stays in the box, and it comes near the constrained minimum on that face (slowly:
    the library redraws points outside the box, which biases its steps near a face)."""
    outside = TARGET.copy()
    outside[[0, 3, 6]] = [1.5, 2.0, 0.7]
    bounds = Bounds(np.full(7, -5.0), np.array([0.0, 0, 0, 0.5, 0, 0, 0.2]))
    cost = Recorder(lambda x: ((x - outside) ** 2).sum(axis=1))
    start = np.clip(np.full((1, 7), -2.5), bounds.lower, bounds.upper)
    r = CMAES(12).minimize(cost, bounds, iterations=60, seed=1, init_pos=np.repeat(start, 12, 0))
    points = np.concatenate(cost.calls)
    assert points.shape == (12 * 60, 7)
    assert np.all(points >= bounds.lower) and np.all(points <= bounds.upper)
    on_face = np.clip(outside, bounds.lower, bounds.upper)
    least = float(((on_face - outside) ** 2).sum())  # 4.75
    assert least <= r.best_cost < 1.02 * least
    np.testing.assert_allclose(r.best_x, on_face, atol=0.15)


def test_random_search_draws_uniformly_in_the_box_after_its_first_batch():
    cost = Recorder()
    RandomSearch(50).minimize(cost, BOX, iterations=4, seed=0, init_pos=initial(50))
    np.testing.assert_array_equal(cost.calls[0], initial(50))
    later = np.concatenate(cost.calls[1:])
    assert BOX.contains(later)
    np.testing.assert_allclose(later.mean(axis=0), -2.5, atol=0.4)  # 150 draws of U(−5, 0)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: make_optimizer("nope", 4, w=0.7, c1=1.5, c2=1.5), "optimizer must be one of"),
        (lambda: CMAES(1), r"CMA-ES: particles must be an integer >= 2, got 1"),
        (lambda: CMAES(4, sigma0=0.0), "sigma0"),
        (lambda: RandomSearch(0), "particles"),
        (lambda: TuneSettings(optimizer="nope"), r"optimizer must be one of pso, cmaes, random"),
        (lambda: TuneSettings(optimizer=None), "optimizer"),
        (lambda: TuneSettings(optimizer="cmaes", particles=1), "particles"),
        (
            lambda: CMAES(4).minimize(quadratic, BOX, iterations=2, seed=0, init_pos=initial(3)),
            r"init_pos must have shape \(4, 7\)",
        ),
        (
            lambda: RandomSearch(4).minimize(quadratic, BOX, iterations=0, seed=0),
            "iterations must be an integer >= 1",
        ),
        (
            lambda: CMAES(4).minimize(lambda x: np.full(len(x), np.nan), BOX, iterations=1, seed=0),
            "the cost must be finite",
        ),
    ],
)
def test_bad_optimizer_settings_are_refused_by_name(make, match):
    with pytest.raises(OdobenchError, match=match):
        make()


def test_an_older_tune_result_reads_as_pso():
    """A result.json written before the optimizer was recorded (all were PSO's)."""
    payload = {"format_version": 1, "sensors": "real-um7", "dataset": "DSE"}
    payload["sigmas"] = {name: 0.01 for name in TUNED}
    payload |= {key: [0.0] * 7 for key in ("log10_sigmas", "q_diag", "r_diag")}
    payload |= {"cost_history": [1.0], "criterion_before": {}, "criterion_after": {}}
    payload |= {"wall_s": 1.0, "filter_steps": 1, "evaluations": 1, "particles": 1}
    payload |= {"iterations": 1, "reps": 1, "reps_trace": [], "seed": 0, "noise_seed": 0}
    payload |= {"bounds_log10": [[-5.0] * 7, [0.0] * 7], "pso_options": {}, "test_cases": 1}
    payload |= {"versions": {}}
    old = TuneResult.from_json(payload)
    assert old.optimizer == "pso" and old.to_json()["optimizer"] == "pso"
    assert TuneResult.from_json({**payload, "optimizer": "cmaes"}).optimizer == "cmaes"


@pytest.mark.parametrize("command", ["tune", "compare", "budget", "sweep"])
def test_an_unknown_optimizer_fails_before_any_work(command, tmp_path, odobench_cli):
    extra = ["--sensors", "real-um7", "--dataset", "DSE"] if command == "tune" else []
    r = odobench_cli(command, "--out", tmp_path / "out", *extra, "--optimizer", "nope")
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "--optimizer" in lines[0] and "'nope'" in lines[0]
    assert "pso" in lines[0] and "cmaes" in lines[0] and "random" in lines[0]
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("command", ["tune", "compare", "budget", "sweep"])
def test_the_optimizer_reaches_the_settings_of_each_command(command, tmp_path, odobench_cli):
    """CMA-ES needs 2 particles: --particles 1 passes for PSO but not for CMA-ES, so the
    refusal shows --optimizer reached the command's settings (before any work)."""
    extra = ["--sensors", "real-um7", "--dataset", "DSE"] if command == "tune" else []
    args = ["--out", tmp_path / "out", *extra, "--particles", 1, "--optimizer", "cmaes"]
    r = odobench_cli(command, *args)
    assert r.returncode == 2, r.stderr
    assert "CMA-ES: particles must be an integer >= 2, got 1" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_tune_with_cmaes_small_real_run(tmp_path, drive_cache, datasets, odobench_cli, monkeypatch):
    from odobench.optimize.studies import tune as tune_study

    few = SimpleNamespace(cases=datasets["DSE"].cases[:2])
    monkeypatch.setattr(tune_study, "load_dataset", lambda name, **kw: few)
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "tune"
    r = odobench_cli(
        "tune",
        *("--sensors", "real-um7", "--dataset", "DSE", "--out", out, "--optimizer", "cmaes"),
        *("--particles", 3, "--iters", 2, "--reps", 1, "--json", "--cache", drive_cache),
    )
    assert r.returncode == 0, r.stderr
    result = json.loads((out / "result.json").read_text())
    assert json.loads(r.stdout) == result
    assert result["optimizer"] == "cmaes"
    assert result["evaluations"] == 6 and len(result["cost_history"]) == 2
    assert len(result["trajectory"]) == 2
    assert result["criterion_after"]["e_rp"] <= result["criterion_before"]["e_rp"]
    assert TuneResult.from_json(result).to_json() == result
    assert not (tmp_path / "report.log").exists()


def test_steps_to_within_five_percent_of_the_best_is_read_off_the_trajectory():
    """Known answer: the first iteration at or below 1.05 × the best any optimizer found."""
    from odobench.optimize.tuning.results import OptimizerStudyResult, steps_to_reach

    def run(costs):
        trajectory = [
            {"iteration": i + 1, "best_cost": c, "filter_steps": 100 * (i + 1), "wall_s": 1.0}
            for i, c in enumerate(costs)
        ]
        validation = {on: {"e_rp": costs[-1]} for on in ("DSA", "DSE")}
        return {
            "filter_steps": trajectory[-1]["filter_steps"],
            "wall_s": 3.0,
            "tuning_criterion": costs[-1],
            "validation": validation,
            "trajectory": trajectory,
        }

    assert steps_to_reach([{"best_cost": 2.0, "filter_steps": 5}], 1.0) is None
    seeds = [
        {"seed": 0, "optimizers": {"pso": run([3.0, 1.04, 1.0]), "cmaes": run([2.0, 1.1, 1.1])}},
        {"seed": 1, "optimizers": {"pso": run([4.0, 2.0, 2.0]), "cmaes": run([2.1, 2.1, 1.0])}},
    ]
    study = OptimizerStudyResult(
        budget={"particles": 1, "iterations": 3, "reps": 1, "seed": 0},
        optimizers=("pso", "cmaes"),
        runs={"real-um7": tuple(seeds)},
    )
    summary = study.summary("real-um7")
    assert summary["pso"]["steps_to_within_5pct_of_best"]["per_seed"] == [200, None]
    assert summary["cmaes"]["steps_to_within_5pct_of_best"]["per_seed"] == [None, 300]
    assert summary["pso"]["steps_to_within_5pct_of_best"]["reached_share"] == 0.5
    assert summary["pso"]["evaluations_to_within_5pct_of_best"]["per_seed"] == [2, None]
    assert summary["pso"]["tuning_criterion_to_best"]["per_seed"] == [1.0, 2.0]
    assert summary["cmaes"]["paired_to_reference"]["tuning"]["ratios"] == [1.1, 0.5]
    assert summary["pso"]["paired_to_reference"]["DSA"]["ratio"]["median"] == 1.0
    report = study.to_json()
    assert OptimizerStudyResult.from_json(json.loads(json.dumps(report))).to_json() == report
    del report["sensors"]["real-um7"]["per_seed"][1]["optimizers"]["cmaes"]
    with pytest.raises(OdobenchError, match="every seed must hold the optimizers"):
        OptimizerStudyResult.from_json(report)


def test_optimizer_study_small_real_run(tmp_path, drive_cache, datasets, odobench_cli, monkeypatch):
    """Every optimizer of a seed tunes on the same tuning noise (Table 1, their shared first
    point, scores the same before tuning) and is validated in one call; the JSON reads back."""
    from odobench.optimize.studies import common

    few = {d: SimpleNamespace(cases=datasets[d].cases[:2]) for d in ("DSE", "DSA")}
    monkeypatch.setattr(common, "load_dataset", lambda name, **kw: few[name])
    out = tmp_path / "opt"
    r = odobench_cli(
        "optimizers",
        *("--sensors", "W3-S3-G2", "--seeds", 2, "--out", out),
        *("--particles", 2, "--iters", 2, "--reps", 1, "--json", "--cache", drive_cache),
    )
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert report == json.loads((out / "optimizers.json").read_text())
    md = (out / "optimizers.md").read_text()
    assert "## W3-S3-G2" in md  # a section per configuration
    assert report["optimizers"] == NAMES and report["seeds"] == 2
    assert list(report["sensors"]) == ["W3-S3-G2"]
    for cfg, entry in report["sensors"].items():
        for seed in entry["per_seed"]:
            results = {
                n: json.loads(
                    (out / cfg / f"seed-{seed['seed']}" / f"tune-{n}" / "result.json").read_text()
                )
                for n in NAMES
            }
            assert {n: res["optimizer"] for n, res in results.items()} == {n: n for n in NAMES}
            before = {res["criterion_before"]["e_rp"] for res in results.values()}
            assert len(before) == 1  # the same tuning noise
            for n, o in seed["optimizers"].items():
                assert o["tuning_criterion"] == results[n]["trajectory"][-1]["best_cost"]
                # Table 1 is every optimizer's first point, as log10 σ's (10**log10 σ may
                # differ from σ in the last bit)
                assert o["tuning_criterion"] <= results[n]["criterion_before"]["e_rp"] * (1 + 1e-12)
        pso = entry["optimizers"]["pso"]
        assert pso["paired_to_reference"]["tuning"]["ratio"]["median"] == 1.0
        best = [
            min(o["tuning_criterion"] for o in s["optimizers"].values()) for s in entry["per_seed"]
        ]
        for o in entry["optimizers"].values():
            assert all(v >= 1.0 for v in o["tuning_criterion_to_best"]["per_seed"])
        assert len(best) == 2
    assert (out / "optimizers.png").exists()


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (("--optimizers", "pso,nope"), "--optimizers: nope"),
        (("--optimizers", "cmaes,random"), "include it"),
        (("--optimizers", "pso,pso"), "twice"),
        (("--sensors", "real-um7", "--sensors", "real-um7"), "twice"),
        (("--particles", 1), "CMA-ES: particles must be an integer >= 2"),
    ],
)
def test_the_optimizer_study_refuses_bad_input_before_any_work(args, match, tmp_path, odobench_cli):
    r = odobench_cli("optimizers", "--out", tmp_path / "out", *args)
    assert r.returncode == 2, r.stderr
    assert match in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_an_optimizer_is_clearly_better_only_with_every_dsa_interval_below_one():
    from odobench.optimize.report.compare_report import clearly_better

    def entry(hi):
        return {"optimizers": {"cmaes": {"paired_to_reference": {"DSA": {"ratio": {"hi": hi}}}}}}

    assert clearly_better({"sensors": {"a": entry(0.95), "b": entry(0.99)}}, "cmaes")
    assert not clearly_better({"sensors": {"a": entry(0.95), "b": entry(1.0)}}, "cmaes")
    assert not clearly_better({"sensors": {"a": entry(2.0), "b": entry(0.5)}}, "cmaes")
