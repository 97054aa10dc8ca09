"""The end-to-end demo on the embedded default (the paper's real test vehicle, real-um7):
simulate DSA and DSE (cached), tune the UKF on DSE, validate Table 1 and the tuned σ's on DSA
and DSE with held-out noise, and write a report with figures, result.json and demo.rrd.

    odobench demo [--out runs/demo] [--quick] [--export-tum [DIR]]

--export-tum writes DSA's TUM trajectories (every repetition) into OUT/tum, or into DIR.

--quick uses a tiny PSO budget (a smoke test of the whole pipeline).
"""

from pathlib import Path

from odobench.commands.common import (
    ArgumentParser,
    add_cache_arg,
    add_export_tum_arg,
    add_out_arg,
    add_world_arg,
    export_tum_dir,
    output_dir,
    world_from_args,
)
from odobench.optimize.studies import demo
from odobench.sim.datasets import VALIDATED_ON


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    add_out_arg(p, required=False, default=Path("runs/demo"))
    p.add_argument("--quick", action="store_true", help="tiny budget: a fast smoke test")
    p.add_argument("--sensors", default=demo.DEFAULT_SENSORS, metavar="CFG", help="sensor config")
    add_export_tum_arg(p, "DSA")
    add_cache_arg(p)
    add_world_arg(p)
    args = p.parse_args(argv)
    world = world_from_args(args)
    out = output_dir(args.out)
    tum_dir = export_tum_dir(args, out)
    spec = demo.DemoSpec(
        out,
        quick=args.quick,
        sensors=args.sensors,
        export_tum_dir=tum_dir,
        cache=args.cache,
        world=world,
    )
    outcome = demo.run(spec)  # its step lines are chatter (odobench.progress.say): --quiet hides

    validation = outcome.summary["validation"]["datasets"]
    print(f"done in {outcome.summary['demo_wall_s']:.0f} s: {outcome.report}")
    for on in VALIDATED_ON:
        b, a = validation[on]["criteria"]["table1"], validation[on]["criteria"]["tuned"]
        print(
            f"  validated on {on}: e_r,p {b['e_rp']:.4g} -> {a['e_rp']:.4g} m/m, end errors "
            f"{a['end_pos_mean_m'] * 100:.1f} cm, {a['end_yaw_mean_deg']:.2f}° (mean)"
        )
    return 0
