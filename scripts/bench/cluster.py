"""A LocalCluster on this machine and the CPU time its processes take."""

import os
from contextlib import contextmanager


@contextmanager
def local_cluster(workers: int):
    """``sweep.connect``'s LocalCluster of ``workers`` workers, even where
    ``$DASK_SCHEDULER_ADDRESS`` names a scheduler: a benchmark measures this machine, and its
    task timeline is written to this machine's disk. The variable is restored afterwards."""
    from odobench.optimize.tuning.sweep import connect

    address = os.environ.pop("DASK_SCHEDULER_ADDRESS", None)
    try:
        with connect(None, workers) as client:
            yield client
    finally:
        if address is not None:
            os.environ["DASK_SCHEDULER_ADDRESS"] = address


def process_tree_cpu_s() -> float:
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
