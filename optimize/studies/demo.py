"""The end-to-end demo: simulate DSA and DSE (cached), tune the UKF on DSE, validate Table 1 and
the tuned σ's on DSA and DSE with held-out noise, and write the report with its figures,
result.json and demo.rrd into one run directory (``odobench demo``)."""

import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from odobench.estimator.noise import TABLE1, TUNED
from odobench.optimize.report.markdown import write_demo_report
from odobench.optimize.report.plots import bundle_figure, convergence_figure, error_band_figure
from odobench.optimize.report.recording import new_recording_id, write_recording
from odobench.optimize.report.tum import TABLE1_LABEL, TUNED_LABEL
from odobench.optimize.studies.views import bundle_cases, case_rows, case_views, export_tum
from odobench.optimize.tuning.evaluation import Evaluator
from odobench.optimize.tuning.metrics import Criteria, Evaluation, pose_errors
from odobench.optimize.tuning.seeds import repetition_intervals
from odobench.optimize.tuning.tune import TuneSettings, tune
from odobench.progress import say
from odobench.sim.coverage import coverage
from odobench.sim.datasets import VALIDATED_ON, Dataset, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.dsa import dsa_maneuvers
from odobench.sim.feasible import feasible_set_for
from odobench.sim.figures import dsa_gallery_figure, dse_path_figure, state_coverage_figure
from odobench.sim.files import write_json_atomic
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.world import DEFAULT_WORLD, World, load_world

DEFAULT_SENSORS = "real-um7"
FORMAT_VERSION = 1  # of result.json: the tuning (tuning noise) and the validation (held-out noise)
FULL = TuneSettings(particles=16, iterations=20, reps=8, seed=0)
QUICK = TuneSettings(particles=6, iterations=3, reps=2, seed=0)


@dataclass(frozen=True)
class DemoSpec:
    """out: the run directory (claimed by the caller); quick: the tiny budget (a smoke test);
    sensors: a configuration name; export_tum_dir: where DSA's TUM files go (every
    repetition), None for none; cache: the Drive cache (None: the user's); world: a name or a
    file."""

    out: Path
    quick: bool = False
    sensors: str = DEFAULT_SENSORS
    export_tum_dir: Path | None = None
    cache: Path | None = None
    world: str | Path | World = DEFAULT_WORLD


@dataclass(frozen=True)
class DemoOutcome:
    """summary: what result.json holds; report: the Markdown report's path."""

    summary: dict
    report: Path


def run(spec: DemoSpec) -> DemoOutcome:
    """Simulate, tune on DSE, validate on both datasets and write everything under
    ``spec.out``."""
    start = time.perf_counter()
    out, quick, cache, export_tum_dir = spec.out, spec.quick, spec.cache, spec.export_tum_dir
    config = SensorConfig.parse(spec.sensors)
    settings = QUICK if quick else FULL
    geometry = default_vehicle().geometry
    say("1/4 datasets")
    world = spec.world if isinstance(spec.world, World) else load_world(spec.world)
    data = {d: load_dataset(d, cache=cache, progress=True, world=world) for d in VALIDATED_ON}
    say("2/4 tuning on DSE")
    outcome = tune(
        data[Dataset.DSE].cases, config, settings, r_xy=geometry.r_xy, dataset="DSE", progress=True
    )
    result = outcome.result
    tuned = outcome.record.sigmas  # (7,) in TUNED order
    say("3/4 validating on held-out noise")
    candidates = np.stack([TABLE1.tuned(), tuned])
    validated = {
        on: _validate(data[on].cases, config, settings, candidates, geometry.r_xy) for on in data
    }
    say("4/4 figures, report, recording")
    out.mkdir(parents=True, exist_ok=True)
    figures = _dataset_figures(data, geometry, out)
    figures["convergence"] = convergence_figure(
        result["cost_history"],
        result["criterion_before"]["e_rp"],
        out / "convergence.png",
        f"PSO on DSE, {config.name}",
    )
    figures.update(_error_bands(validated, config, out))
    figures.update(
        _dsa_views(validated[Dataset.DSA], candidates, config, geometry, out, export_tum_dir)
    )
    summary = {
        "format_version": FORMAT_VERSION,
        "sensors": config.name,
        "world": world.label(),
        "quick": quick,
        "sigmas": result["sigmas"],  # the tuned σ's (what --sigmas FILE reads)
        "tuning": {"noise": "tuning", **result},
        "validation": {
            "noise": "validation",
            "reps": settings.reps,
            "datasets": {on: v.to_json() for on, v in validated.items()},
        },
        "table5": _table5(data, feasible_set_for(geometry.r_xy)),
        "demo_wall_s": round(time.perf_counter() - start, 1),
    }
    write_json_atomic(out / "result.json", summary)
    return DemoOutcome(summary, write_demo_report(out, summary, figures))


@dataclass(frozen=True)
class _Validated:
    """One dataset's validation of (Table 1, tuned): the evaluator, its Evaluation, and by
    label the criteria rows, the end errors' mean / median / p95 with intervals over
    repetitions, and the per-case rows."""

    evaluator: Evaluator
    evaluation: Evaluation
    table: dict
    end_errors: dict
    cases: dict

    def to_json(self) -> dict:
        return {"criteria": self.table, "end_errors": self.end_errors, "cases": self.cases}


