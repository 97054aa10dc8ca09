"""What every command shares: its argument parser (``--help`` with every default, ``--quiet``),
the tuning options, the run directory and how errors end a command (one line, exit status 2)."""

import argparse
import os
import sys
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from odobench.errors import OdobenchError
from odobench.optimize.tuning.evaluation import noise_seed
from odobench.optimize.tuning.optimizers import OPTIMIZERS
from odobench.optimize.tuning.tune import MAX_REPS, TuneSettings
from odobench.progress import set_quiet
from odobench.sim.files import abandon_claims, claim_directory
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.world import DEFAULT_WORLD, NAMED, World, load_world

DEFAULT_SEEDS = 5
MAX_SEEDS = 100


JSON_FORMAT_VERSION = 1  # of the --json outputs that have no result type of their own

REPS_HELP = (
    "noise repetitions per test case, or 'auto' (doubling from 4 until Table 1's 95 %% error "
    "band moves by under 5 %%, as tune chooses)"
)


def reps_arg(text: str) -> int | str:
    if text == "auto":
        return text
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer or 'auto', got {text!r}") from None


def add_tuning_args(
    p: argparse.ArgumentParser,
    reps_auto: bool = True,
    optimizer: bool = True,
    budget: tuple[int, int] = (TuneSettings.iterations, TuneSettings.reps),
) -> None:
    """--particles, --iters, --optimizer, --reps, --seed; ``reps_auto`` False where a fixed
    count is needed (the sweep, the budget study), ``optimizer`` False where the command
    takes its optimizers otherwise (the optimizer study); ``budget``: the default iterations
    and repetitions (the sweep's are the analysis's, ``SweepSpec``)."""
    p.add_argument(
        "--particles",
        type=int,
        default=TuneSettings.particles,
        help="points per iteration (PSO's swarm, CMA-ES' population, random search's batch)",
    )
    p.add_argument("--iters", type=int, default=budget[0], help="optimizer iterations")
    if optimizer:
        p.add_argument(
            "--optimizer",
            choices=list(OPTIMIZERS),
            default=TuneSettings.optimizer,
            help="tuning optimizer (pso is the paper's)",
        )
    if reps_auto:
        p.add_argument("--reps", type=reps_arg, default=budget[1], help=REPS_HELP)
    else:
        p.add_argument(
            "--reps", type=int, default=budget[1], help="noise repetitions per test case"
        )
    p.add_argument("--seed", type=int, default=TuneSettings.seed, help="experiment seed")


def add_sensors_arg(p: argparse.ArgumentParser, defaults: tuple[str, ...]) -> None:
    """``--sensors CFG``, repeatable; read it with ``sensor_configs``."""
    p.add_argument(
        "--sensors",
        action="append",
        metavar="CFG",
        help=f"sensor configuration (repeatable; default: {', '.join(defaults)})",
    )


def sensor_configs(given: list[str] | None, defaults: tuple[str, ...]) -> list:
    """The SensorConfigs of ``--sensors`` (or the defaults); one named twice is refused."""
    names = list(given or defaults)
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise OdobenchError(f"--sensors: {', '.join(twice)} named twice")
    return [SensorConfig.parse(n) for n in names]


def add_reps_arg(p: argparse.ArgumentParser, default: int = 8, help: str = REPS_HELP) -> None:
    """``--reps N|auto`` outside the tuning options (validate, simulate); resolve 'auto' with
    ``tune.resolve_reps`` once the test cases are there."""
    p.add_argument("--reps", type=reps_arg, default=default, help=help)


def check_noise_args(reps: int | str, seed: int) -> None:
    """--reps and --seed of a validation or a view, checked before any data is loaded ('auto'
    passes: ``tune.resolve_reps`` turns it into a count)."""
    if reps == "auto":
        pass
    elif isinstance(reps, bool) or not isinstance(reps, int) or not 1 <= reps <= MAX_REPS:
        raise OdobenchError(f"--reps must be an integer in 1..{MAX_REPS}, got {reps!r}")
    noise_seed(seed, "validate")  # raises naming the valid range


def settings_from_args(args) -> TuneSettings:
    return TuneSettings(
        particles=args.particles,
        iterations=args.iters,
        reps=args.reps,
        seed=args.seed,
        optimizer=args.optimizer,
    )


def add_out_arg(
    p: argparse.ArgumentParser, *, required: bool = True, default: Path | None = None, help=None
) -> None:
    """``--out DIR``, the run directory; claim it with ``output_dir(args.out)`` before any
    work (created, checked writable, locked)."""
    p.add_argument(
        "--out", required=required, default=default, type=Path, help=help or "run directory"
    )


def add_json_arg(p: argparse.ArgumentParser, help=None) -> None:
    """``--json``: print the command's result as JSON instead of text (progress bars, on a
    terminal's stderr, stay unless --quiet)."""
    p.add_argument("--json", action="store_true", help=help or "print the result as JSON")


