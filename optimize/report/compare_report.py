"""The reports of ``odobench compare`` (DIR/compare.md: per sensor configuration the figure,
the validated criteria over seeds, the paired DSE/DSA ratios, the tuning cost and the paper's
claims with verdicts, ``claims``) and ``odobench budget`` (DIR/budget.md: each budget's cost
and validated e_r,p against the default's)."""

from pathlib import Path

from odobench.optimize.report.claims import claims, claims_table, interval_text
from odobench.optimize.tuning.results import CANDIDATES
from odobench.sim.datasets import TUNED_ON, VALIDATED_ON
from odobench.sim.files import write_text_atomic
from odobench.sim.sensors.config import SensorConfig

ROWS = (  # metric, label, scale, format
    ("e_rp", "e_r,p (m/m)", 1.0, ".3g"),
    ("e_rtheta_deg_per_m", "e_r,θ (°/m)", 1.0, ".3g"),
    ("end_pos_mean_m", "end position mean (cm)", 100.0, ".3g"),
    ("end_pos_p95_m", "end position p95 (cm)", 100.0, ".3g"),
    ("end_yaw_mean_deg", "end orientation mean (°)", 1.0, ".3g"),
    ("lost_share", "lost share", 1.0, ".3g"),
)


def compare_markdown(report: dict, samples: dict) -> str:
    """report: ``compare.json``; samples: {"DSE"|"DSA": samples in the dataset}."""
    b = report["budget"]
    seeds = report["seeds"]
    lines = [
        "# Tuned on DSE against tuned on DSA",
        "",
        f"{b['optimizer']}, {b['particles']} particles × {b['iterations']} iterations × "
        f"{b['reps']} repetitions; seeds {b['seed']} … {b['seed'] + seeds - 1} ({seeds}: each a "
        "tuning seed with its own tuning and validation noise). Cells: the median over seeds "
        "and its 90 % bootstrap interval; all three candidates of a seed are validated on the "
        "same held-out noise, so their ratios are paired.",
    ]
    for cfg, entry in report["sensors"].items():
        lines += ["", f"## {cfg}", "", f"![{cfg}](compare-{cfg}.png)", ""]
        lines += ["| validated on | metric | " + " | ".join(CANDIDATES) + " |"]
        lines += ["| --- | --- | " + " | ".join("---" for _ in CANDIDATES) + " |"]
        for on in VALIDATED_ON:
            for key, label, scale, fmt in ROWS:
                cells = [
                    interval_text(entry["validation"][on][c][key], fmt, scale) for c in CANDIDATES
                ]
                lines.append(f"| {on} | {label} | " + " | ".join(cells) + " |")
        lines += ["", "| paired | e_r,p DSE-tuned / DSA-tuned | seeds within 20 % |"]
        lines += ["| --- | --- | --- |"]
        for on in VALIDATED_ON:
            p = entry["paired"][on]
            share = p["within_20pct_share"] * 100
            lines.append(f"| on {on} | {interval_text(p['ratio'], '.3g', 1.0)} | {share:.0f} % |")
        lines += ["", "| tuning on | filter-steps (median) | wall time (median) |"]
        lines += ["| --- | --- | --- |"]
        for d in TUNED_ON:
            t = entry["tuning"][d]
            lines.append(f"| {d} | {t['filter_steps'] / 1e6:.0f} M | {t['wall_s']:.0f} s |")
        lines += ["", "### The paper's claims", ""]
        lines.append(claims_table(claims(entry, SensorConfig.parse(cfg), seeds, samples)))
    return "\n".join(lines) + "\n"


def write_compare_report(out: Path, report: dict, samples: dict) -> Path:
    return write_text_atomic(Path(out) / "compare.md", compare_markdown(report, samples))


def dataset_samples(cases: dict) -> dict:
    """{dataset: samples over its test cases} (cases: {dataset: [Drive]})."""
    return {d: int(sum(len(c.t) for c in cs)) for d, cs in cases.items()}


