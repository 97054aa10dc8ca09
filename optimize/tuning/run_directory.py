"""A run directory held by one run at a time: its lock, its history of runs and the signals
that end a run cleanly.

The history (a JSON list, e.g. DIR/sensitivity-runs.json) has one record per run: when it
started, its wall time in s (None while it runs, or where it was killed outright), whether it
completed, and what the caller adds (workers, scheduler). A run cut short by Ctrl-C or a plain
kill (SIGTERM) still records its wall time: SIGTERM is turned into ``SystemExit`` for the
run's duration, so both leave through the same ``finally``.
"""

import json
import os
import signal
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from odobench.errors import OdobenchError
from odobench.sim.files import lock_directory, write_json_atomic


def read_history(path: Path) -> list[dict]:
    """The earlier runs' records at ``path``, or none where it does not exist."""
    path = Path(path)
    if not path.exists():
        return []
    try:
        history = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise OdobenchError(f"'{path}' is unreadable ({e}); move it aside") from None
    if not isinstance(history, list):
        raise OdobenchError(f"'{path}' is not a list of runs; move it aside")
    return history


def _terminate(signum, frame) -> None:
    raise SystemExit(128 + signum)


@contextmanager
def terminate_as_exit() -> Iterator[None]:
    """Within the block, SIGTERM raises ``SystemExit(128 + SIGTERM)`` (as Ctrl-C raises
    ``KeyboardInterrupt``), so that cleanup in ``finally`` runs; the previous handler is put
    back after."""
    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@contextmanager
def recorded_run(directory: Path, history: Path, what: str, **fields) -> Iterator[dict]:
    """Hold ``directory``'s lock (``what`` names it in the refusal a second run gets) and
    record the run in ``history``: the record (yielded) is written when the run starts and
    again when it ends, with its wall time (s) and whether the block completed."""
    fd = lock_directory(directory, what)
    try:
        with terminate_as_exit():
            runs = read_history(history)
            record = {
                "started": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
                "wall_s": None,
                "completed": False,
                **fields,
            }
            runs.append(record)
            write_json_atomic(history, runs)
            start = time.perf_counter()
            try:
                yield record
                record["completed"] = True
            finally:
                record["wall_s"] = round(time.perf_counter() - start, 1)
                write_json_atomic(history, runs)
    finally:
        os.close(fd)
