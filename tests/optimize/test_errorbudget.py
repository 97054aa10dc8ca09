"""The error budget on a tiny budget: its entries, real tunings and validations in two worlds,
resume from the task files, the summary's pairing, the report; and the factor ratios on known
rows."""

import json

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.optimize.report.errorbudget import budget_figure, write_budget_markdown
from odobench.optimize.studies.errorbudget import (
    BudgetDir,
    BudgetTask,
    entries,
    run_error_budget,
    summarize,
)
from odobench.optimize.tuning.factor_ratios import dominant, factor_ratios
from odobench.sim.world import load_world

TINY = {"particles": 2, "iterations": 1, "reps": 1}


def test_the_entries_are_the_ends_and_each_source_both_ways():
    world = load_world("realistic")
    labels = [e.label for e in entries(world)]
    assert labels[:2] == ["all", "paper"]
    assert len(labels) == 2 + 2 * len(world.sources_on())
    assert {e.world.content_hash for e in entries(world)} >= {
        world.content_hash,
        load_world("paper").content_hash,
    }


def _run(tmp_path_factory, drive_cache, sources, seeds):
    world = load_world("realistic")
    chosen = [e for e in entries(world) if e.label in sources]
    tasks = [BudgetTask("W5-S2-G4", e, s, **TINY) for e in chosen for s in seeds]
    out = tmp_path_factory.mktemp("errorbudget")
    tuned, fixed = run_error_budget(tasks, out, cache=drive_cache)
    return tasks, out, tuned, fixed


@pytest.fixture(scope="module")
def one_seed(tmp_path_factory, drive_cache):
    """The whole world and one source left out, on one seed."""
    return _run(tmp_path_factory, drive_cache, ("all", "without:rolling_radius"), (0,))


@pytest.fixture(scope="module")
def budget(tmp_path_factory, drive_cache):
    """Both ends and one source both ways, on two seeds."""
    labels = ("all", "paper", "only:rolling_radius", "without:rolling_radius")
    return _run(tmp_path_factory, drive_cache, labels, (0, 1))


def test_a_budget_runs_and_resumes_and_fixes_the_whole_worlds_sigmas(one_seed, drive_cache):
    tasks, out, payloads, fixed = one_seed
    assert len(payloads) == len(fixed) == len(tasks) == 2
    files = sorted((out / "tasks").glob("*.json")) + sorted((out / "fixed").glob("*.json"))
    stamps = [f.stat().st_mtime_ns for f in files]
    again = run_error_budget(tasks, out, cache=drive_cache)  # everything from the files
    assert again == (payloads, fixed) and [f.stat().st_mtime_ns for f in files] == stamps
    # the fixed σ's are the whole world's; the whole world's own is its tuning
    for t in tasks:
        assert fixed[t.name]["sigmas"] == payloads["all.seed-0"]["sigmas"]
    assert fixed["all.seed-0"]["validation"] == payloads["all.seed-0"]["validation"]
    for t in tasks:
        row = payloads[t.name]["validation"]
        assert row["end_pos_mean_m"] > 0 and np.isfinite(row["e_rp"])
        assert payloads[t.name]["world"]["hash"] == t.entry.world.content_hash
    # the same σ's in a world without the source: only the source differs
    assert (
        fixed["without-rolling_radius.seed-0"]["validation"] != payloads["all.seed-0"]["validation"]
    )


@pytest.mark.slow  # eight tunings; the one-seed budget above runs in the default suite
def test_the_summary_pairs_every_entry_on_its_own_seed(budget):
    tasks, out, payloads, fixed = budget
    assert len(payloads) == len(fixed) == len(tasks) == 8
    for t in tasks:
        assert fixed[t.name]["sigmas"] == payloads[f"all.seed-{t.seed}"]["sigmas"]
    summary = summarize(tasks, payloads, fixed)
    assert summary["only:rolling_radius"]["paired_to"] == "paper"
    assert summary["without:rolling_radius"]["paired_to"] == "all"
    # a ratio is per seed, a / b on the same seed
    a = [payloads[f"without-rolling_radius.seed-{s}"]["validation"]["e_rp"] for s in (0, 1)]
    b = [payloads[f"all.seed-{s}"]["validation"]["e_rp"] for s in (0, 1)]
    ratios = summary["without:rolling_radius"]["ratios"]["e_rp"]["ratios"]
    np.testing.assert_allclose(ratios, np.array(a) / np.array(b))
    report = {
        "sensors": "W5-S2-G4",
        "world": {"name": "realistic", "hash": "x"},
        "budget": {**TINY, "optimizer": "pso"},
        "command": "odobench errorbudget …",
        "entries": summary,
    }
    figure = budget_figure(summary, out / "errorbudget.png", "test")
    md = write_budget_markdown(out, report, figure).read_text()
    assert figure.stat().st_size > 10_000 and md.count("| only:rolling_radius |") == 2
    # with the σ's fixed, a source left out of the whole world is paired on σ's and noise
    fixed_ratio = summary["without:rolling_radius"]["fixed"]["ratios"]["e_rp"]["ratios"]
    a = [fixed[f"without-rolling_radius.seed-{s}"]["validation"]["e_rp"] for s in (0, 1)]
    np.testing.assert_allclose(fixed_ratio, np.array(a) / np.array(b))


def test_a_task_file_of_another_task_is_refused(one_seed):
    tasks, out, _, _ = one_seed
    folder = BudgetDir(out)
    path = folder.task_path(tasks[0])
    payload = json.loads(path.read_text())
    payload["seed"] = 99
    path.write_text(json.dumps(payload))
    with pytest.raises(OdobenchError, match="belongs to another task"):
        folder.load(tasks[0])


def test_factor_ratios_on_known_rows():
    # e_rp = 8 with gyro class 1, 1 with class 8, times 2 with wheel class 1; steering neutral
    rows = [
        {"seed": s, "wheel": w, "steer": st, "gyro": g, "tuned_on": "DSE", "validated_on": "DSA",
         "e_rp": (8.0 if g == 1 else 1.0) * (2.0 if w == 1 else 1.0)}
        for s in (0, 1) for w in (1, 5) for st in (1, 5) for g in (1, 8)
    ]  # fmt: skip
    r = factor_ratios(rows, tuned_on="DSE", validated_on="DSA")
    assert r["gyro"]["ratios"] == [8.0] * 8 and r["gyro"]["ratio"]["median"] == 8.0
    assert r["wheel"]["ratio"]["median"] == 2.0 and r["steer"]["ratio"]["median"] == 1.0
    assert dominant(r) == "gyro"  # its ratios are all 8, the wheel's all 2
    close = {**r, "wheel": {**r["wheel"], "ratio": {"median": 7.0, "lo": 6.0, "hi": 9.0}}}
    assert dominant(close) is None  # overlapping intervals: not separable
    with pytest.raises(OdobenchError, match="needs two classes"):
        factor_ratios([x for x in rows if x["gyro"] == 1], tuned_on="DSE", validated_on="DSA")


def test_errorbudget_refuses_what_it_cannot_budget(odobench_cli, tmp_path):
    r = odobench_cli("errorbudget", "--out", tmp_path / "a", "--sources", "rolling_radius,nope")
    assert r.returncode == 2 and "--sources: nope not switched on in world 'realistic'" in r.stderr
    r = odobench_cli("errorbudget", "--out", tmp_path / "b", "--world", "paper")
    assert r.returncode == 2 and "switches no error source on" in r.stderr
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()
