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
"""


def help_text(module_name: str, command: str) -> str:
    """The ``--help`` output of one subcommand, as ``odobench COMMAND --help`` prints it."""
    module = importlib.import_module(f"odobench.commands.{module_name}")
    out = io.StringIO()
    argv0 = sys.argv[0]
    sys.argv[0] = f"odobench {command}"  # argparse's prog, as odobench.commands.main sets it
    try:
        with contextlib.redirect_stdout(out), contextlib.suppress(SystemExit):
            module.main(["--help"])
    finally:
        sys.argv[0] = argv0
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
    os.environ["COLUMNS"] = COLUMNS
    parts = [HEADER, "## odobench", "", "```text", top_usage(), "```", ""]
    for name, module in commands().items():
        parts += [f"## odobench {name}", "", "```text", help_text(module, name).rstrip(), "```", ""]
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
