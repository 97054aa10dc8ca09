#!/usr/bin/env python3
"""Benchmarks of the bench itself; prints JSON. Record the latest numbers in BENCHMARKS.md.

    odobench bench [PART...] [--json]

Parts: sim (MuJoCo real-time factor on one core), tyre (the tyre rig: measured cornering and
slip stiffness, friction limit and relaxation length against the parameters; with --figures
DIR also DIR/tyre_curves.png), sensors (corruption throughput for a
10-minute Drive and 32 repetitions), ukf (filter-steps per second on one core against filterpy,
and the peak memory of a tuning-sized call), tune (one PSO iteration as tune() makes it, on one
core and on all), schedule (that call's lanes busy and its speed with the filters longest
first against short first, timed alternately), datasets (DSA + DSE from a cold cache), sweep
(cells per hour at the default budget on a LocalCluster with 1 and 2 workers, 4 real cells
end to end: ~10 minutes; each task timed on its worker, so the wall splits into the workers'
busy share, the tail, the CPU time their threads got and what Dask's own threads took).
Timings are the best of --repeat runs (schedule: --repeat pairs; sweep: one run).
``host_steal_share``: the share of all CPU time the hypervisor gave to other guests during
each part (Linux; null elsewhere), so that a timing from a loaded host reads as one.
"""

import json
import os
import platform
import sys
import time
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from odobench.commands.common import JSON_FORMAT_VERSION, ArgumentParser, add_json_arg
from odobench.host_steal import cpu_times, steal_share
from odobench.progress import say


def bench_sim(repeat: int) -> dict:
    from odobench.sim.drive import default_vehicle, simulate
    from odobench.sim.library import maneuver_by_name

    vehicle = default_vehicle()
    by_maneuver = {}
    simulated, wall = 0.0, 0.0
    for name in ("straight", "circle"):
        maneuver = maneuver_by_name(name)
        simulate(maneuver, vehicle=vehicle)  # warm-up
        walls = [simulate(maneuver, vehicle=vehicle).wall_time for _ in range(repeat)]
        best = min(walls)
        by_maneuver[name] = round(maneuver.duration / best, 1)
        simulated += maneuver.duration
        wall += best
    return {
        "sim_realtime_factor": round(simulated / wall, 1),
        "sim_realtime_factor_by_maneuver": by_maneuver,
        "sim_physics_step_s": vehicle.timestep,
    }


def bench_tyre(repeat: int, figures: Path | None = None) -> dict:
    from odobench.sim.figures import tyre_curves_figure
    from odobench.sim.tyre_rig import measure

    wall = time.perf_counter()
    result = measure()
    wall = time.perf_counter() - wall
    if figures is not None:
        curves = result["curves"]
        load = result["measured"]["wheel_load_n"]
        tyre_curves_figure(
            curves["lateral"], curves["longitudinal"], load, figures / "tyre_curves.png"
        )
    rounded = {k: round(v, 4) for k, v in result["measured"].items()}
    return {
        "tyre_params": result["params"],
        "tyre_measured": rounded,
        "tyre_rig_wall_s": round(wall, 2),
    }


def ten_minute_drive():
    """A 10-minute Drive (a slow circle, repeated), simulated once per process."""
    from odobench.sim.drive import simulate
    from odobench.sim.maneuver import Hold, Maneuver, Stop

    circle = Hold(1.5, 0.0, 1.5 / 8.0, 600.0 - 13.0)
    return simulate(Maneuver("bench-10min", (Stop(), circle, Stop()))).drive


def bench_sensors(repeat: int) -> dict:
    from odobench.sim.sensors.config import SensorConfig
    from odobench.sim.sensors.corrupt import corrupt

    drive, reps = ten_minute_drive(), 32
    config = SensorConfig.parse("W5-S2-G4")
    corrupt(drive, config, seed=0, reps=2)  # warm-up
    walls = []
    for i in range(repeat):
        start = time.perf_counter()
        corrupt(drive, config, seed=i, reps=reps)
        walls.append(time.perf_counter() - start)
    samples = len(drive.t) * reps
    return {
        "sensors_samples_x_reps_per_s": round(samples / min(walls)),
        "sensors_drive_s": round(drive.duration, 1),
        "sensors_reps": reps,
        "sensors_wall_s": round(min(walls), 4),
    }


