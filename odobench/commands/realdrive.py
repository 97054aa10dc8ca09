"""Run the UKF with tuned (or Table 1) σ's on logged drives and score the end poses against
the floor marks (paper VII.B): the end pose, and with --marks the end errors; several logs
give the box plot of Fig. 22.

    odobench realdrive LOG [LOG2 …] --sigmas (table1 | DIR/result.json)
        --geometry (model | FILE.toml) [--marks MARKS.toml …] [--topics TOPICS.toml]
        [--out DIR [--rosbag]] [--json]

A LOG is a CSV file or a ROS 2 bag (a rosbag2 directory, MCAP or sqlite3; --topics names its
topics and joints, see optimize/realdrive/rosbag.py). With several logs, give one --marks per
log, in the same order. With --out, each log's estimated track goes to DIR/NAME.rep00.LABEL.tum
(evo's TUM format; the naming of optimize/report/tum.py, LABEL table1 or tuned) and with
--rosbag also to the rosbag2 DIR/NAME.odometry (nav_msgs/Odometry on /odobench/estimate, and
the marks' end pose on /odobench/truth where --marks are given).
A filter that diverges or loses its track is an error naming the sample; its track up to there
is still written.
"""

import argparse
import json
from dataclasses import replace
from pathlib import Path

from odobench.commands.common import ArgumentParser, add_json_arg, add_out_arg, output_dir
from odobench.optimize.studies import realdrive
from odobench.optimize.tuning.tune import load_sigmas


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("logs", nargs="+", type=Path, metavar="LOG", help="CSV log or rosbag2 dir")
    p.add_argument("--sigmas", required=True, help="table1 or a tune result.json")
    p.add_argument("--geometry", required=True, help="model or a geometry TOML file")
    p.add_argument("--marks", type=Path, action="append", default=[], help="marks TOML per log")
    p.add_argument(
        "--topics", type=Path, help="a bag's topics and joints, TOML (default: /imu, /joint_states)"
    )
    p.add_argument(
        "--rosbag", action="store_true", help="also write the tracks as rosbag2 (MCAP) under --out"
    )
    add_out_arg(p, required=False, help="write realdrive.json (and the box plot) here")
    add_json_arg(p)
    args = p.parse_args(argv)
    sigmas, label = load_sigmas(args.sigmas)
    spec = realdrive.RealDriveSpec(  # checks --marks and --rosbag before --out is claimed
        logs=tuple(args.logs),
        sigmas=sigmas,
        sigmas_from=args.sigmas,
        label=label,
        geometry=args.geometry,
        marks=tuple(args.marks),
        topics=args.topics,
        out=args.out,
        rosbag=args.rosbag,
    )
    if args.out:
        spec = replace(spec, out=output_dir(args.out))
    result = realdrive.run(spec)
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
        return 0
    for r in result.drives:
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
