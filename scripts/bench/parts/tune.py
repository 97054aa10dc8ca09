"""One PSO iteration as ``tune()`` makes it: the default swarm (16 particles) × 8 repetitions
× the 10 DSE segments in one Evaluator call, on one core and on numba's thread count. Per
thread count: the call's wall time and filter-steps per second, the wall time of its kernel
call alone (``run_filters`` with the Evaluator's arguments, checked to be that call) and the
kernel's share of the call; and the kernel's N = 1024 rate on one core in the same run, the
rate a tuning call's kernel work is compared with."""

import time

import numpy as np

from bench.host_steal import cpu_times, rounded, steal_share
from bench.inputs import kernel_arguments, same_call, ten_minute_drive, tune_call


def best_wall(call, repeat: int) -> tuple[float, object]:
    """The shortest wall time (s) of ``repeat`` calls, and the last call's result."""
    best, out = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        out = call()
        best = min(best, time.perf_counter() - start)
    return best, out


def run(repeat: int) -> dict:
    import numba

    from odobench.estimator.noise import TABLE1
    from odobench.estimator.ukf import run_filters
    from odobench.sim.sensors.corrupt import corrupt

    ev, swarm = tune_call()
    kernel = kernel_arguments(ev, swarm)

    # the N = 1024 reference: the ukf part's call (a 10-minute drive, 1000 samples)
    drive = ten_minute_drive()
    meas = corrupt(drive, ev.config, seed=0, reps=16)

    def reference_call():
        n = 1024
        return run_filters(
            meas[:, :1000],
            rows=np.arange(n) % 16,
            q_diag=np.tile(TABLE1.q_diag(), (n, 1)),
            r_diag=np.tile(TABLE1.r_diag(), (n, 1)),
            start_poses=np.zeros((16, 3)),
            r_xy=ev.r_xy,
            dt=drive.meta.sample_time,
            record_at=np.zeros((16, 1), np.int64),
        )

    threads = numba.get_num_threads()
    out = {}
    try:
        for n_threads in sorted({1, threads}):
            numba.set_num_threads(n_threads)
            evaluation = ev.evaluate_sigmas(swarm, nees=False)  # compiled, caches warm
            if not same_call(run_filters(**kernel), evaluation):
                raise AssertionError("bench tune: the kernel call is not the Evaluator's")
            before = cpu_times()
            wall, evaluation = best_wall(lambda: ev.evaluate_sigmas(swarm, nees=False), repeat)
            kernel_wall, _ = best_wall(lambda: run_filters(**kernel), repeat)
            steps = evaluation.filter_steps
            out[str(n_threads)] = {
                "wall_s": round(wall, 3),
                "steps_per_s": round(steps / wall),
                "kernel_wall_s": round(kernel_wall, 3),
                "kernel_share": round(kernel_wall / wall, 3),
                "host_steal_share": rounded(steal_share(before, cpu_times())),
            }
        numba.set_num_threads(1)
        reference_call()
        ref_wall, ref = best_wall(reference_call, repeat)
    finally:
        numba.set_num_threads(threads)
    ref_rate = ref.filter_steps / ref_wall
    one = out["1"]["steps_per_s"]
    result = {
        "filters": len(swarm) * ev.reps * len(ev.cases),
        "filter_steps": steps,
        "threads": out,
        "kernel_1024_steps_per_s_one_core": round(ref_rate),
        "share_of_1024_rate_one_core": round(one / ref_rate, 3),
    }
    if threads > 1:
        result["speedup_all_cores"] = round(out[str(threads)]["steps_per_s"] / one, 2)
    return {"tune_iteration": result}
