#!/usr/bin/env python3
"""Simulate DSA and DSE in MuJoCo (cached), compare them as in Table 5, and plot them.

    odobench datasets --out runs/datasets [--json] [--cache DIR]

Writes DIR/state_coverage.png (Fig. 17), DIR/dse_path.png (Fig. 13), DIR/dsa_gallery.png and
DIR/datasets.json.
"""

import json
import time

from odobench.commands.common import (
    JSON_FORMAT_VERSION,
    ArgumentParser,
    add_cache_arg,
    add_json_arg,
    add_out_arg,
    add_world_arg,
    output_dir,
    world_from_args,
)
from odobench.progress import say
from odobench.sim.coverage import coverage
from odobench.sim.datasets import PAPER_TABLE5, VALIDATED_ON, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.dsa import dsa_maneuvers
from odobench.sim.feasible import feasible_set_for
from odobench.sim.figures import dsa_gallery_figure, dse_path_figure, state_coverage_figure
from odobench.sim.files import write_json_atomic


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    add_out_arg(p, help="directory for figures and JSON")
    add_json_arg(p, help="print the comparison as JSON")
    add_cache_arg(p)
    add_world_arg(p)
    args = p.parse_args(argv)
    world = world_from_args(args)
    output_dir(args.out)
    start = time.perf_counter()
    data = {
        name: load_dataset(name, cache=args.cache, progress=True, world=world)
        for name in VALIDATED_ON
    }
    wall = time.perf_counter() - start
    geometry = default_vehicle().geometry
    feasible = feasible_set_for(geometry.r_xy)
    table = {}
    for name, ds in data.items():
        cov = coverage(ds.cases, feasible)
        table[name] = {
            "maneuvers": len(ds.cases),
            "distance_m": round(sum(d.distance for d in ds.cases), 1),
            "duration_s": round(sum(d.duration for d in ds.cases), 1),
            "coverage": round(cov.coverage, 3),
            "homogeneity_cv": round(cov.homogeneity_cv, 3),
            "paper_distance_m": PAPER_TABLE5[name].distance_m,
            "paper_duration_s": PAPER_TABLE5[name].duration_s,
            "cached": ds.cached,
        }
    dsa, dse = data["DSA"], data["DSE"]
    state_coverage_figure(dsa.cases, dse.cases, feasible, args.out / "state_coverage.png")
    dse_path_figure(dse.sources[0], dse.cases, args.out / "dse_path.png")
    dsa_gallery_figure(dsa_maneuvers(geometry), dsa.cases, args.out / "dsa_gallery.png")
    described = {"format_version": JSON_FORMAT_VERSION, **table}  # the datasets name the keys
    write_json_atomic(
        args.out / "datasets.json", {**described, "simulation_wall_s": round(wall, 2)}
    )
    if args.json:
        print(json.dumps(described, indent=2))
        return 0
    header = f"{'':6}{'cases':>7}{'distance m':>12}{'duration s':>12}{'coverage':>10}{'CV':>7}"
    print(header + "   paper (Table 5)")
    for name, row in table.items():
        paper = f"{PAPER_TABLE5[name].distance_m:.0f} m, {PAPER_TABLE5[name].duration_s:.0f} s"
        print(
            f"{name:6}{row['maneuvers']:>7}{row['distance_m']:>12.1f}{row['duration_s']:>12.1f}"
            f"{row['coverage']:>10.3f}{row['homogeneity_cv']:>7.2f}   {paper}"
        )
    cached = sum(d.cached for d in data.values())
    say(f"simulated in {wall:.1f} s ({cached} Drives from the cache); figures in {args.out}/")
    return 0
