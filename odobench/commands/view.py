"""Write (or show) a rerun recording of a maneuver or a whole dataset: the reference path, the
vehicle with its wheels turned, the Monte-Carlo estimates before (Table 1) and after tuning,
ideal and measured signals (a colour per wheel), position and orientation errors, and the
95th-quantile error band; one tab per test case. Every recording has its own id and carries
the sensors, σ's, seed and repetitions as properties.

    odobench view --maneuver crab-right-2m --sensors real-um7
        [--sigmas runs/tune/result.json] [--reps 8] (--save view.rrd | --spawn)
    odobench view --dataset DSE --sensors real-um7 --save dse.rrd
"""

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

from odobench.commands.common import (
    ArgumentParser,
    add_cache_arg,
    add_reps_arg,
    add_world_arg,
    check_noise_args,
    world_from_args,
)
from odobench.optimize.report.tum import TABLE1_LABEL, TUNED_LABEL
from odobench.optimize.studies import view
from odobench.optimize.tuning.tune import load_sigmas
from odobench.progress import say
from odobench.sim.datasets import Dataset
from odobench.sim.files import check_writable_file
from odobench.sim.sensors.config import SensorConfig


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--maneuver", help="a reference maneuver, DSA maneuver or DSE segment")
    what.add_argument("--dataset", help="DSA or DSE: every test case")
    p.add_argument("--sensors", required=True, metavar="CFG", help="sensor configuration")
    p.add_argument("--sigmas", help="a tune result.json: also show the tuned estimates")
    add_reps_arg(p, default=8)
    p.add_argument("--seed", type=int, default=0, help="experiment seed (validation stream)")
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--save", type=Path, metavar="FILE.rrd", help="write a recording")
    where.add_argument("--spawn", action="store_true", help="open the rerun viewer")
    add_cache_arg(p)
    add_world_arg(p)
    args = p.parse_args(argv)
    config = SensorConfig.parse(args.sensors)
    check_noise_args(args.reps, args.seed)
    labelled = {TABLE1_LABEL: load_sigmas("table1")[0]}
    if args.sigmas:
        labelled[TUNED_LABEL] = load_sigmas(args.sigmas)[0]
    if args.save:
        check_writable_file(args.save, "--save")
    path = args.save or Path(tempfile.mkdtemp(prefix="odobench-view-")) / "view.rrd"
    spec = view.ViewSpec(
        config=config,
        sigmas=labelled,
        sigmas_from=args.sigmas or "table1",
        reps=args.reps,
        seed=args.seed,
        world=world_from_args(args),
        path=path,
        maneuver=args.maneuver,
        dataset=Dataset.parse(args.dataset) if args.dataset else None,
        cache=args.cache,
    )
    view.run(spec)
    if args.spawn:
        subprocess.Popen([sys.executable, "-m", "rerun", str(path)])
    else:
        say(f"wrote {path}")
    return 0
