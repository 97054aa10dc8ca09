"""Simulate maneuvers in MuJoCo and write their Drive files (NAME.npz) into --out.

    odobench simulate straight circle --out runs/sim [--json]
        [--sensors W5-S2-G4 --reps 8|auto --seed 0] [--quiet]
    odobench simulate --maneuver-file examples/spin-reverse-crab.toml --out runs/sim

With no names and no --maneuver-file, all reference maneuvers run. --maneuver-file (repeatable)
simulates the maneuver a TOML file describes (see sim/maneuver_file.py); its Drive is
NAME.npz after the file's ``name``. With --sensors, each Drive's ideal signals are
also corrupted into --reps Monte-Carlo measurement sets, written as NAME.<CFG>.meas.npz.
Every maneuver is simulated before anything is written, so bad input leaves no partial output.
"""

import argparse
import json
import math
from pathlib import Path

from odobench.commands.common import (
    JSON_FORMAT_VERSION,
    ArgumentParser,
    add_json_arg,
    add_out_arg,
    add_reps_arg,
    add_world_arg,
    check_noise_args,
    output_dir,
    world_from_args,
)
from odobench.errors import OdobenchError
from odobench.optimize.studies import simulate
from odobench.progress import say
from odobench.sim.drive import SimulationResult
from odobench.sim.library import REFERENCE, maneuver_by_name
from odobench.sim.maneuver_file import load_maneuver_file
from odobench.sim.sensors.config import SensorConfig


def parse_args(argv=None) -> argparse.Namespace:
    p = ArgumentParser(description=__doc__)
    p.add_argument(
        "names",
        nargs="*",
        metavar="NAME",
        help=f"maneuvers to run (default: all of {', '.join(REFERENCE)})",
    )
    p.add_argument(
        "--maneuver-file",
        action="append",
        default=[],
        type=Path,
        metavar="FILE.toml",
        help="simulate the maneuver this TOML file describes (repeatable)",
    )
    add_out_arg(p, help="directory for the Drive files")
    add_json_arg(p, help="print the summary as JSON")
    p.add_argument("--sensors", metavar="CFG", help="also write measurements, e.g. W5-S2-G4")
    add_reps_arg(
        p,
        default=1,
        help="Monte-Carlo repetitions (--sensors), or 'auto' (the count tune --reps auto "
        "would choose on these maneuvers)",
    )
    p.add_argument("--seed", type=int, default=0, help="experiment seed (--sensors)")
    add_world_arg(p)
    return p.parse_args(argv)


def summary_row(result: SimulationResult) -> dict:
    d = result.drive
    return {
        "maneuver": d.name,
        "distance_m": round(d.distance, 4),
        "duration_s": round(d.duration, 4),
        "end_x": round(float(d.x[-1]), 4),
        "end_y": round(float(d.y[-1]), 4),
        "end_yaw": round(float(d.yaw[-1]), 5),
        "realtime_factor": round(result.realtime_factor, 1),
    }


def print_table(rows: list[dict]) -> None:
    w = max(12, *(len(r["maneuver"]) + 2 for r in rows))
    print(
        f"{'maneuver':<{w}}{'dist m':>9}{'time s':>9}{'end x m':>10}{'end y m':>10}"
        f"{'end yaw °':>11}{'× real time':>13}"
    )
    for r in rows:
        print(
            f"{r['maneuver']:<{w}}{r['distance_m']:>9.3f}{r['duration_s']:>9.2f}{r['end_x']:>10.3f}"
            f"{r['end_y']:>10.3f}{math.degrees(r['end_yaw']):>11.2f}{r['realtime_factor']:>13.0f}"
        )


def main(argv=None) -> int:
    args = parse_args(argv)
    if args.sensors is not None and not args.sensors.strip():
        raise OdobenchError("--sensors: empty; give a sensor config such as W5-S2-G4")
    config = SensorConfig.parse(args.sensors) if args.sensors else None
    if config is None and (args.reps != 1 or args.seed != 0):
        raise OdobenchError("--reps and --seed draw sensor noise: give --sensors too")
    if config is not None:
        check_noise_args(args.reps, args.seed)
    names = args.names or ([] if args.maneuver_file else list(REFERENCE))
    maneuvers = [maneuver_by_name(n) for n in names]
    maneuvers += [load_maneuver_file(f) for f in args.maneuver_file]
    spec = simulate.SimulateSpec(  # checks the names before the directory is claimed
        maneuvers=tuple(maneuvers),
        out=args.out,
        world=world_from_args(args),
        config=config,
        reps=args.reps,
        seed=args.seed,
    )
    output_dir(args.out)  # writable and ours before any simulating
    done = simulate.run(spec)
    rows = [summary_row(r) for r in done.results]
    if args.json:
        described = {
            "format_version": JSON_FORMAT_VERSION,
            "sensors": config.name if config else None,
            "world": spec.world.label(),
            "seed": args.seed if config else None,
            "reps": done.reps if config else None,
            "maneuvers": rows,
        }
        print(json.dumps(described, indent=2))
    else:
        print_table(rows)
        say(f"wrote {len(rows)} drive files to {args.out}/")
    return 0