def bench_ukf(repeat: int) -> dict:
    """Filter-steps per second on one core for N = 1 … 4096 filters, filterpy on the same data,
    and the peak memory of a tuning-sized call (32 particles × 16 repetitions × 60 000 samples)."""
    import resource

    import numba

    from odobench.estimator.noise import TABLE1
    from odobench.estimator.oracle import filterpy_ukf
    from odobench.estimator.oracle import step as oracle_step
    from odobench.estimator.ukf import run_filters
    from odobench.sim.drive import default_vehicle
    from odobench.sim.sensors.config import SensorConfig
    from odobench.sim.sensors.corrupt import corrupt

    drive, reps = ten_minute_drive(), 16
    r_xy = default_vehicle().geometry.r_xy
    meas = corrupt(drive, SensorConfig.parse("real-um7"), seed=0, reps=reps)
    starts = np.zeros((reps, 3))

    def call(n: int, samples: int, grid_points: int = 1):
        record = np.linspace(0, samples - 1, grid_points).astype(int)
        return run_filters(
            meas[:, :samples],
            rows=np.arange(n) % reps,
            q_diag=np.tile(TABLE1.q_diag(), (n, 1)),
            r_diag=np.tile(TABLE1.r_diag(), (n, 1)),
            start_poses=starts,
            r_xy=r_xy,
            dt=drive.meta.sample_time,
            record_at=np.tile(record, (reps, 1)),
        )

    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    call(1, 10)  # compile
    rates = {}
    for n in (1, 64, 1024, 4096):
        samples = 20000 if n == 1 else 1000
        best = float("inf")
        for _ in range(repeat):
            start = time.perf_counter()
            steps = call(n, samples).filter_steps
            best = min(best, time.perf_counter() - start)
        rates[str(n)] = round(steps / best)

    ukf = filterpy_ukf(
        TABLE1.q_diag(), TABLE1.r_diag(), r_xy, drive.meta.sample_time, (0, 0, 0), meas[0, 0]
    )
    n_fp = 300
    start = time.perf_counter()
    for z in meas[0, 1 : n_fp + 1]:
        oracle_step(ukf, z, TABLE1.q_diag(), r_xy)
    filterpy_rate = n_fp / (time.perf_counter() - start)

    numba.set_num_threads(threads)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    start = time.perf_counter()
    tuning = call(32 * reps, 60000, grid_points=100)
    wall = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return {
        "ukf_steps_per_s": rates,
        "filterpy_steps_per_s": round(filterpy_rate),
        "ukf_tuning_call": {
            "filters": 32 * reps,
            "samples": 60000,
            "threads": threads,
            "wall_s": round(wall, 2),
            "steps_per_s": round(tuning.filter_steps / wall),
            "peak_rss_mib": round(peak),
            "peak_rss_before_call_mib": round(before),
            "diverged": int(tuning.diverged.sum()),
        },
    }


def _tune_call():
    """bench tune's call: the Evaluator of real-um7 on DSE at the default repetitions, and a
    swarm of the default size (P, 7) drawn log-uniform in the bounds, Table 1 first."""
    from odobench.estimator.noise import TABLE1
    from odobench.optimize.tuning.evaluation import Evaluator
    from odobench.optimize.tuning.tune import TuneSettings
    from odobench.sim.datasets import load_dataset
    from odobench.sim.drive import default_vehicle
    from odobench.sim.sensors.config import SensorConfig

    settings = TuneSettings()
    r_xy = default_vehicle().geometry.r_xy
    config = SensorConfig.parse("real-um7")
    ev = Evaluator(
        load_dataset("DSE").cases, config, reps=settings.reps, seed=0, purpose="tune", r_xy=r_xy
    )
    rng = np.random.default_rng(0)
    lo, hi = settings.bounds.lower, settings.bounds.upper
    swarm = 10.0 ** rng.uniform(lo, hi, (settings.particles, len(lo)))
    swarm[0] = TABLE1.tuned()  # as PSO's first particle
    return ev, swarm


