"""The kernel's schedule on the tune part's call (one PSO iteration, 1280 filters, random
particles: some lose their track): the share of lane-steps busy when the lanes take each
thread's filters longest first (``run_filters``' default order) and short first, replayed from
every filter's own steps on the C lanes (``bench.lanes``; checked against the kernel's
filter-step count), and the two orders' filter-steps per second on the same inputs, timed
alternately on one thread and on numba's thread count: ``repeat`` pairs, the median and range
of the paired ratios. Both orders must give the same bits; they are compared."""

import time

import numpy as np

from bench.inputs import kernel_arguments, same_call, tune_call
from bench.lanes import filter_steps, lane_span

OUTPUTS = ("poses", "diverged_at", "lost_at", "nis_sum", "nis_count")


def run(repeat: int) -> dict:
    import numba

    from odobench.estimator.lane_algebra import C
    from odobench.estimator.ukf import deal_blocks, run_filters, thread_shares

    ev, swarm = tune_call()
    kernel = kernel_arguments(ev, swarm)
    lengths = ev.lengths[kernel["rows"]]
    orders = {
        "longest_first": None,  # run_filters' own (thread_shares)
        "short_first": np.argsort(lengths, kind="stable"),
    }

    def shares(order, threads):
        if order is None:
            return thread_shares(lengths, threads)
        return deal_blocks(order, threads)

    def rate(order, threads):
        numba.set_num_threads(threads)
        start = time.perf_counter()
        steps = run_filters(**kernel, order=order).filter_steps
        return steps / (time.perf_counter() - start)

    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        base = run_filters(**kernel)
        if not same_call(base, ev.evaluate_sigmas(swarm, nees=False)):
            raise AssertionError("bench schedule: the kernel call is not the Evaluator's")
        for name, order in orders.items():  # the same bits in either order
            other = run_filters(**kernel, order=order)
            for key in OUTPUTS:
                if getattr(base, key).tobytes() != getattr(other, key).tobytes():
                    raise AssertionError(f"bench schedule: {name} changed the kernel's {key}")
        own = filter_steps(base, lengths)
        if own.sum() != base.filter_steps:
            raise AssertionError(
                f"bench schedule: replayed {own.sum()} filter-steps, ran {base.filter_steps}"
            )
        result = {
            "filters": int(lengths.size),
            "lost": int(base.lost.sum()),
            "filter_steps": base.filter_steps,
        }
        for n in sorted({1, threads}):
            busy = {}
            for name, order in orders.items():
                spans = [lane_span(own[f], C) for f in shares(order, n)]
                busy[name] = round(base.filter_steps / (max(spans) * C * n), 4)
            rates = {name: [] for name in orders}
            for _ in range(repeat):
                for name, order in orders.items():
                    rates[name].append(rate(order, n))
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
    finally:
        numba.set_num_threads(threads)
    return {"schedule": result}
