"""The error budget rendered: bars per source (alone, and left out of the whole world) and
errorbudget.md. Renders a summary (``optimize.studies.errorbudget.summarize``); computes
nothing."""

from pathlib import Path

import numpy as np

SHOWN = (
    ("end_pos_mean_m", "mean end position error (cm)", 100.0),
    ("end_yaw_mean_deg", "mean end orientation error (°)", 1.0),
    ("e_rp", "e_r,p (%)", 100.0),
)


def _sources(summary: dict) -> list[str]:
    return [row["source"] for label, row in summary.items() if label.startswith("only:")]


def budget_figure(summary: dict, path: Path, title: str) -> Path:
    """Per source, the median and interval over seeds of each SHOWN metric with that source
    alone (over the paper's world) and without it (the whole world but it); the whole world's
    and the paper's as lines. Top row: each entry retuned (a log axis: a tuning that loses its
    track scores the 100 m penalty); bottom row: each validated with the whole world's σ's of
    its seed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sources = _sources(summary)
    y = np.arange(len(sources))
    fig, axes = plt.subplots(
        2, len(SHOWN), figsize=(5.2 * len(SHOWN), 0.9 * len(sources) + 3.5), squeeze=False
    )
    for r, (view, how) in enumerate(((None, "retuned"), ("fixed", "the whole world's σ's"))):
        for ax, (metric, name, scale) in zip(axes[r], SHOWN, strict=True):
            everything = [
                (summary[label] if view is None else summary[label][view])["metrics"][metric]
                for label in summary
            ]
            floor = 0.5 * min(v["lo"] for v in everything) * scale
            if view is None:
                ax.set_xscale("log")

            def of(label: str, view=view, metric=metric) -> dict:
                row = summary[label] if view is None else summary[label][view]
                return row["metrics"][metric]

            for k, (prefix, colour, what) in enumerate(
                (("only", "tab:orange", "alone"), ("without", "tab:blue", "all but it"))
            ):
                rows = [of(f"{prefix}:{s}") for s in sources]
                med = np.array([v["median"] for v in rows]) * scale
                lo = np.array([v["lo"] for v in rows]) * scale
                hi = np.array([v["hi"] for v in rows]) * scale
                # on a log axis (a lost tuning scores the 100 m penalty) bars start at a floor
                left = floor if view is None else 0.0
                ax.barh(y + (k - 0.5) * 0.38, med - left, left=left, height=0.36,
                        color=colour, label=what, xerr=[med - lo, hi - med], capsize=2)  # fmt: skip
            for label, style, what in (("all", "-", "whole world"), ("paper", ":", "paper's")):
                ax.axvline(of(label)["median"] * scale, color="k", linestyle=style,
                           linewidth=1, label=what)  # fmt: skip
            ax.set_yticks(y, sources)
            ax.invert_yaxis()
            ax.set_xlabel(f"{name}, {how}")
            ax.grid(axis="x", alpha=0.3)
        axes[r, 0].legend(loc="lower right", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _cell(interval: dict, scale: float, digits: int = 2) -> str:
    m, lo, hi = (interval[k] * scale for k in ("median", "lo", "hi"))
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def write_budget_markdown(out: Path, report: dict, figure: Path) -> Path:
    """errorbudget.md: what was run, the figure, one table row per entry retuned and one with
    the whole world's σ's, and the sources ranked."""
    summary = report["entries"]
    seeds = summary["all"]["seeds"]
    budget = report["budget"]
    lines = [
        f"# Error budget: {report['sensors']} in the {report['world']['name']} world",
        "",
        f"What limits the odometry of this vehicle: each error source of the world alone "
        f"(over the paper's sensor models) and left out of the whole world. Every entry is "
        f"tuned on DSE ({budget['optimizer']}, {budget['particles']} particles × "
        f"{budget['iterations']} iterations × {budget['reps']} repetitions) and validated on "
        f"DSA's held-out noise ({budget['reps']} repetitions of its 35 maneuvers); medians "
        f"over {len(seeds)} seeds {seeds} with 90 % bootstrap intervals; the entries of a seed "
        "share their noise. A tuning's path moves with its seed as much as with a source, so "
        "each entry is also validated with the σ's the whole world's tuning of the same seed "
        "found: there the σ's and the noise are the same and only the source differs. Sizes "
        "and sources of the world: docs/world.md.",
        "",
        f"Command: `{report['command']}`",
        "",
        f"![error budget]({figure.name})",
        "",
    ]
    order = ["all", "paper"] + [f"{p}:{s}" for s in _sources(summary) for p in ("only", "without")]
    for view, heading in ((None, "Each entry retuned"), ("fixed", "With the whole world's σ's")):
        lines += [
            f"## {heading}",
            "",
            "| entry | end position mean (cm) | median (cm) | p95 (cm) | end orientation mean "
            "(°) | median (°) | p95 (°) | e_r,p (%) | e_r,θ (°/m) | end position × the "
            "reference |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for label in order:
            row = summary[label] if view is None else summary[label][view]
            m = row["metrics"]
            ratio = row.get("ratios", {}).get("end_pos_mean_m")
            to = summary[label].get("paired_to")
            paired = f"{_cell(ratio['ratio'], 1.0)} of {to}" if ratio is not None else "–"
            lines.append(
                f"| {label} | {_cell(m['end_pos_mean_m'], 100, 1)} | "
                f"{_cell(m['end_pos_median_m'], 100, 1)} | {_cell(m['end_pos_p95_m'], 100, 1)} "
                f"| {_cell(m['end_yaw_mean_deg'], 1)} | {_cell(m['end_yaw_median_deg'], 1)} | "
                f"{_cell(m['end_yaw_p95_deg'], 1)} | {_cell(m['e_rp'], 100)} | "
                f"{_cell(m['e_rtheta_deg_per_m'], 1, 3)} | {paired} |"
            )
        lines.append("")

    def alone(s: str, metric: str) -> float:
        return summary[f"only:{s}"]["fixed"]["metrics"][metric]["median"]

    ranked = sorted(_sources(summary), key=lambda s: -alone(s, "end_pos_mean_m"))
    if not ranked:  # the two ends alone (--sources none): nothing to rank
        path = out / "errorbudget.md"
        path.write_text("\n".join(lines), encoding="utf-8")
        return path
    paper = summary["paper"]["fixed"]["metrics"]
    lines += [
        "## What limits it",
        "",
        "With the whole world's σ's, each source alone over the paper's sensor models, by the "
        "mean end position error (median over seeds; the paper's class noise alone "
        f"{paper['end_pos_mean_m']['median'] * 100:.1f} cm, "
        f"{paper['end_yaw_mean_deg']['median']:.2f}°; the whole world "
        f"{summary['all']['metrics']['end_pos_mean_m']['median'] * 100:.1f} cm, "
        f"{summary['all']['metrics']['end_yaw_mean_deg']['median']:.2f}°):",
        "",
    ]
    lines += [
        f"- {s}: {alone(s, 'end_pos_mean_m') * 100:.1f} cm, {alone(s, 'end_yaw_mean_deg'):.2f}°"
        for s in ranked
    ]
    path = out / "errorbudget.md"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