def bench_tune(repeat: int) -> dict:
    """One PSO iteration as ``tune()`` makes it: the default swarm (16 particles) × 8
    repetitions × the 10 DSE segments in one Evaluator call; its filter-steps/s on one core and
    on all, the share of its wall time spent in the kernel, and the kernel's N = 1024 rate on
    one core measured in the same run (the call should reach ≥ 80 % of it per core)."""
    import numba

    from odobench.estimator.noise import TABLE1
    from odobench.estimator.ukf import run_filters
    from odobench.optimize.tuning import evaluation
    from odobench.sim.sensors.corrupt import corrupt

    ev, swarm = _tune_call()
    r_xy, config = ev.r_xy, ev.config
    kernel_s = [0.0]

    def timed(*args, **kwargs):
        start = time.perf_counter()
        out = run_filters(*args, **kwargs)
        kernel_s[0] += time.perf_counter() - start
        return out

    # the N = 1024 reference: bench_ukf's call (a 10-minute drive, 1000 samples) on one core
    drive = ten_minute_drive()
    meas = corrupt(drive, config, seed=0, reps=16)

    def reference_call():
        n = 1024
        return run_filters(
            meas[:, :1000],
            rows=np.arange(n) % 16,
            q_diag=np.tile(TABLE1.q_diag(), (n, 1)),
            r_diag=np.tile(TABLE1.r_diag(), (n, 1)),
            start_poses=np.zeros((16, 3)),
            r_xy=r_xy,
            dt=drive.meta.sample_time,
            record_at=np.zeros((16, 1), np.int64),
        )

    threads = numba.get_num_threads()
    evaluation.run_filters = timed
    try:
        out = {}
        for n_threads in sorted({1, threads}):
            numba.set_num_threads(n_threads)
            ev.evaluate_sigmas(swarm[:2], nees=False)  # compiled, caches warm
            best = (float("inf"), 0.0, 0)
            before = cpu_times()
            for _ in range(repeat):
                kernel_s[0] = 0.0
                start = time.perf_counter()
                steps = ev.evaluate_sigmas(swarm, nees=False).filter_steps
                wall = time.perf_counter() - start
                best = min(best, (wall, kernel_s[0], steps))
            wall, kern, steps = best
            out[str(n_threads)] = {
                "wall_s": round(wall, 3),
                "steps_per_s": round(steps / wall),
                "kernel_share": round(kern / wall, 3),
                "host_steal_share": _rounded(steal_share(before, cpu_times())),
            }
        numba.set_num_threads(1)
        reference_call()
        ref = max(_rate(reference_call) for _ in range(repeat))
    finally:
        evaluation.run_filters = run_filters
        numba.set_num_threads(threads)
    one = out["1"]["steps_per_s"]
    result = {
        "filters": len(swarm) * ev.reps * len(ev.cases),
        "filter_steps": steps,
        "threads": out,
        "kernel_1024_steps_per_s_one_core": round(ref),
        "share_of_1024_rate_one_core": round(one / ref, 3),
    }
    if threads > 1:
        result["speedup_all_cores"] = round(out[str(threads)]["steps_per_s"] / one, 2)
    return {"tune_iteration": result}


