"""Sweep throughput at the default budget (``SweepSpec``'s: 16 particles × 20 iterations × 8
repetitions, tuned on DSE, with each cell's untuned validation) on a LocalCluster of 1 and 2
single-threaded workers: 4 real cells (W5-S2, gyro 3–6), measured end to end, once per worker
count (``repeat`` is not used: one pass takes minutes). Each task is timed on its worker
(``bench.task_timeline``): the run's wall time splits into the workers' busy share, the tail,
the CPU time the host gave their threads and what Dask's own threads took."""

import os
import tempfile
import time
from pathlib import Path

from bench.cluster import local_cluster, process_tree_cpu_s
from bench.host_steal import cpu_times, rounded, steal_share
from bench.task_timeline import TimedTask, summarize, timeline

CELLS = {"wheel": (5,), "steer": (2,), "gyro": (3, 4, 5, 6)}


def run(repeat: int) -> dict:
    from odobench.optimize.tuning.sweep import SweepSpec, run_sweep
    from odobench.optimize.tuning.sweep_task import run_task

    spec = SweepSpec(**CELLS)
    cells = len(spec.cells)
    out = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as d, local_cluster(workers) as client:
            times = Path(d) / "timeline"
            times.mkdir()
            before, start, t0 = cpu_times(), time.perf_counter(), time.time()
            cpu0 = process_tree_cpu_s()
            summary = run_sweep(
                spec, Path(d) / "sweep", client=client, task_fn=TimedTask(str(times), run_task)
            )
            wall, t1, after = time.perf_counter() - start, time.time(), cpu_times()
            all_cpu = process_tree_cpu_s() - cpu0
            parts = summarize(timeline(times), t0, t1, workers, cells)
        # what the scheduler, the client and the workers' event loops took beside the tasks
        others = all_cpu - parts["task_cpu_s"]
        out[str(workers)] = {
            "cells": cells,
            "wall_s": round(wall, 1),
            "tasks_ran": summary["ran"],
            "cells_per_hour": round(3600 * cells / wall, 1),
            "host_steal_share": rounded(steal_share(before, after)),
            **parts,
            "other_cpu_s": round(others, 1),
            "other_cpu_share_of_machine": round(others / (wall * (os.cpu_count() or 1)), 3),
        }
    return {
        "sweep_budget": {
            "particles": spec.particles,
            "iterations": spec.iterations,
            "reps": spec.reps,
            "tune_on": list(spec.tune_on),
        },
        "sweep": out,
        "sweep_scaling_1_to_2_workers": round(out["1"]["wall_s"] / out["2"]["wall_s"], 2),
        "sweep_full_200_cells_h_2_workers": round(200 / out["2"]["cells_per_hour"], 2),
    }
