"""How much each sensor's class matters, per world: coarse / fine ratios from 2 × 2 × 2 sweeps.

    odobench factors --sweep DIR [--sweep DIR …] --out DIR [--tuned-on DSE]
        [--validated-on DSA] [--metric e_rp] [--json]

Each DIR is an ``odobench sweep`` over two classes of each sensor (e.g. --wheel 1,5
--steer 1,5 --gyro 1,8), in some world and with some seed; sweeps of the same world and
different seeds pool. Per world and sensor: the ratios of the metric with its coarse class to
that with its fine one, over the other sensors' classes and the seeds (median, 90 %
bootstrap interval), which sensors matter (the interval above 1) and which dominates (its
interval above every other's). Writes DIR/factors.json and DIR/factors.md.
"""

import json
from pathlib import Path

from odobench.commands.common import ArgumentParser, add_json_arg, add_out_arg, output_dir
from odobench.optimize.report.factors import factors_markdown
from odobench.optimize.studies import factors


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--sweep", action="append", type=Path, required=True, metavar="DIR")
    add_out_arg(p)
    p.add_argument("--tuned-on", default="DSE", help="the tuning whose rows are compared")
    p.add_argument("--validated-on", default="DSA", help="the validation dataset")
    p.add_argument("--metric", default="e_rp", help="a criterion of results.csv")
    add_json_arg(p)
    args = p.parse_args(argv)
    spec = factors.FactorsSpec(tuple(args.sweep), args.tuned_on, args.validated_on, args.metric)
    pooled = factors.pooled_rows(spec)  # the sweeps read before the directory is claimed
    report = factors.run(spec, output_dir(args.out), pooled)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(factors_markdown(report), end="")
    return 0
