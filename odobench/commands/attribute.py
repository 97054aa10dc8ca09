"""Trace why one set of σ's validates worse than another: swap one σ at a time.

    odobench attribute --sensors real-bno055 --sigmas BAD/result.json
        --against GOOD/result.json --dataset DSA [--seed 1] [--reps 8]
        [--cases 6] [--out DIR] [--json] [--cache DIR]

Scores --sigmas, --against and --sigmas with the --against value of each σ in turn (nine
rows), all in one call on the same held-out noise of the dataset (validation seed --seed,
common random numbers: two rows differ by their σ's only), and lists the test cases where
--sigmas' mean end error is most worse than --against's. A swap that brings --sigmas to
--against's e_r,p names the σ that makes the difference; when two swaps each do, it is their
combination.
--out DIR writes the JSON to DIR/attribute.json.
"""

import json

from odobench.commands.common import (
    ArgumentParser,
    add_cache_arg,
    add_json_arg,
    add_out_arg,
    add_reps_arg,
    add_world_arg,
    check_noise_args,
    output_dir,
    world_from_args,
)
from odobench.errors import OdobenchError
from odobench.optimize.studies import attribute
from odobench.optimize.tuning.tune import load_sigmas
from odobench.progress import say
from odobench.sim.datasets import Dataset
from odobench.sim.sensors.config import SensorConfig


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--sensors", required=True, metavar="CFG", help="e.g. W5-S2-G4 or real-um7")
    p.add_argument("--sigmas", required=True, help="the σ's to trace: table1 or a result.json")
    p.add_argument("--against", required=True, help="the reference: table1 or a result.json")
    p.add_argument("--dataset", required=True, help="DSA or DSE")
    p.add_argument("--seed", type=int, default=0, help="experiment seed (validation stream)")
    add_reps_arg(p)
    p.add_argument("--cases", type=int, default=6, help="test cases to list (text output)")
    add_out_arg(p, required=False, help="write attribute.json here")
    add_json_arg(p)
    add_cache_arg(p)
    add_world_arg(p)
    args = p.parse_args(argv)
    config = SensorConfig.parse(args.sensors)
    check_noise_args(args.reps, args.seed)
    if args.cases < 0:
        raise OdobenchError(f"--cases must be >= 0, got {args.cases}")
    sigmas, label = load_sigmas(args.sigmas)
    reference, reference_label = load_sigmas(args.against, "--against")
    out = output_dir(args.out) if args.out else None  # writable before the filtering
    spec = attribute.AttributeSpec(
        config=config,
        dataset=Dataset.parse(args.dataset),
        sigmas=sigmas,
        label=label,
        reference=reference,
        reference_label=reference_label,
        seed=args.seed,
        reps=args.reps,
        world=world_from_args(args),
        out=out,
        cache=args.cache,
    )
    outcome = attribute.run(spec)
    record, found, reps = outcome.record, outcome.found, outcome.record["reps"]
    dataset, n_cases = spec.dataset, outcome.test_cases
    if args.json:
        print(json.dumps(record, indent=2))
        return 0
    print(
        f"{config.name} on {dataset} ({n_cases} test cases × {reps} repetitions of "
        f"held-out noise, seed {args.seed}): e_r,p {found.e_rp:.4g} with {label}, "
        f"{found.e_rp_reference:.4g} with {reference_label}"
    )
    print(f"{label} with the σ of {reference_label}:")
    for name, value in found.swapped.items():
        print(f"  {name:20} e_r,p {value:.4g}  ({value / found.e_rp:.2f}×)")
    if args.cases:
        print(f"mean end error, the {min(args.cases, n_cases)} test cases most worse:")
        for case in found.cases[: args.cases]:
            print(
                f"  {case['case']:30} {100 * case['end_pos_mean_m']:7.2f} cm against "
                f"{100 * case['end_pos_mean_m_reference']:.2f} cm"
            )
    if out is not None:
        say(f"wrote {out}/attribute.json")
    return 0
