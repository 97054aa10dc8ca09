"""Validate noise σ's on a dataset with held-out noise (never the tuning seeds).

    odobench validate --sensors real-um7 --sigmas (table1 | DIR/result.json)
        --dataset DSA [--seed 0] [--reps 8|auto] [--out DIR] [--json] [--cache DIR]

Prints the criteria, the shares of diverged and lost filters, and the filter's consistency:
the mean NIS and the mean NEES of (v, ω, β), each next to its χ² expectation (nis_expected,
nees_expected in the JSON, which also names the sensors, dataset, σ's, seed and repetitions).
--out DIR writes the same JSON to DIR/validate.json. --reps auto chooses the count as
``tune --reps auto`` does, on the validated dataset with this seed (doubling from 4 until
Table 1's error band moves by under 5 %); the JSON's reps_trace shows the choice.
"""

import json

from odobench.commands.common import (
    ArgumentParser,
    add_cache_arg,
    add_export_tum_arg,
    add_json_arg,
    add_out_arg,
    add_reps_arg,
    add_world_arg,
    check_noise_args,
    export_tum_dir,
    output_dir,
    world_from_args,
)
from odobench.optimize.studies import validate
from odobench.optimize.tuning.metrics import EXPECTED
from odobench.optimize.tuning.tune import load_sigmas
from odobench.progress import say
from odobench.sim.datasets import Dataset
from odobench.sim.sensors.config import SensorConfig


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--sensors", required=True, metavar="CFG", help="e.g. W5-S2-G4 or real-um7")
    p.add_argument("--sigmas", required=True, help="table1 or a tune result.json")
    p.add_argument("--dataset", required=True, help="DSA or DSE")
    p.add_argument("--seed", type=int, default=0, help="experiment seed (validation stream)")
    add_reps_arg(p)
    add_out_arg(p, required=False, help="write validate.json here")
    add_json_arg(p)
    add_export_tum_arg(p, "every test case (reference and estimate)")
    add_cache_arg(p)
    add_world_arg(p)
    args = p.parse_args(argv)
    config = SensorConfig.parse(args.sensors)
    check_noise_args(args.reps, args.seed)
    sigmas, label = load_sigmas(args.sigmas)
    dataset = Dataset.parse(args.dataset)
    world = world_from_args(args)
    out = output_dir(args.out) if args.out else None  # writable before the filtering
    spec = validate.ValidateSpec(
        config=config,
        dataset=dataset,
        sigmas=sigmas,
        sigmas_from=args.sigmas,
        label=label,
        seed=args.seed,
        reps=args.reps,
        world=world,
        out=out,
        tum_dir=export_tum_dir(args, out),
        cache=args.cache,
    )
    result = validate.run(spec)
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
        return 0
    about = result.about
    print(
        f"{config.name}, σ's from {label}, validated on {dataset} ({about['test_cases']} test "
        f"cases × {about['reps']} repetitions of held-out noise, seed {args.seed}):"
    )
    for key, value in result.criteria.items():
        expectation = f"  (χ² expectation {EXPECTED[key]:g})" if key in EXPECTED else ""
        print(f"  {key:22}{value:.4g}{expectation}")
    if out is not None:
        say(f"wrote {out}/validate.json")
    return 0
