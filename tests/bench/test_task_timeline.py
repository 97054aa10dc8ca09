"""The sweep's task timeline: a known run's parts, and records from real tasks."""

import json
from itertools import count

import pytest
from bench import task_timeline
from bench.task_timeline import TimedTask, summarize, timeline

from odobench.errors import OdobenchError


def test_a_known_run_splits_into_its_busy_share_tail_and_cpu_time():
    """Two workers from 0 to 100 s: A runs tasks 1–41 and 41–91 s, B 2–52 and 52–99 s."""
    records = [
        {"task": "a1", "worker": "A", "start": 1.0, "end": 41.0, "cpu_s": 36.0},
        {"task": "a2", "worker": "A", "start": 41.0, "end": 91.0, "cpu_s": 45.0},
        {"task": "b1", "worker": "B", "start": 2.0, "end": 52.0, "cpu_s": 50.0},
        {"task": "b2", "worker": "B", "start": 52.0, "end": 99.0, "cpu_s": 47.0},
    ]
    assert summarize(records, 0.0, 100.0, workers=2, cells=2) == {
        "workers_seen": 2,
        "task_wall_s": 187.0,
        "task_cpu_s": 178.0,
        "busy_share": 0.935,  # 187 / (2 · 100)
        "cpu_over_wall": 0.952,  # 178 / 187
        "first_start_s": 1.0,
        "tail_s": 9.0,  # A runs out at 91 s
        "steady_cells_per_hour": 77.0,  # 3600 · 2 · 2 / 187
    }


def test_a_worker_that_ran_nothing_was_idle_from_the_start():
    records = [{"task": "a1", "worker": "A", "start": 1.0, "end": 41.0, "cpu_s": 36.0}]
    parts = summarize(records, 0.0, 50.0, workers=2, cells=1)
    assert parts["workers_seen"] == 1 and parts["tail_s"] == 50.0 and parts["busy_share"] == 0.4


def test_no_records_or_no_time_is_an_error_not_a_number():
    with pytest.raises(OdobenchError, match="no task records"):
        summarize([], 0.0, 1.0, workers=1, cells=1)
    record = {"task": "a", "worker": "A", "start": 0.0, "end": 1.0, "cpu_s": 1.0}
    with pytest.raises(OdobenchError, match="not after its start"):
        summarize([record], 5.0, 5.0, workers=1, cells=1)


class Task:
    name = "W1-S1-G1.none"


class Clocks:
    """Stand-ins for ``time.time`` (10, 12.5, 20, 22.5, … s) and ``time.thread_time`` (1, 3, 5,
    … s): every task starts 10 s after the last one started, takes 2.5 s wall and 2 s CPU."""

    def __init__(self):
        self.wall, self.cpu = count(), count()

    def time(self):
        k = next(self.wall)
        return 10.0 * (k // 2 + 1) + 2.5 * (k % 2)

    def thread_time(self):
        return 1.0 + 2.0 * next(self.cpu)


def test_a_timed_task_returns_its_result_and_writes_its_times_once_per_call(tmp_path, monkeypatch):
    clocks = Clocks()
    monkeypatch.setattr(task_timeline.time, "time", clocks.time)
    monkeypatch.setattr(task_timeline.time, "thread_time", clocks.thread_time)
    timed = TimedTask(str(tmp_path), lambda task: task.name.upper())
    assert timed(Task()) == Task.name.upper() and timed(Task()) == Task.name.upper()
    (path,) = tmp_path.glob("*.jsonl")
    lines = path.read_text().splitlines()
    records = timeline(tmp_path)
    worker = records[0]["worker"]
    assert path.stem == worker
    assert records == [
        {"task": Task.name, "worker": worker, "start": 10.0, "end": 12.5, "cpu_s": 2.0},
        {"task": Task.name, "worker": worker, "start": 20.0, "end": 22.5, "cpu_s": 2.0},
    ]
    assert [json.loads(line) for line in lines] == records


def test_a_task_that_raises_leaves_no_record(tmp_path):
    def fails(task):
        raise RuntimeError("task failed")

    with pytest.raises(RuntimeError):
        TimedTask(str(tmp_path), fails)(Task())
    assert timeline(tmp_path) == []


def test_records_of_several_workers_come_back_by_start_time(tmp_path):
    (tmp_path / "1-1.jsonl").write_text(
        json.dumps({"task": "b", "worker": "1-1", "start": 5.0, "end": 6.0, "cpu_s": 1.0}) + "\n"
    )
    (tmp_path / "2-1.jsonl").write_text(
        json.dumps({"task": "a", "worker": "2-1", "start": 1.0, "end": 2.0, "cpu_s": 1.0}) + "\n"
    )
    assert [r["task"] for r in timeline(tmp_path)] == ["a", "b"]


@pytest.mark.slow  # real tasks on a LocalCluster; the stand-in clocks above check the records
def test_timed_tasks_on_a_local_cluster_change_no_result_and_time_every_task(tmp_path, datasets):
    """The sweep part's timing wrapper: the results of the untimed run, one record per task."""
    from odobench.optimize.tuning.sweep import SweepSpec, connect, run_sweep
    from odobench.optimize.tuning.sweep_task import run_task

    small = SweepSpec(wheel=(5,), steer=(2,), gyro=(3,), particles=2, iterations=1, reps=1, seed=3)
    assert run_sweep(small, tmp_path / "serial") == {"ran": 2, "skipped": 0, "failed": {}}
    times = tmp_path / "timeline"
    times.mkdir()
    with connect(None, workers=2, processes=False) as client:
        summary = run_sweep(
            small, tmp_path / "timed", client=client, task_fn=TimedTask(str(times), run_task)
        )
    assert summary == {"ran": 2, "skipped": 0, "failed": {}}
    for task in small.tasks():
        a, b = (
            json.loads((tmp_path / d / "tasks" / f"{task.name}.json").read_text())
            for d in ("serial", "timed")
        )
        for r in (a, b):
            if r["tuning"] is not None:
                r["tuning"].pop("wall_s")
        assert a == b, task.name
    records = timeline(times)
    assert sorted(r["task"] for r in records) == sorted(t.name for t in small.tasks())