def budget_markdown(report: dict) -> str:
    """report: ``budget.json``."""
    b = report["budget"]
    seeds = report["seeds"]
    lines = [
        f"# Tuning budget: {report['sensors']}, tuned on DSE",
        "",
        f"Default: {b['optimizer']}, {b['particles']} particles × {b['iterations']} iterations × "
        f"{b['reps']} repetitions; {seeds} seeds from {b['seed']}. Each budget's σ's validated "
        "on the seed's held-out noise; cells: the median over seeds and its 90 % interval; the "
        "ratio to the default budget is paired per seed.",
        "",
        "![convergence](convergence.png)",
        "",
        "![budgets](budget.png)",
        "",
        "| budget | iterations × reps | filter-steps | wall | e_r,p on DSA | × default on DSA "
        "| e_r,p on DSE | × default on DSE |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, x in report["budgets"].items():
        cells = []
        for on in VALIDATED_ON:
            cells.append(interval_text(x["validation"][on]["e_rp"], ".3g", 1.0))
            cells.append(interval_text(x["paired_to_default"][on]["ratio"], ".3g", 1.0))
        lines.append(
            f"| {name} | {x['iterations']} × {x['reps']} | "
            f"{x['filter_steps']['median'] / 1e6:.0f} M | {x['wall_s']['median']:.0f} s | "
            + " | ".join(cells)
            + " |"
        )
    return "\n".join(lines) + "\n"


def write_budget_report(out: Path, report: dict) -> Path:
    return write_text_atomic(Path(out) / "budget.md", budget_markdown(report))


def clearly_better(report: dict, name: str) -> bool:
    """An optimizer is clearly better than the reference when, for every configuration, its
    σ's validated on DSA (the parking maneuvers the tuning is for) beat the reference's on the
    same noise with the whole 90 % interval of the paired ratio below 1."""
    return all(
        entry["optimizers"][name]["paired_to_reference"]["DSA"]["ratio"]["hi"] < 1.0
        for entry in report["sensors"].values()
    )


def optimizers_markdown(report: dict) -> str:
    """report: ``optimizers.json``."""
    b, ref = report["budget"], report["reference"]
    lines = [
        "# Optimizers at equal budget, tuned on DSE",
        "",
        f"{', '.join(report['optimizers'])} with {b['particles']} points × {b['iterations']} "
        f"iterations × {b['reps']} repetitions each, on the same tuning noise per seed; "
        f"{report['seeds']} seeds from {b['seed']}. Cells: the median over seeds and its 90 % "
        f"interval; ratios to {ref} paired per seed (validated on the seed's held-out noise). "
        "'Within 5 %': the filter-steps to come within 5 % of the best criterion any optimizer "
        "found on that seed (median over the seeds that did; their share).",
        "",
        "![criterion against filter-steps](optimizers.png)",
        "",
    ]
    for cfg, entry in report["sensors"].items():
        lines += [
            f"## {cfg}",
            "",
            f"| optimizer | tuning criterion | × {ref} | e_r,p on DSA | × {ref} | e_r,p on DSE "
            f"| × {ref} | within 5 % of best |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for name, o in entry["optimizers"].items():
            paired = o["paired_to_reference"]
            reach = o["steps_to_within_5pct_of_best"]
            within = (
                f"{reach['median'] / 1e6:.0f} M steps ({reach['reached_share']:.0%} of seeds)"
                if reach["median"] is not None
                else "never"
            )
            lines.append(
                f"| {name} | {interval_text(o['tuning_criterion'])} | "
                f"{interval_text(paired['tuning']['ratio'])} | "
                f"{interval_text(o['validation']['DSA']['e_rp'])} | "
                f"{interval_text(paired['DSA']['ratio'])} | "
                f"{interval_text(o['validation']['DSE']['e_rp'])} | "
                f"{interval_text(paired['DSE']['ratio'])} | {within} |"
            )
        lines.append("")
    better = [n for n in report["optimizers"] if n != ref and clearly_better(report, n)]
    lines += [
        "## Which to use",
        "",
        (
            f"{', '.join(better)} beat{'s' if len(better) == 1 else ''} {ref} on DSA in every "
            "configuration (the whole interval of the paired ratio below 1)."
            if better
            else f"No optimizer beats {ref} on DSA in every configuration with the whole "
            f"interval of its paired ratio below 1: {ref} stays the default."
        ),
        "",
    ]
    return "\n".join(lines)


def write_optimizers_report(out: Path, report: dict) -> Path:
    return write_text_atomic(Path(out) / "optimizers.md", optimizers_markdown(report))
