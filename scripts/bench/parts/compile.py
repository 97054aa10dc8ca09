"""What the kernel's cold compile costs a newcomer: in a fresh numba cache, the wall time and
peak memory of the compile alone (the process ``_load_or_compile`` starts for it) and of the
whole first ``odobench validate`` that triggers it, against the same command warm. The compile's
time is cold minus warm, the best of ``repeat`` pairs (each cold run gets a new cache); peak
memory is the largest resident set of any process of the command (MiB, from the rusage of
waited-for children: the command and its compile are measured apart, each in a runner of its
own; while the compile runs, the command waits beside it, so the first command's whole
footprint is at most the warm command's peak plus the compile's). The validation is small
(DSE, one repetition), so the compile dominates its cold run."""

import json
import subprocess
import sys
import tempfile

# what a runner prints: its command's wall time and the largest resident set among its
# children (ru_maxrss of RUSAGE_CHILDREN: the largest child, grandchildren included)
RUNNER = """
import json, resource, subprocess, sys, time
start = time.perf_counter()
subprocess.run(sys.argv[1:], check=True, capture_output=True)
wall = time.perf_counter() - start
rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
print(json.dumps({"wall_s": wall, "peak_rss_mib": rss}))
"""
VALIDATE = ["validate", "--sensors", "real-um7", "--sigmas", "table1", "--dataset", "DSE"]
VALIDATE += ["--reps", "1", "--world", "ideal", "-q"]
# the compile alone, in-process, as the child of ``ukf._load_or_compile`` runs it
COMPILE = "from odobench.estimator import ukf\nukf._in_child = True\nukf.compile_kernel()\n"


def _measured(args: list[str], cache: str) -> dict:
    import os

    env = {**os.environ, "NUMBA_CACHE_DIR": cache}
    done = subprocess.run(
        [sys.executable, "-c", RUNNER, *args], env=env, capture_output=True, text=True
    )
    if done.returncode != 0:
        raise RuntimeError(f"compile part: {args[:3]} failed: {done.stderr[-2000:]}")
    return json.loads(done.stdout)


def run(repeat: int) -> dict:
    validate = [sys.executable, "-m", "odobench", *VALIDATE]
    with tempfile.TemporaryDirectory() as warm_cache:
        _measured(validate, warm_cache)  # the Drives cached, the warm cache filled
        compiles, firsts, warms = [], [], []
        for _ in range(repeat):
            with tempfile.TemporaryDirectory() as cold:
                compiles.append(_measured([sys.executable, "-c", COMPILE], cold))
            with tempfile.TemporaryDirectory() as cold:
                firsts.append(_measured(validate, cold))
            warms.append(_measured(validate, warm_cache))
    cold_minus_warm = min(f["wall_s"] - w["wall_s"] for f, w in zip(firsts, warms, strict=True))
    return {
        "compile": {
            "compile_alone_s": round(min(c["wall_s"] for c in compiles), 1),
            "compile_alone_peak_rss_mib": round(max(c["peak_rss_mib"] for c in compiles)),
            "first_validate_s": round(min(f["wall_s"] for f in firsts), 1),
            "first_validate_peak_rss_mib": round(max(f["peak_rss_mib"] for f in firsts)),
            "first_validate_footprint_bound_mib": round(
                max(w["peak_rss_mib"] for w in warms) + max(c["peak_rss_mib"] for c in compiles)
            ),
            "warm_validate_s": round(min(w["wall_s"] for w in warms), 1),
            "compile_in_first_validate_s": round(cold_minus_warm, 1),
            "validate": "odobench " + " ".join(VALIDATE),
        }
    }
