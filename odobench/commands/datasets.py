"""Simulate DSA and DSE in MuJoCo (cached), compare them as in Table 5, and plot them.

    odobench datasets --out runs/datasets [--json] [--cache DIR]

Writes DIR/state_coverage.png (Fig. 17), DIR/dse_path.png (Fig. 13), DIR/dsa_gallery.png and
DIR/datasets.json.
"""

import json

from odobench.commands.common import (
    ArgumentParser,
    add_cache_arg,
    add_json_arg,
    add_out_arg,
    add_world_arg,
    output_dir,
    world_from_args,
)
from odobench.optimize.studies import datasets
from odobench.progress import say
from odobench.sim.datasets import PAPER_TABLE5


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    add_out_arg(p, help="directory for figures and JSON")
    add_json_arg(p, help="print the comparison as JSON")
    add_cache_arg(p)
    add_world_arg(p)
    args = p.parse_args(argv)
    world = world_from_args(args)
    outcome = datasets.run(datasets.DatasetsSpec(output_dir(args.out), world, args.cache))
    if args.json:
        print(json.dumps(outcome.to_json(), indent=2))
        return 0
    header = f"{'':6}{'cases':>7}{'distance m':>12}{'duration s':>12}{'coverage':>10}{'CV':>7}"
    print(header + "   paper (Table 5)")
    for name, row in outcome.table.items():
        paper = f"{PAPER_TABLE5[name].distance_m:.0f} m, {PAPER_TABLE5[name].duration_s:.0f} s"
        print(
            f"{name:6}{row['maneuvers']:>7}{row['distance_m']:>12.1f}{row['duration_s']:>12.1f}"
            f"{row['coverage']:>10.3f}{row['homogeneity_cv']:>7.2f}   {paper}"
        )
    cached = sum(row["cached"] for row in outcome.table.values())
    say(
        f"simulated in {outcome.wall_s:.1f} s ({cached} Drives from the cache); "
        f"figures in {args.out}/"
    )
    return 0
