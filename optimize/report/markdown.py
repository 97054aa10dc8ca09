"""The demo's Markdown report: Table 5, criteria before and after tuning next to the paper's
numbers, and the figures."""

from pathlib import Path

from odobench.optimize.tuning.metrics import EXPECTED, PENALTY_DEG, PENALTY_M
from odobench.sim.datasets import PAPER_TABLE5
from odobench.sim.files import write_text_atomic


def format_interval(v: dict) -> str:
    """'median [lo, hi]' of an interval's JSON."""
    return f"{v['median']:.3g} [{v['lo']:.3g}, {v['hi']:.3g}]"


PAPER_REAL_END = (0.11, 0.4)  # m, °: mean end errors of the paper's tuned real vehicle (UM7)


def _fmt(x: float) -> str:
    return f"{x:.4g}"


def case_table(cases: dict) -> list[str]:
    """Markdown lines: one row per test case, worst first (by the tuned filter's mean end
    position error). cases: label ('table1', 'tuned') -> rows as ``optimize.studies.views.CaseRow``
    dicts, in the same case order."""
    pairs = sorted(
        zip(cases["tuned"], cases["table1"], strict=True),
        key=lambda pair: -pair[0]["end_pos_mean_m"],
    )
    lines = [
        "| test case | DSE-tuned: end position mean / max (m) | end orientation mean / max (°) "
        "| lost | Table 1: end position mean / max (m) | end orientation mean / max (°) "
        "| lost |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for tuned, table1 in pairs:
        cells = [
            f"{_fmt(r['end_pos_mean_m'])} / {_fmt(r['end_pos_max_m'])} | "
            f"{_fmt(r['end_yaw_mean_deg'])} / {_fmt(r['end_yaw_max_deg'])} | "
            f"{r['lost']} of {r['reps']}"
            for r in (tuned, table1)
        ]
        lines.append(f"| {tuned['case']} | {cells[0]} | {cells[1]} |")
    return lines


def _interval(e: dict, scale: float = 1.0, digits: int = 3) -> str:
    """'value [lo, hi]' of an Estimate's JSON, times scale."""
    v, lo, hi = (scale * e[k] for k in ("value", "lo", "hi"))
    return f"{v:.{digits}g} [{lo:.{digits}g}, {hi:.{digits}g}]"


def end_error_table(validation: dict) -> list[str]:
    """Markdown lines: mean, median and p95 of the end errors on each dataset, with their 90 %
    intervals over repetitions."""
    lines = [
        "| validated on | σ's | end position (cm): mean | median | p95 "
        "| end orientation (°): mean | median | p95 |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for on, v in validation["datasets"].items():
        for label, e in v["end_errors"].items():
            pos = " | ".join(_interval(e["pos_m"][s], 100) for s in ("mean", "median", "p95"))
            yaw = " | ".join(_interval(e["yaw_deg"][s]) for s in ("mean", "median", "p95"))
            lines.append(f"| {on} | {LABEL[label]} | {pos} | {yaw} |")
    return lines


LABEL = {"table1": "Table 1", "tuned": "DSE-tuned"}


def write_demo_report(out: Path, summary: dict, figures: dict) -> Path:
    t5 = summary["table5"]
    tuning, validation = summary["tuning"], summary["validation"]
    datasets = validation["datasets"]
    lines = [
        f"# odobench demo: {summary['sensors']}",
        "",
        f"World: **{summary['world']['name']}** (content hash {summary['world']['hash']}; "
        "what the filter does not know about the vehicle: docs/world.md).",
        "",
        f"Tuned on DSE with PSO ({tuning['particles']} particles × {tuning['iterations']} "
        f"iterations × {tuning['reps']} noise repetitions of the tuning noise, seed "
        f"{tuning['seed']}) in {tuning['wall_s']:.0f} s and "
        f"{tuning['filter_steps'] / 1e6:.0f} M filter-steps (criterion on the tuning noise: "
        f"e_r,p {_fmt(tuning['criterion_before']['e_rp'])} with Table 1 -> "
        f"{_fmt(tuning['criterion_after']['e_rp'])} tuned); every table below is on held-out "
        f"validation noise ({validation['reps']} repetitions per test case). The whole demo "
        f"took {summary['demo_wall_s']:.0f} s"
        + (" (--quick: a smoke-test budget, not a tuning)." if summary["quick"] else "."),
        "",
        "## The datasets (Table 5)",
        "",
        "| | test cases | distance | duration | coverage | CV per cell | paper |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, row in t5.items():
        d, s = PAPER_TABLE5[name]
        lines.append(
            f"| {name} | {row['test_cases']} | {row['distance_m']:.0f} m | "
            f"{row['duration_s']:.0f} s | {row['coverage']:.2f} | "
            f"{row['homogeneity_cv']:.2f} | {d:.0f} m, {s:.0f} s |"
        )
    lines += [
        "",
        f"![state coverage]({figures['state_coverage'].name})",
        f"![DSE path]({figures['dse_path'].name})",
        f"![DSA gallery]({figures['dsa_gallery'].name})",
        "",
        "## Before and after tuning (held-out noise)",
        "",
        "| validated on | σ's | e_r,p (m/m) | e_r,θ (°/m) | end position mean / p95 (m) | "
        f"end orientation mean / p95 (°) | diverged | lost | NIS (χ²: {EXPECTED['nis_mean']:g}) "
        f"| NEES of v, ω, β (χ²: {EXPECTED['nees_mean']:g}) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for on, v in datasets.items():
        for label, r in v["criteria"].items():
            lines.append(
                f"| {on} | {'Table 1' if label == 'table1' else 'DSE-tuned'} | "
                f"{_fmt(r['e_rp'])} | {_fmt(r['e_rtheta_deg_per_m'])} | "
                f"{_fmt(r['end_pos_mean_m'])} / {_fmt(r['end_pos_p95_m'])} | "
                f"{_fmt(r['end_yaw_mean_deg'])} / {_fmt(r['end_yaw_p95_deg'])} | "
                f"{100 * r['diverged_share']:.0f} % | {100 * r['lost_share']:.0f} % | "
                f"{_fmt(r['nis_mean'])} | {_fmt(r['nees_mean'])} |"
            )
    a = datasets["DSA"]["end_errors"]["tuned"]
    lines += [
        "",
        f"End errors over all test case × repetition series, with 90 % bootstrap intervals "
        f"over the {validation['reps']} repetitions (a repetition resampled with all its "
        "cases):",
        "",
        *end_error_table(validation),
        "",
        "Lost: the filter stayed finite but left its track (`estimator.ukf`); like a diverged "
        f"one it scores {PENALTY_M:g} m / {PENALTY_DEG:g}° from that step on. NIS and NEES are "
        "means per step; a consistent filter meets the χ² expectation, far above it is "
        "overconfident (its covariance too small), far below too cautious.",
        "",
        f"The paper's tuned real vehicle ended its DSA maneuvers {PAPER_REAL_END[0] * 100:.0f} cm "
        f"and {PAPER_REAL_END[1]}° off on average (Fig. 22); here, in simulation, the DSE-tuned "
        f"filter ends them {_interval(a['pos_m']['mean'], 100)} cm and "
        f"{_interval(a['yaw_deg']['mean'])}° off (mean, interval over repetitions; one tuning "
        "seed — `odobench compare --seeds` gives the spread over seeds).",
        "",
        "Tuned σ's: " + ", ".join(f"{k} = {v:.3g}" for k, v in summary["sigmas"].items()),
        "",
        f"![convergence]({figures['convergence'].name})",
        f"![error bands on DSA]({figures['error_bands_DSA'].name})",
        f"![error bands on DSE]({figures['error_bands_DSE'].name})",
        f"![trajectory bundles]({figures['bundles_DSA'].name})",
        "",
    ]
    for on, cases in ((on, v["cases"]) for on, v in datasets.items()):
        lines += [
            f"## Per test case on {on}, worst first",
            "",
            f"End errors over {cases['tuned'][0]['reps']} repetitions of held-out noise; a "
            f"lost or diverged filter counts at the penalties ({PENALTY_M:g} m, "
            f"{PENALTY_DEG:g}°).",
            "",
            *case_table(cases),
            "",
        ]
    lines += [
        "Open `demo.rrd` with `rerun demo.rrd` to see the vehicle, the Monte-Carlo "
        "bundles and the signals; `result.json` holds every number above.",
        "",
    ]
    path = out / "report.md"
    write_text_atomic(path, "\n".join(lines))
    return path
