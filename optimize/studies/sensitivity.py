"""The sensitivity study (paper VII.A.2): the grid's sweep and the seed-band subset's, the
probes and traces (``probes``), and the publication (``report.sensitivity``) rendered from
their data.

``run(spec)`` runs the missing sweep tasks (unless ``report_only``), the subset's cells first
at both seeds, holding the run directory and recording the run in its history
(``tuning.run_directory``); then it gathers the data (rows, task results, the probes' and
traces' records, computed where missing) and writes the publication. A publication whose
sweeps predate worlds (sweep.json names none) cannot be checked against this code's world:
with ``report_only`` its report is rendered from its stored records alone, with the
provenance it was published with (sensitivity.json's command, code, versions and machine).
"""

import json
import os
import sys
from dataclasses import dataclass, replace
from pathlib import Path

from odobench.errors import OdobenchError
from odobench.optimize.report.sensitivity import (
    SensitivityData,
    SweepSummary,
    seed_bands,
    standing_out,
    write_publication,
)
from odobench.optimize.studies import probes
from odobench.optimize.tuning.results import TaskResult
from odobench.optimize.tuning.run_directory import read_history, recorded_run
from odobench.optimize.tuning.sweep import (
    SweepDir,
    SweepSpec,
    connect,
    dashboard_link,
    predates_worlds,
    rows_of,
    run_sweep,
    stored_results,
    with_stored_budget,
)
from odobench.progress import say
from odobench.sim.datasets import Dataset, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.versions import code_version, machine, versions

HISTORY = "sensitivity-runs.json"
PUBLICATION = "sensitivity.json"


@dataclass(frozen=True)
class SensitivitySpec:
    """out: the run directory; grid and subset: the two sweeps (DIR/seed-S each); command:
    the command line that reruns the study; report_only: run no sweep task; workers,
    scheduler: where the tasks run (``sweep.connect``); progress: progress bars."""

    out: Path
    grid: SweepSpec
    subset: SweepSpec
    command: str
    report_only: bool = False
    workers: int | None = None
    scheduler: str | None = None
    progress: bool = True

    def directory(self, which: str) -> Path:
        """The sweep directory of "grid" or "subset"."""
        return self.out / f"seed-{(self.grid if which == 'grid' else self.subset).seed}"


@dataclass(frozen=True)
class SensitivityResult:
    """publication: what sensitivity.json holds; failed: the tasks this run left undone
    (none with ``report_only``)."""

    publication: dict
    failed: list[str]


def _legacy(spec: SensitivitySpec) -> bool:
    return all(predates_worlds(spec.directory(w)) for w in ("grid", "subset"))


def check(spec: SensitivitySpec) -> bool:
    """Refuse another sweep's directories before anything starts; True where the study's
    sweeps predate worlds (and ``report_only`` renders them as stored)."""
    legacy = spec.report_only and _legacy(spec)
    if not legacy:
        for which, sweep in (("grid", spec.grid), ("subset", spec.subset)):
            SweepDir(spec.directory(which), sweep)
    if spec.out.exists() and not spec.out.is_dir():
        raise OdobenchError(f"--out '{spec.out}' exists and is not a directory")
    return legacy


def run(spec: SensitivitySpec) -> SensitivityResult:
    if spec.report_only:  # the budgets the directories hold, not today's defaults
        spec = replace(
            spec,
            grid=with_stored_budget(spec.grid, spec.directory("grid")),
            subset=with_stored_budget(spec.subset, spec.directory("subset")),
        )
    legacy = check(spec)
    spec.out.mkdir(parents=True, exist_ok=True)
    if not spec.report_only:
        _run_sweeps(spec)
    data = _stored_data(spec) if legacy else _data(spec)
    publication = write_publication(spec.out, data)
    failed = (
        []
        if spec.report_only
        else sorted(
            t.name
            for which, sweep in (("grid", spec.grid), ("subset", spec.subset))
            for t in sweep.tasks()
            if not SweepDir(spec.directory(which), sweep).done(t)
        )
    )
    return SensitivityResult(publication, failed)


def _run_sweeps(spec: SensitivitySpec) -> None:
    """Run the missing tasks, the subset's cells first at both seeds (they give the seed
    band that the findings need; the grid's part of them is the grid's own sweep)."""
    fields = {"workers": spec.workers, "scheduler": bool(spec.scheduler)}
    with (
        recorded_run(spec.out, spec.out / HISTORY, "--out", **fields),
        connect(spec.scheduler, spec.workers) as client,
    ):
        link = dashboard_link(client)
        if link:
            say(f"Dask dashboard: {link}", file=sys.stderr)
        band_cells = replace(spec.grid, wheel=spec.subset.wheel, steer=spec.subset.steer)
        for sweep, where in ((band_cells, "grid"), (spec.subset, "subset"), (spec.grid, "grid")):
            run_sweep(sweep, spec.directory(where), client=client, progress=spec.progress)


