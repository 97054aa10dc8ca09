"""Make the example real-drive files from a simulated DSA maneuver with the real-um7 sensors:
the log, the vehicle geometry and the floor marks of its true end pose.

    odobench example-log --out examples [--maneuver garage-right-45]
"""

from pathlib import Path

from odobench.commands.common import (
    ArgumentParser,
    add_out_arg,
    add_world_arg,
    output_dir,
    world_from_args,
)
from odobench.optimize.studies import example_log
from odobench.progress import say


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    add_out_arg(p, required=False, default=Path("examples"), help="folder for the files")
    p.add_argument("--maneuver", default="garage-right-45", help="a DSA maneuver")
    p.add_argument(
        "--seed", type=int, default=0, help="experiment seed (the sensors' validation stream)"
    )
    add_world_arg(p)
    args = p.parse_args(argv)
    world = world_from_args(args)
    out = output_dir(args.out)
    written = example_log.run(example_log.ExampleLogSpec(out, args.maneuver, args.seed, world))
    say(f"wrote {', '.join(str(p) for p in written)}")
    return 0
