"""The sweep on Dask: same results as serial, resumable, a real scheduler, bad input."""

import json
import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path

import pytest

from odobench.errors import OdobenchError
from odobench.optimize.report.sweep_report import consistency, consistency_medians
from odobench.optimize.tuning.metrics import SCALARS as CRITERIA
from odobench.optimize.tuning.results import FORMAT_VERSION, TaskResult
from odobench.optimize.tuning.sweep import (
    SweepDir,
    SweepSpec,
    connect,
    longest_last_cells,
    parse_classes,
    run_sweep,
    spread_order,
    stored_identity,
    task_name,
)
from odobench.optimize.tuning.sweep_rows import SweepRow

ROOT = Path(__file__).resolve().parents[2]
TINY = dict(particles=2, iterations=1, reps=1, seed=3)
SPEC = SweepSpec(wheel=(1, 5), steer=(2, 5), gyro=(3, 6), **TINY)  # 2 × 2 × 2
SMALL = SweepSpec(wheel=(5,), steer=(2,), gyro=(3,), **TINY)  # 1 cell: 2 tasks (none, DSE)


@pytest.fixture(scope="module")
def serial(tmp_path_factory, datasets):
    out = tmp_path_factory.mktemp("serial")
    summary = run_sweep(SPEC, out)
    assert summary == {"ran": 16, "skipped": 0, "failed": {}}
    return out


def same_results(a: Path, b: Path, spec: SweepSpec) -> None:
    """The task files of ``spec`` in the two sweep directories hold the same numbers (all but
    the tuning's wall time)."""
    for task in spec.tasks():
        x, y = (json.loads((d / "tasks" / f"{task.name}.json").read_text()) for d in (a, b))
        for r in (x, y):
            if r["tuning"] is not None:
                r["tuning"].pop("wall_s")
        assert x == y, task.name


def replay(directory: Path):
    """A task function that returns the result a sweep in ``directory`` already computed
    (for tests of the bookkeeping, not of the numbers); it records the tasks it ran."""

    def task_fn(task):
        task_fn.ran.append(task.name)
        path = directory / "tasks" / f"{task.name}.json"
        return TaskResult.from_json(json.loads(path.read_text()), str(path))

    task_fn.ran = []
    return task_fn


@pytest.fixture(scope="module")
def small(tmp_path_factory, datasets):
    out = tmp_path_factory.mktemp("small")
    assert run_sweep(SMALL, out) == {"ran": 2, "skipped": 0, "failed": {}}
    return out


def test_local_cluster_gives_exactly_the_serial_results_small(small, tmp_path):
    """A LocalCluster (two worker threads) computes what the serial run did."""
    with connect(None, workers=2, processes=False) as client:
        summary = run_sweep(SMALL, tmp_path, client=client)
    assert summary == {"ran": 2, "skipped": 0, "failed": {}}
    same_results(tmp_path, small, SMALL)
    assert (tmp_path / "results.csv").read_text() == (small / "results.csv").read_text()


@pytest.mark.slow
def test_local_cluster_gives_exactly_the_serial_results(serial, tmp_path):
    with connect(None, workers=2, processes=False) as client:
        summary = run_sweep(SPEC, tmp_path, client=client)
    assert summary["ran"] == 16 and not summary["failed"]
    assert (tmp_path / "results.csv").read_text() == (serial / "results.csv").read_text()
    rows = SweepDir(tmp_path, SPEC).rows()
    assert len(rows) == 8 * 2 * 2  # cells × (untuned, DSE-tuned) × validation sets
    assert {
        "wheel",
        "steer",
        "gyro",
        "tuned_on",
        "validated_on",
        "e_rp",
        "e_rtheta_deg_per_m",
        "end_pos_mean_m",
        "lost_share",
        "nis_mean",
        "nees_mean",
    } <= set(asdict(rows[0]))
    header = (tmp_path / "results.csv").read_text().splitlines()[0].split(",")
    assert {"diverged_share", "lost_share", "nis_mean", "nees_mean"} <= set(header)


