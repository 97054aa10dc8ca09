#!/usr/bin/env python3
"""Write docs/cli.md, the command-line reference, from the commands' own parsers.

    python scripts/cli_reference.py           # rewrite docs/cli.md
    python scripts/cli_reference.py --check   # exit 1 if docs/cli.md is stale

Each subcommand's ``--help`` is captured in-process (``odobench.commands.<module>.main``), so
the page is what the parsers say and nothing else.
"""

import argparse
import contextlib
import importlib
import io
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "cli.md"
COLUMNS = "100"  # argparse wraps to $COLUMNS: fixed, so the page does not follow the terminal
LEAVING = {"bench"}  # the benchmark harness is a developer script, not a user command

HEADER = """\
# Command-line reference

Every `odobench` subcommand with every option and its default, as its parser prints it
(`odobench COMMAND --help`; `python -m odobench COMMAND` is the same). This page is generated
by `python scripts/cli_reference.py` from the parsers; do not edit it by hand. How to use the
commands for a job: [README](../README.md); what their files hold: [formats](formats.md).

What every command shares:

- `--quiet` (`-q`): no progress bars and no chatter (what it is doing, which files it wrote);
  its results and `--json` output stay. Progress bars go to stderr and only when stderr is a
  terminal, so a log file (`odobench demo > demo.log 2>&1`) gets none.
- `--json` prints the command's result to stdout and names what it describes: a
  `format_version` and the sensors, dataset(s), seed and repetitions it ran with.
- Bad input is checked before the work it would waste: a bad value ends in one line
  `error: …` on stderr naming the file, row, column or option and the valid range, exit
  status 2, and nothing written. Run directories are created, checked writable and locked
  first (a directory the failed command created is removed again), results are replaced
  atomically, and a second run on a locked directory is refused. Limits: `--particles`
  1…4096, `--iters` 1…10 000, `--reps` 1…1000 (and what fits in half the free memory),
  `--seed` 0…2³²−1, σ's 1e−9…1e3 in their SI units.
"""


def help_text(module_name: str, command: str) -> str:
    """The ``--help`` output of one subcommand, as ``odobench COMMAND --help`` prints it; an
    error if it does not exit with status 0."""
    module = importlib.import_module(f"odobench.commands.{module_name}")
    out = io.StringIO()
    argv0 = sys.argv[0]
    sys.argv[0] = f"odobench {command}"  # argparse's prog, as odobench.commands.main sets it
    code = 0
    try:
        with contextlib.redirect_stdout(out):
            module.main(["--help"])
    except SystemExit as stop:
        code = stop.code or 0
    finally:
        sys.argv[0] = argv0
    if code != 0:
        raise RuntimeError(f"odobench {command} --help exited with {code}")
    return out.getvalue().rstrip() + "\n"


def commands() -> dict[str, str]:
    """subcommand -> module, the ones the reference covers."""
    from odobench.commands.main import COMMANDS

    return {name: module for name, (module, _) in COMMANDS.items() if name not in LEAVING}


def top_usage() -> str:
    from odobench.commands.main import COMMANDS

    width = max(map(len, COMMANDS))
    lines = [f"  {n:<{width}}  {what}" for n, (_, what) in COMMANDS.items() if n not in LEAVING]
    return "usage: odobench COMMAND [options]   (odobench COMMAND --help)\n\n" + "\n".join(lines)


def render() -> str:
    """The page, as docs/cli.md should hold it."""
    before = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = COLUMNS
    try:
        parts = [HEADER, "## odobench", "", "```text", top_usage(), "```", ""]
        for name, module in commands().items():
            text = help_text(module, name).rstrip()
            parts += [f"## odobench {name}", "", "```text", text, "```", ""]
    finally:
        if before is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = before
    return "\n".join(parts).rstrip() + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--check", action="store_true", help="exit 1 if docs/cli.md is stale")
    args = p.parse_args(argv)
    text = render()
    if args.check:
        if not PAGE.exists() or PAGE.read_text(encoding="utf-8") != text:
            print(f"{PAGE.relative_to(ROOT)} is stale: run python scripts/cli_reference.py")
            return 1
        return 0
    PAGE.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
