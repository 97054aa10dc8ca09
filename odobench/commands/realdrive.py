#!/usr/bin/env python3
"""Run the UKF with tuned (or Table 1) σ's on logged drives and score the end poses against
the floor marks (paper VII.B): the end pose, and with --marks the end errors; several logs
give the box plot of Fig. 22.

    python scripts/realdrive.py LOG.csv [LOG2.csv …] --sigmas (table1 | DIR/result.json)
        --geometry (model | FILE.toml) [--marks MARKS.toml …] [--out DIR] [--json]

With several logs, give one --marks per log, in the same order.
"""

import argparse
import json
from pathlib import Path

from odobench.commands.common import ArgumentParser
from odobench.errors import OdobenchError
from odobench.optimize.realdrive.reallog import read_geometry, read_log, read_marks
from odobench.optimize.realdrive.scoring import end_errors, filter_log, measured_end_pose
from odobench.optimize.tuning.tune import load_sigmas, write_json_atomic
from odobench.sim.figures import pyplot
from odobench.sim.files import claim_directory, save_figure


def boxplot(rows: list[dict], path: Path) -> None:
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(8, 4))
    for ax, key, unit in (
        (axes[0], "end_pos_error_m", "end position error (m)"),
        (axes[1], "end_yaw_error_deg", "end orientation error (°)"),
    ):
        ax.boxplot([r[key] for r in rows if key in r])
        ax.set_ylabel(unit)
        ax.set_xticks([1], [f"{len(rows)} drives"])
        ax.grid(alpha=0.3)
    fig.suptitle("End errors of the logged drives (Fig. 22)")
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("logs", nargs="+", type=Path, metavar="LOG")
    p.add_argument("--sigmas", required=True, help="table1 or a tune result.json")
    p.add_argument("--geometry", required=True, help="model or a geometry TOML file")
    p.add_argument("--marks", type=Path, action="append", default=[], help="marks TOML per log")
    p.add_argument("--out", type=Path, help="write realdrive.json (and the box plot) here")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    if args.marks and len(args.marks) != len(args.logs):
        raise OdobenchError(f"--marks: give one per log ({len(args.logs)}), got {len(args.marks)}")
    if args.out:
        claim_directory(args.out)
    sigmas, label = load_sigmas(args.sigmas)
    r_xy, _ = read_geometry(args.geometry)
    rows = []
    for k, path in enumerate(args.logs):
        log = read_log(path)
        end = filter_log(log, sigmas, r_xy)[-1]
        row = {
            "log": str(path),
            "samples": len(log.t),
            "resampled": log.resampled,
            "end_x": float(end[0]),
            "end_y": float(end[1]),
            "end_yaw_rad": float(end[2]),
        }
        if args.marks:
            measured = measured_end_pose(read_marks(args.marks[k]))
            row.update(measured=measured, **end_errors(end, measured))
        rows.append(row)
    summary = {"sigmas": label, "drives": rows}
    if args.out:
        write_json_atomic(args.out / "realdrive.json", summary)
        if args.marks and len(rows) > 1:
            boxplot(rows, args.out / "realdrive_boxplot.png")
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    for r in rows:
        pose = f"({r['end_x']:.3f} m, {r['end_y']:.3f} m, {r['end_yaw_rad']:.4f} rad)"
        text = f"{r['log']}: end pose {pose}"
        if "end_pos_error_m" in r:
            text += (
                f"; against the marks: {r['end_pos_error_m'] * 100:.1f} cm, "
                f"{r['end_yaw_error_deg']:.2f}° (measurement 1σ "
                f"{r['measured']['sigma_position_m'] * 100:.1f} cm, "
                f"{r['measured']['sigma_yaw_deg']:.2f}°)"
            )
        print(text)
    return 0