def test_resume_runs_only_what_is_missing(small, tmp_path):
    out = tmp_path / "resumed"
    shutil.copytree(small, out)
    tasks = sorted((out / "tasks").iterdir())
    tasks[0].unlink()
    kept = {p.name: p.stat().st_mtime_ns for p in tasks[1:]}
    recompute = replay(small)
    summary = run_sweep(SMALL, out, task_fn=recompute)
    assert summary == {"ran": 1, "skipped": 1, "failed": {}}
    assert recompute.ran == [tasks[0].stem]
    assert all((out / "tasks" / n).stat().st_mtime_ns == t for n, t in kept.items())
    assert (out / "results.csv").read_text() == (small / "results.csv").read_text()


def test_every_prefix_of_the_paper_grids_run_order_samples_each_class_evenly():
    """spread_order on the 5 × 5 × 8 grid: a permutation in which, after any number of cells,
    the counts of a factor's classes differ by at most 2 (1 for the steering classes), and the
    first 40 cells hold every wheel and steering class 8 times and every gyro class 5 times."""
    grid = SweepSpec(wheel=(1, 2, 3, 4, 5), steer=(1, 2, 3, 4, 5), gyro=tuple(range(1, 9)))
    order = spread_order(grid.cells)
    assert sorted(order) == sorted(grid.cells) and order == spread_order(grid.cells)
    counts = [dict.fromkeys(v, 0) for v in (grid.wheel, grid.steer, grid.gyro)]
    for n, cell in enumerate(order, 1):
        for f, c in enumerate(cell):
            counts[f][c] += 1
        spreads = [max(k.values()) - min(k.values()) for k in counts]
        assert spreads[0] <= 2 and spreads[1] <= 1 and spreads[2] <= 2, (n, spreads)
        if n == 40:
            assert [set(k.values()) for k in counts] == [{8}, {8}, {5}]


def test_a_resumed_grid_fills_in_around_the_cells_it_has():
    """With the seed band's cells W3-S3-G1…8 done (what ``odobench sensitivity`` runs first),
    the order first takes cells of the other wheel and steering classes until the counts are
    level (32 cells), and from there keeps every sensor's counts within 3."""
    grid = SweepSpec(wheel=(1, 2, 3, 4, 5), steer=(1, 2, 3, 4, 5), gyro=tuple(range(1, 9)))
    band = [(3, 3, g) for g in range(1, 9)]
    order = spread_order([c for c in grid.cells if c not in band], done=band)
    assert sorted(order + band) == sorted(grid.cells)
    assert all(w != 3 and s != 3 for w, s, _ in order[:32])
    counts = [dict.fromkeys(v, 0) for v in (grid.wheel, grid.steer, grid.gyro)]
    for cell in band:
        for f, c in enumerate(cell):
            counts[f][c] += 1
    for n, cell in enumerate(order, 1):
        for f, c in enumerate(cell):
            counts[f][c] += 1
        if n >= 32:
            assert all(max(k.values()) - min(k.values()) <= 3 for k in counts), n


def relabelled(directory: Path):
    """A task function for tests of the bookkeeping: every task gets the result the one-cell
    sweep in ``directory`` computed for its tuning, under the task's own name, cell and seed
    (real numbers, not this cell's); it records the tasks it ran."""

    def task_fn(task):
        task_fn.ran.append(task.name)
        path = directory / "tasks" / f"{task_name(SMALL.cells[0], task.tuned_on)}.json"
        result = TaskResult.from_json(json.loads(path.read_text()), str(path))
        return replace(result, name=task.name, cell=task.cell, seed=task.seed)

    task_fn.ran = []
    return task_fn


def in_run_order(cells: list, tail: int = 2) -> list[str]:
    """The tasks of ``cells`` (in spread order) as one worker runs them: each cell's tuning
    before its untuned row, and in the last ``tail`` cells every tuning before the rows."""
    head = [task_name(c, t) for c in cells[:-tail] for t in ("DSE", "none")]
    return head + [task_name(c, t) for t in ("DSE", "none") for c in cells[-tail:]]


