"""Tune the UKF's 7 noise σ's with PSO (or CMA-ES, random search) on a dataset (paper VI).

    odobench tune --sensors real-um7 --dataset DSE --out runs/tune
        [--particles 16 --iters 20 --reps 8|auto --seed 0 --optimizer pso|cmaes|random]
        [--json] [--cache DIR]

Writes DIR/result.json (atomically), DIR/convergence.png, DIR/error_bands.png (Fig. 5) and
DIR/bundles.png (Fig. 16) (``optimize.studies.tune``).
"""

import json

from odobench.commands.common import (
    ArgumentParser,
    add_cache_arg,
    add_json_arg,
    add_out_arg,
    add_tuning_args,
    add_world_arg,
    output_dir,
    settings_from_args,
    world_from_args,
)
from odobench.estimator.noise import TUNED
from odobench.optimize.studies import tune
from odobench.progress import say
from odobench.sim.datasets import Dataset
from odobench.sim.sensors.config import SensorConfig


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--sensors", required=True, metavar="CFG", help="e.g. W5-S2-G4 or real-um7")
    p.add_argument("--dataset", required=True, help="DSE or DSA")
    add_out_arg(p)
    add_json_arg(p, help="print result.json")
    add_cache_arg(p)
    add_world_arg(p)
    add_tuning_args(p)
    args = p.parse_args(argv)
    config = SensorConfig.parse(args.sensors)
    dataset = Dataset.parse(args.dataset)
    settings = settings_from_args(args)
    world = world_from_args(args)
    out = output_dir(args.out)
    outcome = tune.run(tune.TuneSpec(config, dataset, settings, world, out, args.cache))
    result = outcome.record
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
        return 0
    b, a = result.criterion_before, result.criterion_after
    print(
        f"{config.name} tuned on {dataset}: {result.optimizer}, {result.particles} particles × "
        f"{result.iterations} iterations × {result.reps} repetitions, {result.wall_s:.0f} s, "
        f"{result.filter_steps / 1e6:.0f} M filter-steps"
    )
    print(f"{'':22}{'Table 1':>12}{'tuned':>12}")
    for key in ("e_rp", "e_rtheta_deg_per_m", "end_pos_mean_m", "end_yaw_mean_deg"):
        print(f"{key:22}{b[key]:>12.4g}{a[key]:>12.4g}")
    print("σ's: " + ", ".join(f"{k} = {v:.3g}" for k, v in zip(TUNED, result.sigmas, strict=True)))
    say(f"wrote {out}/result.json and figures")
    return 0