def add_cache_arg(p: argparse.ArgumentParser) -> None:
    """``--cache DIR``: the Drive cache (``sim.cache.cache_dir`` resolves a missing one)."""
    p.add_argument(
        "--cache", type=Path, help="Drive cache ($ODOBENCH_CACHE or the user cache directory)"
    )


def add_world_arg(p: argparse.ArgumentParser) -> None:
    """``--world NAME|FILE``: what the filter does not know about the vehicle (``sim.world``);
    read it with ``world_from_args``."""
    p.add_argument(
        "--world",
        default=DEFAULT_WORLD,
        metavar="NAME|FILE",
        help=f"world: {', '.join(NAMED)} or a world file (docs/world.md)",
    )


def world_from_args(args) -> World:
    """The World of ``--world`` (an OdobenchError naming the option for a bad one)."""
    return load_world(args.world)


def output_dir(path: Path, what: str = "--out") -> Path:
    """The run directory, created, checked writable and locked before any work."""
    return claim_directory(path, what)


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """The commands' ``--help``: the description as written (its usage lines), and every
    option that has a default says it, ``(default: …)``, unless its help already does."""

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if (
            "%(default)" in text
            or "(default" in text
            or default is None
            or default is False
            or default is argparse.SUPPRESS
            or default == []
            or (not action.option_strings and action.nargs not in ("?", "*"))
        ):
            return text
        return f"{text} (default: %(default)s)".lstrip()


class ArgumentParser(argparse.ArgumentParser):
    """argparse with its errors as one line ``error: …`` (exit 2), like the project's, every
    default in ``--help`` (``HelpFormatter``), and ``--quiet`` on every command: parsing sets
    ``odobench.progress.set_quiet`` (no progress bars, no chatter; results stay)."""

    def __init__(self, *args, formatter_class=HelpFormatter, **kwargs):
        if formatter_class is argparse.RawDescriptionHelpFormatter:  # what the commands ask for
            formatter_class = HelpFormatter  # … with the defaults
        kwargs.setdefault("allow_abbrev", False)  # `--maneuver` must not mean --maneuver-file
        super().__init__(*args, formatter_class=formatter_class, **kwargs)
        self.add_argument(
            "-q",
            "--quiet",
            action="store_true",
            help="no progress bars and no chatter (results and --json output stay)",
        )

    def parse_args(self, args=None, namespace=None):
        parsed = super().parse_args(args, namespace)
        set_quiet(parsed.quiet)
        return parsed

    def error(self, message: str):
        print(f"error: {self.prog}: {message} (see --help)", file=sys.stderr)
        sys.exit(2)


def run(main: Callable[..., int], argv: list[str] | None = None) -> None:
    """Run a command's ``main(argv)``; project errors become one line on stderr and exit
    status 2, and run directories a failed command created empty are removed."""
    try:
        code = main(argv)
    except OdobenchError as e:
        abandon_claims()
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
    except (OverflowError, RecursionError) as e:  # a number or nesting no reader takes
        abandon_claims()
        print(f"error: an input is too large or too deeply nested ({e})", file=sys.stderr)
        sys.exit(2)
    except BrokenPipeError:  # `odobench … | head`: the reader left; what was written stays
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit
        sys.exit(1)
    except BaseException:  # argparse's exit, an interrupt, a bug: leave no empty folders
        abandon_claims()
        raise
    if code:
        abandon_claims()
    sys.exit(code)


def add_seeds_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--seeds",
        type=int,
        default=DEFAULT_SEEDS,
        help=f"number of seeds (--seed, --seed + 1, …; 1..{MAX_SEEDS})",
    )


def seed_list(args) -> list[int]:
    """--seed … --seed + --seeds − 1, checked (each a valid tuning seed) before any work."""
    if isinstance(args.seeds, bool) or not 1 <= args.seeds <= MAX_SEEDS:
        raise OdobenchError(f"--seeds must be an integer in 1..{MAX_SEEDS}, got {args.seeds!r}")
    seeds = [args.seed + k for k in range(args.seeds)]
    settings = settings_from_args(args)
    for s in (seeds[0], seeds[-1]):
        replace(settings, seed=s)  # raises naming the seed's range
    return seeds


TUM_UNDER_OUT = Path("<OUT>/tum")  # --export-tum without DIR


def add_export_tum_arg(p: argparse.ArgumentParser, what: str) -> None:
    """``--export-tum [DIR]``: TUM trajectories (every repetition) into OUT/tum, or DIR."""
    p.add_argument(
        "--export-tum",
        type=Path,
        nargs="?",
        const=TUM_UNDER_OUT,
        metavar="DIR",
        help=f"TUM trajectories of {what} (every repetition), into OUT/tum (or DIR)",
    )


def export_tum_dir(args, out: Path | None) -> Path | None:
    """The claimed folder ``--export-tum`` names (OUT/tum without DIR), or None."""
    if args.export_tum is None:
        return None
    if args.export_tum == TUM_UNDER_OUT:
        if out is None:
            raise OdobenchError("--export-tum without DIR writes into --out/tum: give --out")
        args.export_tum = out / "tum"
    return output_dir(args.export_tum, "--export-tum")