def test_a_sweep_runs_its_cells_in_the_spread_order(small, tmp_path):
    recompute = relabelled(small)
    first = tmp_path / "first"
    assert run_sweep(SPEC, first, task_fn=recompute)["ran"] == 16
    assert recompute.ran == in_run_order(spread_order(SPEC.cells))
    # resumed: a begun cell's missing task first, then the rest spread around what is done
    resumed = tmp_path / "resumed"
    shutil.copytree(first, resumed)
    whole, begun = spread_order(SPEC.cells)[-1], spread_order(SPEC.cells)[-2]
    for path in (resumed / "tasks").iterdir():
        if path.stem not in (
            *(task_name(whole, t) for t in ("none", "DSE")),
            task_name(begun, "none"),
        ):
            path.unlink()
    recompute = relabelled(small)
    run_sweep(SPEC, resumed, task_fn=recompute)
    rest = [c for c in SPEC.cells if c not in (whole, begun)]
    expected = [task_name(begun, "DSE"), *in_run_order(spread_order(rest, done=[whole, begun]))]
    assert recompute.ran == expected
    assert (resumed / "results.csv").read_text() == (first / "results.csv").read_text()


def test_a_failing_task_is_retried_by_the_next_run(small, tmp_path):
    done = replay(small)

    def flaky(task):
        if task.name == "W5-S2-G3.DSE":
            raise RuntimeError("worker lost")
        return done(task)

    first = run_sweep(SMALL, tmp_path, task_fn=flaky)
    assert list(first["failed"]) == ["W5-S2-G3.DSE"] and first["ran"] == 1
    assert not (tmp_path / "tasks" / "W5-S2-G3.DSE.json").exists()
    second = run_sweep(SMALL, tmp_path, task_fn=done)
    assert second == {"ran": 1, "skipped": 1, "failed": {}}
    assert done.ran[-1] == "W5-S2-G3.DSE" and len(done.ran) == 2
    assert (tmp_path / "results.csv").read_text() == (small / "results.csv").read_text()


