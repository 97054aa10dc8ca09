#!/usr/bin/env python3
"""Run the UKF with tuned (or Table 1) σ's on logged drives and score the end poses against
the floor marks (paper VII.B): the end pose, and with --marks the end errors; several logs
give the box plot of Fig. 22.

    odobench realdrive LOG.csv [LOG2.csv …] --sigmas (table1 | DIR/result.json)
        --geometry (model | FILE.toml) [--marks MARKS.toml …] [--out DIR] [--json]

With several logs, give one --marks per log, in the same order.
"""

import argparse
import json
from pathlib import Path

from odobench.commands.common import ArgumentParser, add_json_arg, add_out_arg, output_dir
from odobench.errors import OdobenchError
from odobench.optimize.realdrive.reallog import read_geometry, read_log, read_marks
from odobench.optimize.realdrive.scoring import RealDriveResult, score_log
from odobench.optimize.report.realdrive_figures import end_error_boxplot
from odobench.optimize.tuning.tune import load_sigmas
from odobench.sim.files import write_json_atomic


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("logs", nargs="+", type=Path, metavar="LOG")
    p.add_argument("--sigmas", required=True, help="table1 or a tune result.json")
    p.add_argument("--geometry", required=True, help="model or a geometry TOML file")
    p.add_argument("--marks", type=Path, action="append", default=[], help="marks TOML per log")
    add_out_arg(p, required=False, help="write realdrive.json (and the box plot) here")
    add_json_arg(p)
    args = p.parse_args(argv)
    if args.marks and len(args.marks) != len(args.logs):
        raise OdobenchError(f"--marks: give one per log ({len(args.logs)}), got {len(args.marks)}")
    if args.out:
        output_dir(args.out)
    sigmas, label = load_sigmas(args.sigmas)
    r_xy, _ = read_geometry(args.geometry)
    scores = tuple(
        score_log(
            read_log(path),
            sigmas,
            r_xy,
            marks=read_marks(args.marks[k]) if args.marks else None,
            label=str(path),
        )
        for k, path in enumerate(args.logs)
    )
    result = RealDriveResult(sigmas=label, drives=scores)
    summary = result.to_json()
    if args.out:
        write_json_atomic(args.out / "realdrive.json", summary)
        if args.marks and len(scores) > 1:
            end_error_boxplot(summary["drives"], args.out / "realdrive_boxplot.png")
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    for r in scores:
        pose = f"({r.end_x:.3f} m, {r.end_y:.3f} m, {r.end_yaw_rad:.4f} rad)"
        text = f"{r.log}: end pose {pose}"
        if r.measured is not None:
            text += (
                f"; against the marks: {r.end_pos_error_m * 100:.1f} cm, "
                f"{r.end_yaw_error_deg:.2f}° (measurement 1σ "
                f"{r.measured['sigma_position_m'] * 100:.1f} cm, "
                f"{r.measured['sigma_yaw_deg']:.2f}°)"
            )
        print(text)
    return 0
