"""The sweep study (``odobench sweep``): run a sweep's missing tasks and write its table and
report (``report.sweep_report``)."""

import sys
import time
from dataclasses import dataclass
from pathlib import Path

from odobench.optimize.report.sweep_report import findings, write_report
from odobench.optimize.tuning.sweep import SweepDir, SweepSpec, connect, dashboard_link, run_sweep
from odobench.progress import say


@dataclass(frozen=True)
class SweepStudySpec:
    """The sweep, its directory and where its tasks run (``sweep.connect``)."""

    sweep: SweepSpec
    out: Path
    workers: int | None = None
    scheduler: str | None = None


@dataclass(frozen=True)
class SweepStudyResult:
    """summary: the run ("ran", "skipped", "failed": {task: error}, "wall_s" in s) with the
    sweep's settings; findings: the report's statements; report: report.md's path, None
    without rows."""

    summary: dict
    findings: list[str]
    report: Path | None


def spec_text(spec: SweepSpec) -> str:
    return (
        f"{len(spec.cells)} cells (wheel {list(spec.wheel)}, steering {list(spec.steer)}, "
        f"gyro {list(spec.gyro)}), tuned on {', '.join(spec.tune_on)}; {spec.optimizer} "
        f"{spec.particles} particles × {spec.iterations} iterations, {spec.reps} repetitions, "
        f"seed {spec.seed}."
    )


def run(spec: SweepStudySpec) -> SweepStudyResult:
    sweep = spec.sweep
    SweepDir(spec.out, sweep)  # refuses another sweep's directory before anything starts
    start = time.perf_counter()
    with connect(spec.scheduler, spec.workers) as client:
        link = dashboard_link(client)
        if link:
            say(f"Dask dashboard: {link}", file=sys.stderr)
        ran = run_sweep(sweep, spec.out, client=client, progress=True)
    summary = {
        "wheel": list(sweep.wheel),
        "steer": list(sweep.steer),
        "gyro": list(sweep.gyro),
        "tune_on": list(sweep.tune_on),
        "optimizer": sweep.optimizer,
        "particles": sweep.particles,
        "iterations": sweep.iterations,
        "reps": sweep.reps,
        "seed": sweep.seed,
        **ran,
        "wall_s": round(time.perf_counter() - start, 1),
    }
    rows = SweepDir(spec.out, sweep).rows()
    report = write_report(rows, spec.out, spec_text(sweep)) if rows else None
    return SweepStudyResult(summary, findings(rows) if rows else [], report)