@pytest.mark.slow  # a scheduler and a worker process of their own (the quiet-monitor test runs
# local processes in the default suite)
def test_real_scheduler_and_worker_processes(tmp_path, drive_cache, small, odobench_cli):
    env = {**os.environ, "ODOBENCH_CACHE": str(drive_cache)}
    dask = str(Path(sys.executable).parent / "dask")
    scheduler_file = tmp_path / "scheduler.json"
    procs = [
        subprocess.Popen(
            [
                dask,
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                str(scheduler_file),
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env=env,
        )
    ]
    try:
        for _ in range(100):
            if scheduler_file.exists() and scheduler_file.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(scheduler_file.read_text())["address"]
        procs.append(
            subprocess.Popen(
                [dask, "worker", address, "--nthreads", "1", "--nworkers", "1", "--no-dashboard"],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                env=env,
            )
        )
        out = tmp_path / "sweep"
        r = odobench_cli(
            "sweep",
            "--out",
            out,
            "--wheel",
            "5",
            "--steer",
            "2",
            "--gyro",
            "3",
            "--particles",
            "2",
            "--iters",
            "1",
            "--reps",
            "1",
            "--seed",
            "3",
            "--scheduler",
            address,
            "--json",
        )
        assert r.returncode == 0, r.stderr
        summary = json.loads(r.stdout)
        assert summary["ran"] == 2 and not summary["failed"]
        assert (out / "results.csv").read_text().count("\n") == 1 + 4
        assert (out / "report.md").exists() and (out / "sweep_DSA.png").exists()
        same_results(out, small, SMALL)  # the worker process computed what the serial run did
    finally:
        for p in procs[::-1]:
            p.terminate()
            p.wait(timeout=30)


def test_unreachable_scheduler_is_one_error_naming_it():
    with pytest.raises(OdobenchError, match=r"scheduler 'tcp://127.0.0.1:9' is not reachable"):
        connect("tcp://127.0.0.1:9", timeout="1s")


@pytest.mark.slow
def test_unreachable_scheduler_fails_within_the_default_timeout():
    with pytest.raises(OdobenchError, match="not reachable"):
        connect("tcp://127.0.0.1:9")


@pytest.mark.parametrize(
    ("text", "match"),
    [("", "malformed"), ("1-x", "malformed"), ("5-3", "empty range"), ("9", "do not exist")],
)
def test_bad_class_lists(text, match):
    with pytest.raises(OdobenchError, match=match):
        parse_classes(text, "wheel", range(1, 6))


def test_a_directory_of_another_sweep_is_refused(small, tmp_path):
    other = SweepSpec(wheel=(5,), steer=(2,), gyro=(3,), **{**TINY, "seed": 4})
    before = (small / "results.csv").read_text()
    with pytest.raises(OdobenchError, match="another sweep"):
        run_sweep(other, small)
    assert (small / "results.csv").read_text() == before
    stray = tmp_path / "stray"
    stray.mkdir()
    (stray / "notes.txt").write_text("mine")
    with pytest.raises(OdobenchError, match="not empty"):
        run_sweep(SPEC, stray)
    with pytest.raises(OdobenchError, match="empty"):
        SweepSpec(wheel=(), steer=(1,), gyro=(1,))


def test_consistency_findings_name_the_cells_that_lose_filters():
    def row(wheel, tuned_on, lost, nis, nees):
        criteria = dict.fromkeys(CRITERIA, 0.0) | dict(
            lost_share=lost, nis_mean=nis, nees_mean=nees
        )
        return SweepRow.of((wheel, 2, 3), tuned_on, "DSA", criteria)

    rows = [
        row(1, "none", 0.0, 8.0, 2.0),
        row(5, "none", 0.25, 12.0, 6.0),
        row(1, "DSE", 0.0, 9.0, 3.0),
        row(5, "DSE", 0.0, 11.0, 5.0),
    ]
    medians = {(m["tuned_on"], m["validated_on"]): m for m in consistency_medians(rows)}
    assert (medians[("none", "DSA")]["nis_median"], medians[("DSE", "DSA")]["nees_median"]) == (
        10.0,
        4.0,
    )
    dse, untuned = consistency(rows)  # one statement per tuning, the cells losing filters named
    assert "W5-S2-G3" in untuned and "W5" not in dse.split(";")[0]


def _set_e_rp(path, value):
    result = json.loads(path.read_text())
    result["validation"]["DSA"]["e_rp"] = value
    path.write_text(json.dumps(result))


def _bad_copy(small, tmp_path, edit):
    out = tmp_path / "edited"
    shutil.copytree(small, out)
    tasks = sorted((out / "tasks").glob("*.json"))
    edit(tasks)
    return out


@pytest.mark.parametrize(
    ("edit", "problem"),
    [
        (lambda t: t[0].write_text(t[0].read_text()[:40]), "unreadable"),
        (lambda t: shutil.copy(t[1], t[0]), "has name"),
        (
            lambda t: _set_e_rp(t[0], float("nan")),
            "e_rp = nan",
        ),
        (
            lambda t: t[0].write_text(
                json.dumps({**json.loads(t[0].read_text()), "budget": {"particles": 99}})
            ),
            "budget",
        ),
        (
            lambda t: t[0].write_text(
                json.dumps({**json.loads(t[0].read_text()), "format_version": FORMAT_VERSION + 1})
            ),
            f"format_version {FORMAT_VERSION + 1}",
        ),
        (
            lambda t: t[0].write_text(
                json.dumps(
                    {k: v for k, v in json.loads(t[0].read_text()).items() if k != "format_version"}
                )
            ),
            "format_version None",
        ),
    ],
    ids=["truncated", "another cell's", "nan e_rp", "another budget", "newer", "older"],
)
def test_a_bad_task_file_is_reported_and_recomputed(small, tmp_path, capsys, edit, problem):
    out = _bad_copy(small, tmp_path, edit)
    recompute = replay(small)
    summary = run_sweep(SMALL, out, task_fn=recompute)
    assert summary["ran"] == 1 and summary["skipped"] == 1 and not summary["failed"]
    assert recompute.ran == [sorted(t.name for t in SMALL.tasks())[0]]
    assert problem in capsys.readouterr().err
    assert len(list((out / "tasks").glob("*.bad"))) == 1
    assert (out / "results.csv").read_text() == (small / "results.csv").read_text()
    assert not list(out.glob(".*.tmp"))


def test_two_sweeps_on_one_directory_are_refused(small, tmp_path):
    out = tmp_path / "busy"
    shutil.copytree(small, out)
    with SweepDir(out, SMALL).lock(), pytest.raises(OdobenchError, match="in use by another"):
        run_sweep(SMALL, out)
    assert run_sweep(SMALL, out)["skipped"] == 2  # released


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["--workers", "-2"], r"--workers must be an integer in 1\.\.256, got -2"),
        (["--workers", "0"], r"--workers must be an integer in 1\.\.256, got 0"),
        (["--scheduler", "garbage"], r"--scheduler must look like tcp://HOST:PORT"),
        (["--tune-on", "DSE,DSE"], r"tune_on names a dataset twice"),
    ],
)
def test_bad_sweep_arguments_fail_before_any_work(tmp_path, odobench_cli, args, match):
    r = odobench_cli("sweep", "--out", tmp_path / "s", *args)
    assert r.returncode == 2, r.stderr
    assert re.search(match, r.stderr) and "Traceback" not in r.stderr
    assert not (tmp_path / "s").exists()