def _summary(spec: SensitivitySpec, which: str, results: dict[str, TaskResult]) -> SweepSummary:
    sweep = spec.grid if which == "grid" else spec.subset
    return SweepSummary(
        seed=sweep.seed,
        reps=sweep.reps,
        particles=sweep.particles,
        iterations=sweep.iterations,
        optimizer=sweep.optimizer,
        tune_on=tuple(sweep.tune_on),
        cells=tuple(tuple(c) for c in sweep.cells),
        tasks=len(sweep.tasks()),
        tasks_done=len(results),
        tuning_wall_s=sum(
            float(r.tuning.get("wall_s", 0.0)) for r in results.values() if r.tuning is not None
        ),
        # the trace commands name the task files as seen from the report's folder
        tasks_path=Path(os.path.relpath(spec.directory(which) / "tasks", spec.out)),
        validation_reps=sweep.validation_reps,
    )


def _loaded(spec: SensitivitySpec, which: str, stored: bool) -> dict[str, TaskResult]:
    sweep = spec.grid if which == "grid" else spec.subset
    if stored:
        return stored_results(spec.directory(which), sweep)
    directory = SweepDir(spec.directory(which), sweep)
    return {t.name: r for t in sweep.tasks() if (r := directory.load(t)) is not None}


def _rows(sweep: SweepSpec, results: dict[str, TaskResult]):
    return rows_of((t, results[t.name]) for t in sweep.tasks() if t.name in results)


def _data(spec: SensitivitySpec) -> SensitivityData:
    """The data of sweeps this code can check: the probes and traces computed where their
    kept records do not match (``probes``), in the sweeps' world."""

    def cases(name: Dataset):
        return load_dataset(name, world=spec.grid.world).cases

    grid, subset = _loaded(spec, "grid", False), _loaded(spec, "subset", False)
    rows, seed_rows = _rows(spec.grid, grid), _rows(spec.subset, subset)
    summary = _summary(spec, "grid", grid)
    tasks = list(grid.values())
    keep = {tuple(c) for c in spec.subset.cells}
    base_rows = [r for r in rows if r.cell in keep]
    bands = seed_bands(base_rows, seed_rows)
    band = None if bands is None else bands["e_rp"]
    entries = standing_out(rows, band, summary.tasks_path, summary.seed, summary.validation_reps)
    tyre_radius = default_vehicle().geometry.tyre_radius
    seed, reps, bars = spec.grid.seed, spec.grid.validation_reps, spec.progress
    common = probes.probe_common_scale(
        [t for t in tasks if tuple(t.cell) in keep], spec.out, seed, reps, cases, bars
    )
    matched = probes.probe_matched_steering(tasks, spec.out, seed, reps, tyre_radius, cases, bars)
    traces = probes.explanations(entries, spec.out, reps, cases, bars)
    return SensitivityData(
        grid=summary,
        subset=_summary(spec, "subset", subset),
        rows=rows,
        seed_rows=seed_rows,
        grid_results=tasks,
        runs=read_history(spec.out / HISTORY),
        provenance={
            "command": spec.command,
            "code": code_version(),
            "versions": versions(),
            "machine": machine(),
        },
        common_scale=common,
        matched_steering=matched,
        traces=traces,
        tyre_radius=tyre_radius,
    )


def _stored_data(spec: SensitivitySpec) -> SensitivityData:
    """The data of a publication whose sweeps predate worlds, as stored: task files read as
    they are, the probes' and traces' records as kept, the provenance it was published with."""
    try:
        published = json.loads((spec.out / PUBLICATION).read_text(encoding="utf-8"))
        provenance = {k: published[k] for k in ("command", "code", "versions", "machine")}
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError) as e:
        raise OdobenchError(
            f"'{spec.out}': its sweeps record no world and its {PUBLICATION} no provenance "
            f"({e}); rerun the study"
        ) from None
    grid, subset = _loaded(spec, "grid", True), _loaded(spec, "subset", True)
    rows = _rows(spec.grid, grid)
    summary = _summary(spec, "grid", grid)
    seed_rows = _rows(spec.subset, subset)
    keep = {tuple(c) for c in spec.subset.cells}
    bands = seed_bands([r for r in rows if r.cell in keep], seed_rows)
    band = None if bands is None else bands["e_rp"]
    entries = standing_out(rows, band, summary.tasks_path, summary.seed, summary.validation_reps)
    return SensitivityData(
        grid=summary,
        subset=_summary(spec, "subset", subset),
        rows=rows,
        seed_rows=seed_rows,
        grid_results=list(grid.values()),
        runs=read_history(spec.out / HISTORY),
        provenance=provenance,
        common_scale=list(probes.read_probe_file(spec.out / probes.COMMON_SCALE_FILE).values()),
        matched_steering=list(
            probes.read_probe_file(spec.out / probes.MATCHED_STEERING_FILE).values()
        ),
        traces=probes.stored_explanations(entries, spec.out),
        tyre_radius=default_vehicle().geometry.tyre_radius,
    )
