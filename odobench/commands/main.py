"""The ``odobench`` console command: one subcommand per job (``odobench demo --quick``)."""

import importlib
import sys

from odobench.commands.common import run

# subcommand -> (module in odobench.commands, what it does)
COMMANDS = {
    "demo": ("demo", "the main job: tune on DSE, validate on DSA, report, rerun recording"),
    "simulate": ("simulate", "drive maneuvers in MuJoCo (Drives, optionally measurements)"),
    "datasets": ("datasets", "build the DSA and DSE datasets (and their figures)"),
    "tune": ("tune", "tune the 7 σ's with an optimizer on a dataset"),
    "validate": ("validate", "score σ's on a dataset over noise repetitions"),
    "attribute": ("attribute", "trace why one set of σ's validates worse than another"),
    "compare": ("compare", "tune on DSE and DSA over seeds, validate each on both, paired"),
    "budget": ("budget", "the budget study: convergence over seeds, half and twice the budget"),
    "optimizers": ("optimizers", "PSO, CMA-ES and random search at equal budget over seeds"),
    "errorbudget": ("errorbudget", "what each error source of a world costs the odometry"),
    "factors": ("factors", "how much each sensor's class matters, per world, from sweeps"),
    "sweep": ("sweep", "the sensitivity analysis over sensor classes (Dask)"),
    "sensitivity": (
        "sensitivity",
        "the full sensitivity analysis: both tunings, seed band, report",
    ),
    "view": ("view", "write a rerun recording of test cases and their estimates"),
    "realdrive": ("realdrive", "run the odometry on a logged real drive"),
    "example-log": ("example_log", "write the example real-drive log from a simulated run"),
}


def usage() -> str:
    width = max(map(len, COMMANDS))
    lines = [f"  {name:<{width}}  {what}" for name, (_, what) in COMMANDS.items()]
    return "usage: odobench COMMAND [options]   (odobench COMMAND --help)\n\n" + "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    args = sys.argv[1:] if argv is None else list(argv)
    if not args or args[0] in ("-h", "--help"):
        print(usage())
        sys.exit(0 if args else 2)
    if args[0] not in COMMANDS:
        print(f"error: odobench: unknown command {args[0]!r}\n\n{usage()}", file=sys.stderr)
        sys.exit(2)
    module = importlib.import_module(f"odobench.commands.{COMMANDS[args[0]][0]}")
    sys.argv[0] = f"odobench {args[0]}"  # argparse's prog
    run(module.main, args[1:])