def test_the_local_cluster_listens_on_loopback_only():
    with connect(None, workers=1) as client:
        assert client.scheduler.address.startswith("tcp://127.0.0.1:")
        assert client.dashboard_link.startswith("http://127.0.0.1:")
        worker_addresses = list(client.scheduler_info()["workers"])
        assert worker_addresses and all(a.startswith("tcp://127.0.0.1:") for a in worker_addresses)


def test_the_optimizer_is_part_of_a_sweeps_and_a_tasks_identity(tmp_path):
    """A sweep with another optimizer reuses neither the directory nor a task file; a
    directory and task files written before the optimizer was recorded are PSO's."""
    import numpy as np

    from odobench.estimator.noise import TABLE1
    from odobench.optimize.tuning.metrics import SCALARS
    from odobench.optimize.tuning.sweep import task_problem

    cma = SweepSpec(wheel=(5,), steer=(2,), gyro=(3,), **TINY, optimizer="cmaes")
    assert cma.identity()["optimizer"] == "cmaes" and SMALL.identity()["optimizer"] == "pso"
    task = next(t for t in SMALL.tasks() if t.tuned_on == "DSE")
    assert task.optimizer == "pso"
    assert {t.optimizer for t in cma.tasks()} == {"cmaes"}
    row = {key: 0.5 for key in SCALARS}
    result = TaskResult(
        name=task.name,
        cell=task.cell,
        tuned_on=task.tuned_on,
        seed=task.seed,
        budget=task.budget,
        tuning=None,
        sigmas=np.asarray(TABLE1.tuned()),
        validation={"DSA": row, "DSE": row},
        world={"name": "realistic", "hash": task.world_hash},
    ).to_json()
    assert task_problem(result, task) is None
    cma_task = next(t for t in cma.tasks() if t.name == task.name)
    assert "has optimizer 'pso', the task 'cmaes'" in task_problem(result, cma_task)
    older = {k: v for k, v in result.items() if k != "optimizer"}
    assert task_problem(older, task) is None
    # sweep.json: one written before the optimizer was recorded holds a PSO sweep
    out = tmp_path / "old"
    out.mkdir()
    identity = {k: v for k, v in SMALL.identity().items() if k != "optimizer"}
    (out / "sweep.json").write_text(json.dumps({"identity": identity}))
    SweepDir(out, SMALL)  # accepted
    with pytest.raises(OdobenchError, match="another sweep"):
        SweepDir(out, cma)
    with pytest.raises(OdobenchError, match="optimizer must be one of"):
        SweepSpec(wheel=(5,), steer=(2,), gyro=(3,), optimizer="nope")


