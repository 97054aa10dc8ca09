"""Wall time to simulate DSA and DSE from a cold (empty) cache, on one core."""

import tempfile
import time


def run(repeat: int) -> dict:
    from odobench.sim.datasets import VALIDATED_ON, load_dataset

    walls = []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as cache:
            start = time.perf_counter()
            sizes = {name: load_dataset(name, cache=cache) for name in VALIDATED_ON}
            walls.append(time.perf_counter() - start)
    simulated = sum(d.duration for ds in sizes.values() for d in ds.sources)
    return {
        "datasets_cold_cache_s": round(min(walls), 2),
        "datasets_simulated_s": round(simulated, 1),
    }
