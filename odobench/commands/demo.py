#!/usr/bin/env python3
"""The end-to-end demo on the embedded default (the paper's real test vehicle, real-um7):
simulate DSA and DSE (cached), tune the UKF on DSE, validate Table 1 and the tuned σ's on DSA
and DSE with held-out noise, and write a report with figures, result.json and demo.rrd.

    python scripts/demo.py [--out runs/demo] [--quick] [--export-tum DIR]

--quick uses a tiny PSO budget (a smoke test of the whole pipeline, under 2 minutes).
"""

import argparse
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from odobench.commands.common import ArgumentParser, bundle_cases, output_dir
from odobench.estimator.noise import TABLE1
from odobench.optimize.report.markdown import write_demo_report
from odobench.optimize.report.plots import bundle_figure, convergence_figure, error_band_figure
from odobench.optimize.report.recording import write_recording
from odobench.optimize.report.views import case_rows, case_views, export_tum
from odobench.optimize.tuning.evaluation import Evaluator
from odobench.optimize.tuning.tune import TuneSettings, tune, write_json_atomic
from odobench.sim.coverage import coverage
from odobench.sim.datasets import load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.dsa import dsa_maneuvers
from odobench.sim.feasible import feasible_set_for
from odobench.sim.figures import dsa_gallery_figure, dse_path_figure, state_coverage_figure
from odobench.sim.sensors.config import SensorConfig

DEFAULT_SENSORS = "real-um7"
FULL = TuneSettings(particles=16, iterations=20, reps=8, seed=0)
QUICK = TuneSettings(particles=6, iterations=3, reps=2, seed=0)


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", type=Path, default=Path("runs/demo"), help="run directory")
    p.add_argument("--quick", action="store_true", help="tiny budget: a fast smoke test")
    p.add_argument("--sensors", default=DEFAULT_SENSORS, metavar="CFG", help="sensor config")
    p.add_argument("--export-tum", type=Path, metavar="DIR", help="TUM trajectories of DSA")
    p.add_argument("--cache", type=Path, help="Drive cache ($ODOBENCH_CACHE or .cache/drives)")
    args = p.parse_args(argv)
    start = time.perf_counter()
    out = output_dir(args.out)
    if args.export_tum:
        output_dir(args.export_tum, "--export-tum")
    config = SensorConfig.parse(args.sensors)
    settings = QUICK if args.quick else FULL
    geometry = default_vehicle().geometry
    feasible = feasible_set_for(geometry.r_xy)

    print("1/4 datasets")
    data = {name: load_dataset(name, cache=args.cache, progress=True) for name in ("DSA", "DSE")}
    print("2/4 tuning on DSE")
    outcome = tune(
        data["DSE"].cases, config, settings, r_xy=geometry.r_xy, dataset="DSE", progress=True
    )
    result = outcome.result
    tuned = np.array(list(result["sigmas"].values()))
    print("3/4 validating on held-out noise")
    candidates = np.stack([TABLE1.tuned(), tuned])
    validation, per_case, evaluators, evaluations = {}, {}, {}, {}
    for on in ("DSA", "DSE"):
        ev = Evaluator(
            data[on].cases,
            config,
            reps=settings.reps,
            seed=settings.seed,
            purpose="validate",
            r_xy=geometry.r_xy,
        )
        scored = ev.evaluate_sigmas(candidates)
        evaluators[on], evaluations[on] = ev, scored
        validation[on] = {"table1": scored.criteria.row(0), "tuned": scored.criteria.row(1)}
        per_case[on] = {
            label: [asdict(r) for r in case_rows(ev, scored, k)]
            for k, label in enumerate(("table1", "tuned"))
        }

    print("4/4 figures, report, recording")
    out.mkdir(parents=True, exist_ok=True)
    figures = {
        "state_coverage": state_coverage_figure(
            data["DSA"].cases, data["DSE"].cases, feasible, out / "state_coverage.png"
        ),
        "dse_path": dse_path_figure(
            data["DSE"].sources[0], data["DSE"].cases, out / "dse_path.png"
        ),
        "dsa_gallery": dsa_gallery_figure(
            dsa_maneuvers(geometry), data["DSA"].cases, out / "dsa_gallery.png"
        ),
        "convergence": convergence_figure(
            result["cost_history"],
            result["criterion_before"]["e_rp"],
            out / "convergence.png",
            f"PSO on DSE, {config.name}",
        ),
    }
    dsa_ev = evaluators["DSA"]
    single = {k: _select(evaluations["DSA"], k) for k in (0, 1)}
    figures["error_bands_DSA"] = error_band_figure(
        dsa_ev.grid,
        single[0],
        single[1],
        out / "error_bands_DSA.png",
        f"Validation on DSA (held-out noise), {config.name}: Table 1 vs DSE-tuned",
    )
    chosen = bundle_cases("DSA", [d.name for d in dsa_ev.cases])
    figures["bundles_DSA"] = bundle_figure(
        dsa_ev,
        single[0],
        single[1],
        chosen,
        out / "bundles_DSA.png",
        f"DSA maneuvers before and after tuning, {config.name}",
    )
    tracks = dict(zip(("table1", "tuned"), dsa_ev.tracks(candidates), strict=True))
    band = {
        "grid": dsa_ev.grid,
        "table1": evaluations["DSA"].criteria.pos_line[0],
        "tuned": evaluations["DSA"].criteria.pos_line[1],
    }
    write_recording(
        out / "demo.rrd",
        case_views(dsa_ev, tracks, chosen),
        geometry.r_xy,
        band=band,
        recording_id="odobench-demo",
    )
    if args.export_tum:
        export_tum(args.export_tum, dsa_ev, tracks)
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
    summary = {
        **result,
        "validation": validation,
        "cases": per_case,
        "table5": table5,
        "quick": args.quick,
        "demo_wall_s": round(time.perf_counter() - start, 1),
    }
    write_json_atomic(out / "result.json", summary)
    report = write_demo_report(out, summary, figures)
    print(f"done in {summary['demo_wall_s']:.0f} s: {report}")
    for on in ("DSA", "DSE"):
        b, a = validation[on]["table1"], validation[on]["tuned"]
        print(
            f"  validated on {on}: e_r,p {b['e_rp']:.4g} -> {a['e_rp']:.4g} m/m, end errors "
            f"{a['end_pos_mean_m'] * 100:.1f} cm, {a['end_yaw_mean_deg']:.2f}° (mean)"
        )
    return 0


def _select(evaluation, k: int):
    """One configuration of an Evaluation, as a one-configuration Evaluation."""
    from dataclasses import replace

    from odobench.optimize.tuning.metrics import Criteria

    crit = evaluation.criteria
    one = Criteria(**{f: getattr(crit, f)[k : k + 1] for f in crit.__dataclass_fields__})
    return replace(
        evaluation,
        criteria=one,
        pos_err=evaluation.pos_err[k : k + 1],
        yaw_err_deg=evaluation.yaw_err_deg[k : k + 1],
        poses=evaluation.poses[k : k + 1],
    )
