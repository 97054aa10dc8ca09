"""factors.md: per world, how much each sensor's class matters (``studies.factors``)."""

from pathlib import Path

from odobench.optimize.report.markdown import format_interval
from odobench.optimize.tuning.factor_ratios import FACTORS, dominant
from odobench.sim.files import write_text_atomic


def factors_markdown(report: dict) -> str:
    """report: factors.json's content."""
    tuned_on, metric = report["tuned_on"], report["metric"]
    lines = [
        f"# Which sensor matters, per world ({metric}, "
        f"{'untuned (Table 1)' if tuned_on == 'none' else tuned_on + '-tuned'}, "
        f"validated on {report['validated_on']})",
        "",
        "Ratio of the metric with a sensor's coarse class to that with its fine class, over the "
        "other sensors' classes and the seeds: median [90 % bootstrap interval] (n pairs). A "
        "sensor matters where the interval lies above 1; it dominates where its interval lies "
        "above every other sensor's.",
        "",
        "| world | seeds | " + " | ".join(FACTORS) + " | matter | dominant |",
        "| --- | --- | " + " | ".join("---" for _ in FACTORS) + " | --- | --- |",
    ]
    for w, entry in report["worlds"].items():
        r = entry["factors"]
        cells = [
            f"{f[0].upper()}{r[f]['coarse']}/{f[0].upper()}{r[f]['fine']} "
            f"{format_interval(r[f]['ratio'])} ({len(r[f]['ratios'])})"
            for f in FACTORS
        ]
        which = ", ".join(entry["matter"]) or "none"
        top = dominant(r) or "none separable"
        seeds = sorted(report["seeds"][w])
        lines.append(f"| {w} | {seeds} | " + " | ".join(cells) + f" | {which} | {top} |")
    return "\n".join(lines) + "\n"


def write_factors_report(out: Path, report: dict) -> Path:
    return write_text_atomic(Path(out) / "factors.md", factors_markdown(report))
