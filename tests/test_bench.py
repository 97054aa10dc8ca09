"""bench's own plumbing (its timings are in BENCHMARKS.md, not here)."""

import os


def test_bench_sweep_measures_a_local_cluster_even_where_a_scheduler_is_named(monkeypatch):
    from distributed import LocalCluster

    from odobench.commands.bench import _local_cluster

    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "tcp://127.0.0.1:9")  # nothing listens there
    with _local_cluster(1) as client:
        assert isinstance(client.cluster, LocalCluster)
        assert len(client.scheduler_info()["workers"]) == 1
    assert os.environ["DASK_SCHEDULER_ADDRESS"] == "tcp://127.0.0.1:9"
