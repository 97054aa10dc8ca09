"""Runs cells of the sensitivity analysis with whichever odobench this process imports (see
``checkout_boot``) and prints what it measured as one JSON line.

    python analysis_cells.py --out DIR --workers N --wheel 3 --steer 3 --gyro 2,6 [--world NAME]

A cell of the analysis: tuned on DSE and on DSA at the default budget, and untuned, each
validated on DSA and DSE (``SweepSpec(tune_on=("DSE", "DSA"))``). ``--world`` is passed where
the checkout's sweep knows worlds (a checkout before them runs its one world). Each task is
timed on its worker (``bench.task_timeline``): the JSON carries the workers' busy share and
the tail, in the order the checkout's sweep runs its tasks.
"""

import argparse
import dataclasses
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # ``bench``, for the workers too


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--workers", type=int, required=True)
    for factor in ("wheel", "steer", "gyro"):
        p.add_argument(f"--{factor}", required=True, help="classes, comma-separated")
    p.add_argument("--world")
    p.add_argument("--budget", help="particles,iterations,reps instead of the default")
    args = p.parse_args()

    import odobench
    from odobench.optimize.tuning.sweep import SweepSpec, connect, run_sweep

    grid = {
        f: tuple(int(c) for c in getattr(args, f).split(",")) for f in ("wheel", "steer", "gyro")
    }
    kw = {**grid, "tune_on": ("DSE", "DSA")}
    if args.budget:  # a warm-up: the kernel's signatures compiled, the Drives cached
        budget = map(int, args.budget.split(","))
        kw.update(zip(("particles", "iterations", "reps"), budget, strict=True))
    if args.world and "world" in {f.name for f in dataclasses.fields(SweepSpec)}:
        kw["world"] = args.world
    from bench.task_timeline import TimedTask, summarize, timeline
    from odobench.optimize.tuning.sweep_task import run_task

    spec = SweepSpec(**kw)
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as times, connect(None, args.workers) as client:
        connected, t0 = time.perf_counter(), time.time()
        timed = TimedTask(times, run_task)
        ran = run_sweep(spec, args.out, client=client, task_fn=timed)["ran"]
        tasks_done, t1 = time.perf_counter(), time.time()
        parts = summarize(timeline(Path(times)), t0, t1, args.workers, len(spec.cells))
    print(
        json.dumps(
            {
                "odobench": str(Path(odobench.__file__).resolve().parent.parent),
                "cells": len(spec.cells),
                "tasks": ran,
                "wall_s": tasks_done - start,
                "tasks_wall_s": tasks_done - connected,
                "budget": [spec.particles, spec.iterations, spec.reps],
                "busy_share": parts["busy_share"],
                "tail_s": parts["tail_s"],
            }
        )
    )


if __name__ == "__main__":
    main()
