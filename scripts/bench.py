#!/usr/bin/env python3
"""Benchmarks of the bench itself; prints JSON. Record the latest numbers in BENCHMARKS.md.

    python scripts/bench.py [PART...] [--json]

Parts: sim (MuJoCo real-time factor on one core), sensors (corruption throughput for a
10-minute Drive and 32 repetitions). Each is the best of --repeat runs.
"""

import argparse
import json
import os
import platform
import sys
import time
from collections.abc import Callable

import numpy as np


def bench_sim(repeat: int) -> dict:
    from sim.drive import default_vehicle, simulate
    from sim.library import maneuver_by_name

    vehicle = default_vehicle()
    by_maneuver = {}
    simulated, wall = 0.0, 0.0
    for name in ("straight", "circle"):
        maneuver = maneuver_by_name(name)
        simulate(maneuver, vehicle=vehicle)  # warm-up
        walls = [simulate(maneuver, vehicle=vehicle).wall_time for _ in range(repeat)]
        best = min(walls)
        by_maneuver[name] = round(maneuver.duration / best, 1)
        simulated += maneuver.duration
        wall += best
    return {
        "sim_realtime_factor": round(simulated / wall, 1),
        "sim_realtime_factor_by_maneuver": by_maneuver,
        "sim_physics_step_s": vehicle.timestep,
    }


def ten_minute_drive():
    """A 10-minute Drive (a slow circle, repeated), simulated once per process."""
    from sim.drive import simulate
    from sim.maneuver import Hold, Maneuver, Stop

    circle = Hold(1.5, 0.0, 1.5 / 8.0, 600.0 - 13.0)
    return simulate(Maneuver("bench-10min", (Stop(), circle, Stop()))).drive


def bench_sensors(repeat: int) -> dict:
    from sim.sensors.config import SensorConfig
    from sim.sensors.corrupt import corrupt

    drive, reps = ten_minute_drive(), 32
    config = SensorConfig.parse("W5-S2-G4")
    corrupt(drive, config, seed=0, reps=2)  # warm-up
    walls = []
    for i in range(repeat):
        start = time.perf_counter()
        corrupt(drive, config, seed=i, reps=reps)
        walls.append(time.perf_counter() - start)
    samples = len(drive.t) * reps
    return {
        "sensors_samples_x_reps_per_s": round(samples / min(walls)),
        "sensors_drive_s": round(drive.duration, 1),
        "sensors_reps": reps,
        "sensors_wall_s": round(min(walls), 4),
    }


PARTS: dict[str, Callable[[int], dict]] = {"sim": bench_sim, "sensors": bench_sensors}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("parts", nargs="*", metavar="PART", help=f"any of {list(PARTS)} (default: all)")
    p.add_argument("--json", action="store_true", help="JSON only (no progress lines)")
    p.add_argument("--repeat", type=int, default=5, help="runs per measurement; the best counts")
    args = p.parse_args(argv)
    unknown = sorted(set(args.parts) - set(PARTS))
    if unknown:
        p.error(f"unknown part(s) {unknown}; known: {list(PARTS)}")
    results = {
        "machine": {
            "cpu_count": os.cpu_count(),
            "python": platform.python_version(),
            "numpy": np.__version__,
        },
        "date": time.strftime("%Y-%m-%d"),
    }
    for part in args.parts or list(PARTS):
        if not args.json:
            print(f"benchmarking {part} ...", file=sys.stderr)
        results.update(PARTS[part](args.repeat))
    print(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
