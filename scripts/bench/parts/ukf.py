"""The kernel's throughput: filter-steps per second on one core for N = 1 … 4096 filters over
a 10-minute Drive's real-um7 measurements, filterpy's on the same data, and the wall time and
peak memory (MiB of resident set) of a tuning-sized call (32 particles × 16 repetitions ×
60 000 samples) on numba's thread count."""

import resource
import time

import numpy as np

from bench.inputs import ten_minute_drive

REPS = 16


def run(repeat: int) -> dict:
    import numba

    from odobench.estimator.noise import TABLE1
    from odobench.estimator.oracle import filterpy_ukf
    from odobench.estimator.oracle import step as oracle_step
    from odobench.estimator.ukf import compile_kernel, run_filters
    from odobench.sim.drive import default_vehicle
    from odobench.sim.sensors.config import SensorConfig
    from odobench.sim.sensors.corrupt import corrupt

    drive = ten_minute_drive()
    r_xy = default_vehicle().geometry.r_xy
    meas = corrupt(drive, SensorConfig.parse("real-um7"), seed=0, reps=REPS)

    def call(n: int, samples: int, grid_points: int = 1):
        record = np.linspace(0, samples - 1, grid_points).astype(int)
        return run_filters(
            meas[:, :samples],
            rows=np.arange(n) % REPS,
            q_diag=np.tile(TABLE1.q_diag(), (n, 1)),
            r_diag=np.tile(TABLE1.r_diag(), (n, 1)),
            start_poses=np.zeros((REPS, 3)),
            r_xy=r_xy,
            dt=drive.meta.sample_time,
            record_at=np.tile(record, (REPS, 1)),
        )

    threads = numba.get_num_threads()
    compile_kernel()
    rates = {}
    try:
        numba.set_num_threads(1)
        for n in (1, 64, 1024, 4096):
            samples = 20000 if n == 1 else 1000
            best = float("inf")
            for _ in range(repeat):
                start = time.perf_counter()
                steps = call(n, samples).filter_steps
                best = min(best, time.perf_counter() - start)
            rates[str(n)] = round(steps / best)
    finally:
        numba.set_num_threads(threads)

    q, r = TABLE1.q_diag(), TABLE1.r_diag()
    ukf = filterpy_ukf(q, r, r_xy, drive.meta.sample_time, (0, 0, 0), meas[0, 0])
    n_fp = 300
    start = time.perf_counter()
    for z in meas[0, 1 : n_fp + 1]:
        oracle_step(ukf, z, q, r_xy)
    filterpy_rate = n_fp / (time.perf_counter() - start)

    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    start = time.perf_counter()
    tuning = call(32 * REPS, 60000, grid_points=100)
    wall = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return {
        "ukf_steps_per_s": rates,
        "filterpy_steps_per_s": round(filterpy_rate),
        "ukf_tuning_call": {
            "filters": 32 * REPS,
            "samples": 60000,
            "threads": threads,
            "wall_s": round(wall, 2),
            "steps_per_s": round(tuning.filter_steps / wall),
            "peak_rss_mib": round(peak),
            "peak_rss_before_call_mib": round(before),
            "diverged": int(tuning.diverged.sum()),
        },
    }
