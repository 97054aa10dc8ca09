"""The end-to-end demo on the embedded default (the paper's real test vehicle, real-um7):
simulate DSA and DSE (cached), tune the UKF on DSE, validate Table 1 and the tuned σ's on DSA
and DSE with held-out noise, and write a report with figures, result.json and demo.rrd.

    odobench demo [--out runs/demo] [--quick] [--export-tum [DIR]]

--export-tum writes DSA's TUM trajectories (every repetition) into OUT/tum, or into DIR.

--quick uses a tiny PSO budget (a smoke test of the whole pipeline, under 2 minutes).
"""

from pathlib import Path

from odobench.commands.common import ArgumentParser, add_cache_arg, add_out_arg, output_dir
from odobench.demo import DEFAULT_SENSORS, run_demo

TUM_UNDER_OUT = Path("<OUT>/tum")  # --export-tum without DIR


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    add_out_arg(p, required=False, default=Path("runs/demo"))
    p.add_argument("--quick", action="store_true", help="tiny budget: a fast smoke test")
    p.add_argument("--sensors", default=DEFAULT_SENSORS, metavar="CFG", help="sensor config")
    p.add_argument(
        "--export-tum",
        type=Path,
        nargs="?",
        const=TUM_UNDER_OUT,
        metavar="DIR",
        help="TUM trajectories of DSA, into OUT/tum (or DIR)",
    )
    add_cache_arg(p)
    args = p.parse_args(argv)
    out = output_dir(args.out)
    if args.export_tum == TUM_UNDER_OUT:
        args.export_tum = out / "tum"
    if args.export_tum:
        output_dir(args.export_tum, "--export-tum")
    outcome = run_demo(  # its step lines are chatter (odobench.progress.say): --quiet hides them
        out,
        quick=args.quick,
        sensors=args.sensors,
        export_tum_dir=args.export_tum,
        cache=args.cache,
    )
    validation = outcome.summary["validation"]["datasets"]
    print(f"done in {outcome.summary['demo_wall_s']:.0f} s: {outcome.report}")
    for on in ("DSA", "DSE"):
        b, a = validation[on]["criteria"]["table1"], validation[on]["criteria"]["tuned"]
        print(
            f"  validated on {on}: e_r,p {b['e_rp']:.4g} -> {a['e_rp']:.4g} m/m, end errors "
            f"{a['end_pos_mean_m'] * 100:.1f} cm, {a['end_yaw_mean_deg']:.2f}° (mean)"
        )
    return 0
