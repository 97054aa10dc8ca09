"""``python scripts/bench [PART...] [--json] [--repeat N] [--figures DIR]``: benchmarks of
odobench, printed as JSON (record the numbers in BENCHMARKS.md).

Timings are the best of ``--repeat`` runs (schedule: ``--repeat`` pairs; sweep: one run).
``host_steal_share``: the share of all CPU time the hypervisor gave to other guests during
each part (Linux; null elsewhere), so that a timing from a loaded host reads as one.
"""

import sys
from pathlib import Path

# run as a folder, Python puts this folder first on the path: put its parent there instead,
# so that the harness is the package ``bench`` and its modules shadow no installed ones
HERE = Path(__file__).resolve().parent
if sys.path and Path(sys.path[0] or ".").resolve() == HERE:
    sys.path[0] = str(HERE.parent)
elif str(HERE.parent) not in sys.path:
    sys.path.insert(0, str(HERE.parent))

import argparse  # noqa: E402
import importlib  # noqa: E402
import json  # noqa: E402
import os  # noqa: E402
import platform  # noqa: E402
import textwrap  # noqa: E402
import time  # noqa: E402

FORMAT_VERSION = 1  # of the JSON printed

# part -> what it measures (its module: bench.parts.<part>)
PARTS = {
    "sim": "MuJoCo's real-time factor on one core",
    "tyre": "the tyre rig: measured stiffnesses, friction limit and relaxation length "
    "against the parameters (--figures DIR: DIR/tyre_curves.png)",
    "sensors": "sensor corruption throughput for a 10-minute Drive and 32 repetitions",
    "ukf": "filter-steps per second on one core against filterpy, and the peak memory of a "
    "tuning-sized call",
    "tune": "one PSO iteration as tune() makes it, on one core and on all, and its kernel's share",
    "schedule": "that call's lanes busy and its speed with the filters longest first against "
    "short first, timed alternately",
    "datasets": "DSA + DSE from a cold cache",
    "compile": "the kernel's cold compile in a fresh numba cache: its time and peak memory alone "
    "and in the first odobench validate, against the same command warm",
    "sweep": "cells per hour at the default budget on a LocalCluster of 1 and 2 workers, 4 real "
    "cells end to end (about 10 minutes), the wall time split by each task's timing",
    "analysis": "CPU seconds and wall of 2 real cells of the full analysis (both tunings, the "
    "untuned row, both validations) on 1 and 2 workers, the 200-cell estimate; with --against "
    "REF the same cells with REF's code, alternately, and their paired ratio (an hour or more)",
}


def parser() -> argparse.ArgumentParser:
    listed = "\n".join(
        textwrap.fill(what, 88, initial_indent=f"  {name:<9} ", subsequent_indent=" " * 12)
        for name, what in PARTS.items()
    )
    p = argparse.ArgumentParser(
        prog="python scripts/bench",
        description=__doc__,
        epilog=f"parts:\n{listed}",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "parts", nargs="*", metavar="PART", help="parts to run (default: all but analysis)"
    )
    p.add_argument("--json", action="store_true", help="JSON only (no progress lines)")
    p.add_argument(
        "--repeat", type=int, default=5, help="runs per measurement; the best counts (default 5)"
    )
    p.add_argument("--figures", type=Path, help="folder for the parts' figures (tyre)")
    p.add_argument("--against", metavar="REF", help="analysis: a git commit to compare with")
    p.add_argument("--pairs", type=int, default=1, help="analysis: runs of each (default 1)")
    return p


def main(argv: list[str] | None = None) -> int:
    from bench.host_steal import cpu_times, rounded, steal_share

    p = parser()
    args = p.parse_args(argv)
    unknown = sorted(set(args.parts) - set(PARTS))
    if unknown:
        p.error(f"unknown part(s) {unknown}; known: {list(PARTS)}")
    if args.repeat < 1:
        p.error(f"--repeat must be >= 1, got {args.repeat}")
    if args.pairs < 1:
        p.error(f"--pairs must be >= 1, got {args.pairs}")
    import numpy as np

    results = {
        "format_version": FORMAT_VERSION,
        "machine": {
            "cpu_count": os.cpu_count(),
            "python": platform.python_version(),
            "numpy": np.__version__,
        },
        "date": time.strftime("%Y-%m-%d"),
    }
    steal = results["host_steal_share"] = {}
    for part in args.parts or [p for p in PARTS if p != "analysis"]:
        if not args.json:
            print(f"benchmarking {part} ...", file=sys.stderr)
        module = importlib.import_module(f"bench.parts.{part}")
        extra = {"figures": args.figures} if part == "tyre" else {}
        if part == "analysis":
            extra = {"against": args.against, "pairs": args.pairs}
        before = cpu_times()
        results.update(module.run(args.repeat, **extra))
        steal[part] = rounded(steal_share(before, cpu_times()))
    print(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
