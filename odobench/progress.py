"""Progress bars, one helper for all of odobench: tqdm on stderr, drawn only when stderr is a
terminal (tqdm's ``disable=None``), never with ``--quiet``.

Library code keeps its ``progress: bool`` argument ("the caller would like a bar") and passes
it as ``enabled``; this module decides whether one is drawn. ``set_quiet`` is the command
line's ``--quiet`` (``odobench.commands.common.ArgumentParser`` sets it on every parse), and
``say`` is a command's chatter (what it is doing, what it wrote), which ``--quiet`` silences;
results and ``--json`` output are printed directly and always stay.
"""

import sys
from collections.abc import Iterable

from tqdm import tqdm

_quiet = False


def set_quiet(quiet: bool) -> None:
    """``--quiet``: no progress bars and no chatter from here on (until set again)."""
    global _quiet
    _quiet = bool(quiet)


def is_quiet() -> bool:
    return _quiet


def progress(
    iterable: Iterable | None = None,
    *,
    desc: str,
    unit: str = "it",
    total: int | None = None,
    enabled: bool = True,
    leave: bool = True,
):
    """A tqdm bar over ``iterable`` (or a manual one of ``total`` steps: ``update``,
    ``set_postfix``, ``close``) on stderr; a silent one when ``enabled`` is false, under
    ``--quiet`` or when stderr is not a terminal (a log file gets no bar lines)."""
    return tqdm(
        iterable,
        desc=desc,
        unit=unit,
        total=total,
        leave=leave,
        file=sys.stderr,
        disable=True if (_quiet or not enabled) else None,
    )


def say(*args, **kwargs) -> None:
    """``print`` for chatter (stdout unless ``file=`` says otherwise); silent under
    ``--quiet``."""
    if not _quiet:
        print(*args, **kwargs)
