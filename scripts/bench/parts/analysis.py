"""What the sensitivity analysis costs: a few real cells of it at the default budget (tuned on
DSE and on DSA, and untuned, each validated on DSA and DSE), on a LocalCluster of 1 and of 2
workers, each run in a process of its own: its CPU seconds (the runner and its workers, from
the rusage of waited-for children), its wall time and the 200-cell estimate from them.

With ``--against REF`` the same cells also run with REF's code — a git worktree of REF in a
temporary folder, imported through ``checkout_boot``, with its own numba cache — alternately
with this checkout's (this one first in the first pair, REF first in the next, and so on),
and each pair's ratio REF / this of CPU seconds and of wall is reported with their median:
the figure BENCHMARKS.md records. ``--pairs`` runs of each (of this one alone without REF). Both
then run in the ``ideal`` world (a REF before worlds runs its one world, which is that one but
for the 1/f gyro bias). Each checkout first runs the cells once at a tiny budget (its kernel
compiled, its Drives cached), untimed.
"""

import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
RUNNER = HERE / "analysis_cells.py"
BOOT = HERE / "checkout_boot"
ROOT = HERE.parents[1]
GRID = {"wheel": "3", "steer": "3", "gyro": "2,6"}  # 2 cells of the seed band's subset
ANALYSIS_CELLS = 200  # 5 wheel × 5 steering × 8 gyro classes
WARM_UP = "2,1,1"  # particles, iterations, repetitions


def _children_cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _cells(checkout: Path | None, workers: int, out: Path, world: str | None, budget=None):
    """One run of the cells in a process of its own with ``checkout``'s code (None: this
    one's) -> the runner's JSON with cpu_s added."""
    env = {k: v for k, v in os.environ.items() if k != "DASK_SCHEDULER_ADDRESS"}
    if checkout is not None:
        env["ODOBENCH_CHECKOUT"] = str(checkout)
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(BOOT), env.get("PYTHONPATH")]))
        env["NUMBA_CACHE_DIR"] = str(checkout.parent / "numba")
    args = [sys.executable, str(RUNNER), "--out", str(out), "--workers", str(workers)]
    args += [f"--{f}={v}" for f, v in GRID.items()]
    args += [f"--world={world}"] if world else []
    args += [f"--budget={budget}"] if budget else []
    before = _children_cpu_s()
    done = subprocess.run(args, env=env, capture_output=True, text=True)
    cpu = _children_cpu_s() - before
    if done.returncode != 0:
        raise RuntimeError(f"analysis cells ({checkout or 'this checkout'}): {done.stderr[-2000:]}")
    result = json.loads(done.stdout.strip().splitlines()[-1])
    expected = (checkout or ROOT).resolve()
    if Path(result["odobench"]) != expected:
        raise RuntimeError(f"the cells ran {result['odobench']}'s code, not {expected}'s")
    return {**result, "cpu_s": round(cpu, 1)}


def _summary(run: dict, workers: int) -> dict:
    per_cell_cpu = run["cpu_s"] / run["cells"]
    return {
        **run,
        "cpu_s_per_cell": round(per_cell_cpu, 1),
        "analysis_cpu_h": round(ANALYSIS_CELLS * per_cell_cpu / 3600, 2),
        "analysis_wall_h_estimate": round(ANALYSIS_CELLS * run["wall_s"] / run["cells"] / 3600, 2),
        "workers": workers,
    }


def _worktree(ref: str, folder: Path) -> Path:
    checkout = folder / "checkout"
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(checkout), ref],
        check=True,
        capture_output=True,
    )
    return checkout


def run(repeat: int, against: str | None = None, pairs: int = 1) -> dict:
    workers_list = (1, 2)
    with tempfile.TemporaryDirectory(prefix="odobench-analysis-") as tmp:
        tmp = Path(tmp)
        ref = _worktree(against, tmp / "ref") if against else None
        world = "ideal" if against else None
        try:
            for checkout in (ref, None) if ref else (None,):
                _cells(checkout, 1, tmp / "warm" / str(bool(checkout)), world, WARM_UP)
            out = {"grid": GRID, "budget": "default", "world": world or "default", "runs": {}}
            for workers in workers_list:
                mine, theirs = [], []
                for k in range(pairs):
                    order = (
                        [(None, mine), (ref, theirs)]
                        if k % 2 == 0
                        else [(ref, theirs), (None, mine)]
                    )
                    for checkout, into in order if ref else order[:1]:
                        where = tmp / f"w{workers}-p{k}-{'ref' if checkout else 'this'}"
                        into.append(_summary(_cells(checkout, workers, where, world), workers))
                entry = {"this": mine}
                if ref:
                    entry["ref"] = theirs
                    for key in ("cpu_s", "wall_s"):
                        ratios = [t[key] / m[key] for t, m in zip(theirs, mine, strict=True)]
                        entry[f"{key}_ratio_ref_to_this"] = {
                            "median": round(statistics.median(ratios), 3),
                            "pairs": [round(r, 3) for r in ratios],
                        }
                out["runs"][str(workers)] = entry
            if ref:
                out["against"] = against
        finally:
            if ref:
                subprocess.run(
                    ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(ref)],
                    capture_output=True,
                )
    return {"analysis": out}
