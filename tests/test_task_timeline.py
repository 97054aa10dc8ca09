"""The sweep's task timeline: a known run's parts, and records from real tasks."""

import json

import pytest

from odobench.errors import OdobenchError
from odobench.optimize.tuning.task_timeline import TimedTask, summarize, timeline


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


def test_a_timed_task_returns_its_result_and_writes_one_record_per_call(tmp_path):
    def busy(task):
        return sum(i * i for i in range(200_000))

    timed = TimedTask(str(tmp_path), busy)
    assert timed(Task()) == busy(Task()) and timed(Task()) == busy(Task())
    (path,) = tmp_path.glob("*.jsonl")
    records = timeline(tmp_path)
    assert len(records) == 2 == len(path.read_text().splitlines())
    for r in records:
        assert r["task"] == Task.name and r["start"] < r["end"]
        assert 0 < r["cpu_s"] <= r["end"] - r["start"] + 0.01  # the thread's own CPU time
    assert records == sorted(records, key=lambda r: r["start"])
    assert json.loads(path.read_text().splitlines()[0]) == records[0]
