"""How much CPU time the hypervisor gave to other guests while a benchmark ran: the ``steal``
column of Linux's ``/proc/stat``, as a share of all CPU time over an interval.

On a shared virtual machine a benchmark's wall time moves with the host's load; a timing
published with its steal share says which runs saw a loaded host. None where the kernel does
not report it (not Linux, or no access).
"""

from pathlib import Path

PROC_STAT = Path("/proc/stat")
STEAL = 7  # the 8th number after "cpu": user nice system idle iowait irq softirq steal …


def parse_cpu_times(text: str) -> tuple[int, ...]:
    """The aggregate ``cpu`` line of a ``/proc/stat`` text as its numbers (clock ticks of
    user, nice, system, idle, iowait, irq, softirq, steal, guest, guest_nice; older kernels
    list fewer). Raises ValueError for a text without one that reaches steal."""
    for line in text.splitlines():
        fields = line.split()
        if fields and fields[0] == "cpu":
            times = tuple(int(f) for f in fields[1:])
            if len(times) <= STEAL:
                raise ValueError(f"/proc/stat: the cpu line has no steal column: {line!r}")
            return times
    raise ValueError("/proc/stat: no aggregate cpu line")


def cpu_times(path: Path = PROC_STAT) -> tuple[int, ...] | None:
    """The machine's CPU times (clock ticks) read from ``path`` now, or None where it cannot be
    read or holds no aggregate cpu line with a steal column."""
    try:
        return parse_cpu_times(Path(path).read_text())
    except (OSError, ValueError):
        return None


def steal_share(before: tuple[int, ...] | None, after: tuple[int, ...] | None) -> float | None:
    """The stolen share (0 … 1) of all CPU time between two ``cpu_times`` readings; the
    guest columns (counted in user already) are left out of the total. None if either is None
    or no time passed."""
    if before is None or after is None:
        return None
    delta = [b - a for a, b in zip(before[: STEAL + 1], after[: STEAL + 1], strict=True)]
    total = sum(delta)
    return delta[STEAL] / total if total > 0 else None


def rounded(share: float | None) -> float | None:
    """A share as the JSON reports it: 3 decimals, None kept."""
    return None if share is None else round(share, 3)