def test_a_cell_of_two_sweeps_has_two_dask_keys():
    """One client runs the grid and the seed-band subset of `odobench sensitivity`: the same
    cell at another sweep seed (or budget) is another task and must not share its key."""
    from dataclasses import replace

    from odobench.optimize.tuning.sweep import task_key

    a = SMALL.tasks()[1]
    b = replace(SMALL, seed=SMALL.seed + 1).tasks()[1]
    c = replace(SMALL, iterations=2).tasks()[1]
    assert a.name == b.name == c.name
    assert len({task_key(a), task_key(b), task_key(c)}) == 3
    assert task_key(a) == task_key(SMALL.tasks()[1])


def _monitor_intervals(dask_worker=None, dask_scheduler=None) -> dict:
    """The monitors' intervals a Dask server runs: its configuration's (read as a worker
    process starts) and its loop's tick and system monitor callbacks (ms)."""
    import dask

    from odobench.optimize.tuning.sweep import QUIET_MONITORS

    server = dask_worker or dask_scheduler
    callbacks = {k: server.periodic_callbacks[k].callback_time for k in ("tick", "monitor")}
    config = {key: dask.config.get(key) for key in QUIET_MONITORS}
    return {"callbacks_ms": callbacks, "config": config}


def test_a_local_clusters_scheduler_and_worker_processes_run_the_quiet_monitors():
    from odobench.optimize.tuning.sweep import QUIET_MONITORS

    with connect(None, workers=2) as client:
        on_workers = client.run(_monitor_intervals)
        on_scheduler = client.run_on_scheduler(_monitor_intervals)
    quiet = {"tick": 1000, "monitor": 5000}  # QUIET_MONITORS' 1 s and 5 s
    assert len(on_workers) == 2
    for got in on_workers.values():  # worker processes: their whole configuration
        assert got == {"callbacks_ms": quiet, "config": QUIET_MONITORS}
    assert on_scheduler["callbacks_ms"] == quiet  # in this process: what it started with


def test_a_monitor_interval_the_user_set_is_kept():
    import dask

    from odobench.optimize.tuning.sweep import QUIET_MONITORS, quiet_monitors

    assert quiet_monitors() == QUIET_MONITORS  # Dask's shipped values here
    with dask.config.set({"distributed.admin.tick.interval": "50ms"}):
        kept = quiet_monitors()
    assert "distributed.admin.tick.interval" not in kept and len(kept) == len(QUIET_MONITORS) - 1


def test_the_last_cells_run_longest_first_on_every_worker():
    """Two workers: the last four cells' DSA tunings, then their DSE tunings, then their
    untuned rows; the cells before stay whole, each longest first."""
    spec = SweepSpec(wheel=(1,), steer=(1,), gyro=(1, 2, 3, 4, 5), tune_on=("DSE", "DSA"))
    todo = spec.tasks()  # cell by cell: none, DSE, DSA
    names = [t.name for t in longest_last_cells(todo, workers=2)]
    first = [task_name((1, 1, 1), t) for t in ("DSA", "DSE", "none")]
    tail = [task_name((1, 1, g), t) for t in ("DSA", "DSE", "none") for g in (2, 3, 4, 5)]
    assert names == first + tail


def test_validation_repetitions_are_the_tasks_own_and_older_files_read_as_their_tunings():
    """A budget of 2 repetitions validates on the spec's validation_reps, which its task and
    budget carry; a task file or sweep.json from before validated with its tuning's."""
    spec = SweepSpec(wheel=(1,), steer=(1,), gyro=(1,), reps=2, validation_reps=3, particles=2)
    (task, *_) = spec.tasks()
    assert task.validation_reps == 3 and task.budget["validation_reps"] == 3
    assert stored_identity({"reps": 5})["validation_reps"] == 5
    older = ROOT / "results" / "analysis-budget" / "baseline" / "seed-0" / "tasks"
    payload = json.loads((older / "W3-S3-G1.DSA.json").read_text())
    assert "validation_reps" not in payload["budget"]
    budget = TaskResult.from_json(payload).budget
    assert budget == {**payload["budget"], "validation_reps": payload["budget"]["reps"]}
    with pytest.raises(OdobenchError, match="reps"):
        SweepSpec(wheel=(1,), steer=(1,), gyro=(1,), validation_reps=0)