def bench_schedule(repeat: int) -> dict:
    """The kernel's schedule on bench tune's call (one PSO iteration, 1280 filters, random
    particles: some lose their track): the lane-steps busy when each thread's filters run
    longest first (``ukf.thread_shares``) and short first (the order before), replayed from
    every filter's own steps on the C lanes (checked against the kernel's filter-step count),
    and the two orders timed on the same inputs, alternately, on one thread and on all:
    ``repeat`` pairs, the median and range of the paired ratios. Both orders must give the
    same bits; they are compared."""
    from concurrent.futures import ThreadPoolExecutor

    import numba

    from odobench.estimator import model, ukf
    from odobench.estimator.lane_algebra import C

    ev, swarm = _tune_call()
    captured = {}
    run_all = ukf._filter_all

    def capture(*args):
        captured["args"] = tuple(a.copy() if isinstance(a, np.ndarray) else a for a in args)
        return run_all(*args)

    ukf._filter_all = capture
    try:
        ev.evaluate_sigmas(swarm, nees=False)
    finally:
        ukf._filter_all = run_all
    meas, rows, lengths, q, r, start, record_at, g, dt, out, div, truth, stats = captured["args"]
    filter_lengths = lengths[rows]
    orders = {
        "longest_first": None,  # thread_shares' own
        "short_first": np.argsort(filter_lengths, kind="stable"),
    }

    def shares(order, threads):
        if order is None:
            return ukf.thread_shares(filter_lengths, threads)
        return ukf.deal_blocks(order, threads)

    def run(order, threads):
        o, d, s = out.copy(), div.copy(), stats.copy()

        def share(filters):
            return ukf._filter_chunk(
                meas, rows, lengths, q, r, start, record_at, g, dt, filters, o, d, truth, s
            )

        begin = time.perf_counter()
        with ThreadPoolExecutor(threads) as pool:
            steps = sum(pool.map(share, shares(order, threads)))
        return steps / (time.perf_counter() - begin), (o, d, s, steps)

    _, (o, d, s, steps) = run(None, 1)
    for name, order in orders.items():  # the same bits in either order
        _, other = run(order, 1)
        if any(a.tobytes() != b.tobytes() for a, b in zip((o, d, s), other[:3], strict=True)):
            raise AssertionError(f"bench schedule: {name} changed the kernel's outputs")
    # each filter's steps: its series', or up to the step it diverged or was found lost at
    own = np.where(d >= 0, d, np.where(s[0] >= 0, s[0] + model.LOST_STEPS - 1, filter_lengths - 1))
    if own.sum() != steps:
        raise AssertionError(f"bench schedule: replayed {own.sum()} filter-steps, ran {steps}")
    threads = numba.get_num_threads()
    result = {"filters": int(rows.size), "lost": int((s[0] >= 0).sum()), "filter_steps": steps}
    for n in sorted({1, threads}):
        busy = {}
        for name, order in orders.items():
            spans = [_lane_span(own[f]) for f in shares(order, n)]
            busy[name] = round(steps / (max(spans) * C * n), 4)
        rates = {name: [] for name in orders}
        for _ in range(repeat):
            for name, order in orders.items():
                rates[name].append(run(order, n)[0])
        ratio = np.array(rates["longest_first"]) / np.array(rates["short_first"])
        result[str(n)] = {
            "lane_steps_busy": busy,
            "steps_per_s_best": {name: round(max(v)) for name, v in rates.items()},
            "longest_over_short_first": {
                "median": round(float(np.median(ratio)), 3),
                "min": round(float(ratio.min()), 3),
                "max": round(float(ratio.max()), 3),
            },
        }
    return {"schedule": result}


@contextmanager
def _local_cluster(workers: int):
    """``sweep.connect``'s LocalCluster of ``workers`` workers, even where
    DASK_SCHEDULER_ADDRESS names a scheduler: this part measures this machine, and its task
    timeline is written to this machine's disk."""
    from odobench.optimize.tuning.sweep import connect

    address = os.environ.pop("DASK_SCHEDULER_ADDRESS", None)
    try:
        with connect(None, workers) as client:
            yield client
    finally:
        if address is not None:
            os.environ["DASK_SCHEDULER_ADDRESS"] = address


def _process_tree_cpu_s() -> float:
    """CPU seconds (user + system) of this process and its live children (a LocalCluster's
    worker processes), from psutil (which Dask's distributed requires)."""
    import psutil

    me = psutil.Process()
    total = 0.0
    for proc in (me, *me.children(recursive=True)):
        try:
            times = proc.cpu_times()
        except psutil.Error:  # a child that ended meanwhile
            continue
        total += times.user + times.system
    return total


def _lane_span(steps: np.ndarray) -> int:
    """Steps a thread's C lanes run for filters of ``steps`` each, taken in this order: each
    lane takes the next filter when its own ends (as ``_filter_chunk`` does), and the chunk
    runs until its last lane ends."""
    import heapq

    from odobench.estimator.lane_algebra import C

    lanes = [0] * C
    for n in steps.tolist():
        heapq.heappush(lanes, heapq.heappop(lanes) + n)
    return max(lanes)


def _rounded(share: float | None) -> float | None:
    return None if share is None else round(share, 3)


def _rate(call) -> float:
    """Filter-steps per second of one call."""
    start = time.perf_counter()
    steps = call().filter_steps
    return steps / (time.perf_counter() - start)


