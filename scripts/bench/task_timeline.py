"""When each sweep task ran, on which worker, and for how much CPU time: what a sweep's wall
time is made of (the workers' start, their busy time, the tail where one waits for the other)
and how much of a task's wall the host gave it as CPU time.

``TimedTask`` wraps a task function; every worker (a process, or a thread of one) appends one
JSON line per task to its own file ``DIR/<pid>-<thread>.jsonl``, so no two write one file (a
LocalCluster's workers share this machine's disk and clock). ``timeline`` reads them back and
``summarize`` reduces them against the run's own start and end.
"""

import json
import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from odobench.errors import OdobenchError


@dataclass(frozen=True)
class TimedTask:
    """``task_fn`` (SweepTask -> TaskResult), timed: start and end (s, ``time.time``) and the
    CPU time of the thread that ran it (s, ``time.thread_time``: the task runs in one thread,
    numba's kernel too, ``sweep_task.run_task``), appended to the worker's file in ``folder``;
    a task that raises leaves no record."""

    folder: str
    task_fn: Callable

    def __call__(self, task):
        start, cpu = time.time(), time.thread_time()
        result = self.task_fn(task)
        worker = f"{os.getpid()}-{threading.get_ident()}"
        record = {
            "task": task.name,
            "worker": worker,
            "start": start,
            "end": time.time(),
            "cpu_s": time.thread_time() - cpu,
        }
        with open(Path(self.folder) / f"{worker}.jsonl", "a", encoding="utf-8") as f:
            f.write(json.dumps(record) + "\n")
        return result


def timeline(folder: Path) -> list[dict]:
    """Every record ``TimedTask`` wrote below ``folder``, by start time."""
    records = []
    for path in sorted(Path(folder).glob("*.jsonl")):
        records += [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()]
    return sorted(records, key=lambda r: r["start"])


def summarize(records: list[dict], start: float, end: float, workers: int, cells: int) -> dict:
    """What the run of ``cells`` cells from ``start`` to ``end`` (s, ``time.time``) on
    ``workers`` workers was made of, from its tasks' ``records`` (``timeline``):

    - busy_share: Σ task wall / (workers × run wall), 1 when no worker ever waits;
    - first_start_s: from the run's start to its first task's start (the submission);
    - tail_s: from the end of the first worker to run out of tasks to the run's end (the
      others' last tasks run alone meanwhile);
    - cpu_over_wall: Σ task CPU time / Σ task wall, below 1 where the host gave a worker's
      thread less than the whole wall (steal, or another process on its core);
    - steady_cells_per_hour: the cells per hour of these workers never idle (3600 · cells ·
      workers / Σ task wall): what a long sweep, whose start and tail are a few tasks among
      hundreds, approaches.
    """
    if not records:
        raise OdobenchError("task timeline: no task records (did the tasks run?)")
    wall = end - start
    if not wall > 0:
        raise OdobenchError(f"task timeline: the run's end {end} is not after its start {start}")
    by_worker: dict[str, list[dict]] = {}
    for r in records:
        by_worker.setdefault(r["worker"], []).append(r)
    task_wall = sum(r["end"] - r["start"] for r in records)
    task_cpu = sum(r["cpu_s"] for r in records)
    # a worker that ran no task was out of tasks from the start
    ends = [max(r["end"] for r in rs) for rs in by_worker.values()]
    first_idle = min(ends) if len(by_worker) >= workers else start
    return {
        "workers_seen": len(by_worker),
        "task_wall_s": round(task_wall, 1),
        "task_cpu_s": round(task_cpu, 1),
        "busy_share": round(task_wall / (workers * wall), 3),
        "cpu_over_wall": round(task_cpu / task_wall, 3),
        "first_start_s": round(min(r["start"] for r in records) - start, 2),
        "tail_s": round(end - first_idle, 1),
        "steady_cells_per_hour": round(3600 * cells * workers / task_wall, 1),
    }