LABELS = (TABLE1_LABEL, TUNED_LABEL)  # the TUM files' and the recording's labels


def _validate(cases, config, settings, candidates, r_xy) -> _Validated:
    ev = Evaluator(
        cases,
        config,
        reps=settings.reps,
        seed=settings.seed,
        purpose="validate",
        r_xy=r_xy,
    )
    scored = ev.evaluate_sigmas(candidates)
    table = {label: scored.criteria.row(k) for k, label in enumerate(LABELS)}
    rows = {label: [asdict(r) for r in case_rows(ev, scored, k)] for k, label in enumerate(LABELS)}
    ends = {label: _end_errors(ev, scored, k) for k, label in enumerate(LABELS)}
    return _Validated(ev, scored, table, ends, rows)


def _end_errors(ev: Evaluator, scored, k: int) -> dict:
    """End position (m) and orientation (°) errors of configuration k: mean, median, p95 over
    all case × repetition series, with intervals over repetitions."""
    pos, yaw = pose_errors(scored.poses[k][:, -1], ev.truth[:, -1])
    n_cases = len(ev.cases)
    return {
        name: {s: e.to_json() for s, e in repetition_intervals(v.reshape(n_cases, -1)).items()}
        for name, v in (("pos_m", pos), ("yaw_deg", yaw))
    }


def _dataset_figures(data, geometry, out: Path) -> dict:
    """The datasets' figures: state coverage, the DSE path, the DSA gallery."""
    dsa, dse = data[Dataset.DSA], data[Dataset.DSE]
    feasible = feasible_set_for(geometry.r_xy)
    return {
        "state_coverage": state_coverage_figure(
            dsa.cases, dse.cases, feasible, out / "state_coverage.png"
        ),
        "dse_path": dse_path_figure(dse.sources[0], dse.cases, out / "dse_path.png"),
        "dsa_gallery": dsa_gallery_figure(
            dsa_maneuvers(geometry), dsa.cases, out / "dsa_gallery.png"
        ),
    }


def _dsa_views(validated: _Validated, candidates, config, geometry, out, export_tum_dir) -> dict:
    """Error bands and bundles on DSA (figures), the rerun recording and the TUM export."""
    ev, evaluation = validated.evaluator, validated.evaluation
    single = {k: _select(evaluation, k) for k in (0, 1)}
    chosen = bundle_cases("DSA", [d.name for d in ev.cases])
    figures = {
        "bundles_DSA": bundle_figure(
            ev.cases,
            ev.reps,
            ev.reached,
            single[0],
            single[1],
            chosen,
            out / "bundles_DSA.png",
            f"DSA maneuvers before and after tuning, {config.name}",
        ),
    }
    tracks = dict(zip(LABELS, ev.tracks(candidates), strict=True))
    band = {"grid": ev.grid, **{lb: evaluation.criteria.pos_line[k] for k, lb in enumerate(LABELS)}}
    write_recording(
        out / "demo.rrd",
        case_views(ev, tracks, chosen),
        geometry.r_xy,
        band=band,
        recording_id=new_recording_id("odobench-demo"),
        properties={
            "sensors": config.name,
            "dataset": "DSA (validation noise)",
            "cases": [ev.cases[c].name for c in chosen],
            "seed": ev.seed,
            "reps": ev.reps,
            **{
                f"sigmas_{lb}": dict(zip(TUNED, map(float, candidates[k]), strict=True))
                for k, lb in enumerate(LABELS)
            },
        },
    )
    if export_tum_dir:
        say(f"  TUM: {export_tum(export_tum_dir, ev, tracks).summary()} in {export_tum_dir}")
    return figures


def _error_bands(validated: dict, config, out: Path) -> dict:
    """Fig. 5 on both datasets (held-out noise): Table 1 against DSE-tuned."""
    figures = {}
    for on, v in validated.items():
        figures[f"error_bands_{on}"] = error_band_figure(
            v.evaluator.grid,
            _select(v.evaluation, 0),
            _select(v.evaluation, 1),
            out / f"error_bands_{on}.png",
            f"Validation on {on} (held-out noise), {config.name}: Table 1 vs DSE-tuned",
        )
    return figures


def _table5(data, feasible) -> dict:
    """Table 5 of each dataset: test cases, distance (m), duration (s), coverage, CV."""
    table5 = {}
    for name, ds in data.items():
        cov = coverage(ds.cases, feasible)
        table5[name] = {
            "test_cases": len(ds.cases),
            "distance_m": sum(d.distance for d in ds.cases),
            "duration_s": sum(d.duration for d in ds.cases),
            "coverage": cov.coverage,
            "homogeneity_cv": cov.homogeneity_cv,
        }
    return table5


def _select(evaluation: Evaluation, k: int) -> Evaluation:
    """One configuration of an Evaluation, as a one-configuration Evaluation."""
    crit = evaluation.criteria
    one = Criteria(**{f: getattr(crit, f)[k : k + 1] for f in crit.__dataclass_fields__})
    return replace(
        evaluation,
        criteria=one,
        pos_err=evaluation.pos_err[k : k + 1],
        yaw_err_deg=evaluation.yaw_err_deg[k : k + 1],
        poses=evaluation.poses[k : k + 1],
    )