def bench_datasets(repeat: int) -> dict:
    """Wall time to simulate DSA and DSE from a cold (empty) cache, one core."""
    import tempfile

    from odobench.sim.datasets import load_dataset

    walls = []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as cache:
            start = time.perf_counter()
            sizes = {name: load_dataset(name, cache=cache) for name in ("DSA", "DSE")}
            walls.append(time.perf_counter() - start)
    simulated = sum(d.duration for ds in sizes.values() for d in ds.sources)
    return {
        "datasets_cold_cache_s": round(min(walls), 2),
        "datasets_simulated_s": round(simulated, 1),
    }


SWEEP_BENCH_CELLS = {"wheel": (5,), "steer": (2,), "gyro": (3, 4, 5, 6)}


def bench_sweep(repeat: int) -> dict:
    """Sweep throughput at the default budget (``SweepSpec``'s: 16 particles × 20 iterations
    × 8 repetitions, tuned on DSE, with each cell's untuned validation) on a LocalCluster of 1
    and 2 single-threaded workers: 4 real cells (W5-S2, gyro 3–6), measured end to end, once
    per worker count (``repeat`` is not used: one pass takes minutes). Each task is timed on
    its worker (``task_timeline``): the run's wall is split into the workers' busy share, the
    tail and the CPU time the host gave them."""
    import tempfile

    from odobench.optimize.tuning.sweep import SweepSpec, run_sweep
    from odobench.optimize.tuning.sweep_task import run_task
    from odobench.optimize.tuning.task_timeline import TimedTask, summarize, timeline

    spec = SweepSpec(**SWEEP_BENCH_CELLS)
    cells = len(spec.cells)
    out = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as d, _local_cluster(workers) as client:
            times = Path(d) / "timeline"
            times.mkdir()
            before, start, t0 = cpu_times(), time.perf_counter(), time.time()
            cpu0 = _process_tree_cpu_s()
            summary = run_sweep(
                spec, Path(d) / "sweep", client=client, task_fn=TimedTask(str(times), run_task)
            )
            wall, t1, after = time.perf_counter() - start, time.time(), cpu_times()
            all_cpu = _process_tree_cpu_s() - cpu0
            parts = summarize(timeline(times), t0, t1, workers, cells)
        # what the scheduler, the client and the workers' event loops took beside the tasks
        others = all_cpu - parts["task_cpu_s"]
        out[str(workers)] = {
            "cells": cells,
            "wall_s": round(wall, 1),
            "tasks_ran": summary["ran"],
            "cells_per_hour": round(3600 * cells / wall, 1),
            "host_steal_share": _rounded(steal_share(before, after)),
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


PARTS: dict[str, Callable[..., dict]] = {
    "sim": bench_sim,
    "tyre": bench_tyre,
    "sensors": bench_sensors,
    "ukf": bench_ukf,
    "tune": bench_tune,
    "schedule": bench_schedule,
    "datasets": bench_datasets,
    "sweep": bench_sweep,
}


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("parts", nargs="*", metavar="PART", help=f"any of {list(PARTS)} (default: all)")
    add_json_arg(p, help="JSON only (no progress lines)")
    p.add_argument("--repeat", type=int, default=5, help="runs per measurement; the best counts")
    p.add_argument("--figures", type=Path, help="folder for the parts' figures (tyre)")
    args = p.parse_args(argv)
    unknown = sorted(set(args.parts) - set(PARTS))
    if unknown:
        p.error(f"unknown part(s) {unknown}; known: {list(PARTS)}")
    results = {
        "format_version": JSON_FORMAT_VERSION,
        "machine": {
            "cpu_count": os.cpu_count(),
            "python": platform.python_version(),
            "numpy": np.__version__,
        },
        "date": time.strftime("%Y-%m-%d"),
    }
    steal = results["host_steal_share"] = {}
    for part in args.parts or list(PARTS):
        if not args.json:
            say(f"benchmarking {part} ...", file=sys.stderr)
        extra = {"figures": args.figures} if part == "tyre" else {}
        before = cpu_times()
        results.update(PARTS[part](args.repeat, **extra))
        steal[part] = _rounded(steal_share(before, cpu_times()))
    print(json.dumps(results, indent=2))
    return 0
