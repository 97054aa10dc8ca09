"""The harness's LocalCluster (its timings are in BENCHMARKS.md, not here)."""

import os


def test_the_bench_measures_a_local_cluster_even_where_a_scheduler_is_named(monkeypatch):
    from bench.cluster import local_cluster
    from distributed import LocalCluster

    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "tcp://127.0.0.1:9")  # nothing listens there
    with local_cluster(1) as client:
        assert isinstance(client.cluster, LocalCluster)
        assert len(client.scheduler_info()["workers"]) == 1
        assert "DASK_SCHEDULER_ADDRESS" not in os.environ
    assert os.environ["DASK_SCHEDULER_ADDRESS"] == "tcp://127.0.0.1:9"
