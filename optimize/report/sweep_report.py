"""The sweep's figures (the paper's Fig. 18/19) and findings computed from its table
(``sweep_rows.SweepRow``s)."""

from pathlib import Path

import numpy as np

from odobench.optimize.tuning.metrics import EXPECTED
from odobench.optimize.tuning.sweep_rows import FACTORS, SweepRow
from odobench.optimize.tuning.tunings import Tuning
from odobench.sim.datasets import Dataset
from odobench.sim.figures import pyplot
from odobench.sim.files import save_figure, write_text_atomic

TUNING_COLOURS = {Tuning.NONE: "tab:grey", Tuning.DSE: "tab:green", Tuning.DSA: "tab:pink"}
TUNING_OFFSETS = {Tuning.NONE: -0.2, Tuning.DSE: 0.0, Tuning.DSA: 0.2}  # x offsets in a group
WHEEL_MARKERS = {1: "v", 2: "s", 3: "D", 4: "^", 5: "o"}


def tuning_label(tuned_on: Tuning | str) -> str:
    """ "untuned", "DSE-tuned", "DSA-tuned" for a row's tuned_on."""
    return "untuned" if tuned_on == Tuning.NONE else f"{tuned_on}-tuned"


GYRO_GROUPS_PER_ROW = 4  # a figure row holds this many gyro classes, so that it stays legible


def sweep_figures(rows: list[SweepRow], out: Path) -> list[Path]:
    """One figure per validation dataset (the paper's Fig. 18/19): e_r,p and e_r,θ on log
    axes, x = steering class grouped by gyro class (``GYRO_GROUPS_PER_ROW`` groups a row, a
    metric's rows on one y scale), marker by wheel class, colour by tuning."""
    plt = pyplot()
    paths = []
    steer = sorted({r.steer for r in rows})
    gyro = sorted({r.gyro for r in rows})
    per_row = min(GYRO_GROUPS_PER_ROW, len(gyro))
    chunks = [gyro[i : i + per_row] for i in range(0, len(gyro), per_row)]
    width = len(steer) + 1  # x positions of a gyro group, with its gap
    metrics = (
        ("e_rp", "e_r,p (m/m)"),
        ("e_rtheta_deg_per_m", "e_r,θ (°/m)"),
    )
    for on in sorted({r.validated_on for r in rows}):
        sel = [r for r in rows if r.validated_on == on]
        n_panels = len(metrics) * len(chunks)
        fig, axes = plt.subplots(
            n_panels, 1, figsize=(max(8, 0.55 * per_row * width), 2.9 * n_panels), squeeze=False
        )
        axes = axes[:, 0]
        for m, (key, label) in enumerate(metrics):
            values = [r.value(key) for r in sel if r.value(key) > 0]
            for c, chunk in enumerate(chunks):
                ax = axes[m * len(chunks) + c]
                for r in sel:
                    if r.gyro not in chunk:
                        continue
                    gi, si = chunk.index(r.gyro), steer.index(r.steer)
                    offset = TUNING_OFFSETS[r.tuned_on]
                    ax.scatter(
                        gi * width + si + offset,
                        r.value(key),
                        marker=WHEEL_MARKERS[r.wheel],
                        s=28,
                        color=TUNING_COLOURS[r.tuned_on],
                        alpha=0.85,
                    )
                ax.set_yscale("log")
                if values:  # one y scale for the metric's rows
                    ax.set_ylim(min(values) / 1.3, max(values) * 1.3)
                ax.set_xlim(-0.6, per_row * width - 1.4)
                ax.set_ylabel(label)
                ax.grid(alpha=0.3, which="both", axis="y")
                ticks = [gi * width + si for gi in range(len(chunk)) for si in range(len(steer))]
                ax.set_xticks(ticks, [f"S{s}" for _ in chunk for s in steer], fontsize=8)
                for gi, g in enumerate(chunk):
                    ax.text(
                        gi * width + (len(steer) - 1) / 2,
                        1.02,
                        f"gyro class {g}",
                        transform=ax.get_xaxis_transform(),
                        ha="center",
                        fontsize=9,
                    )
        handles = [
            plt.Line2D([], [], ls="", marker="o", color=c, label=tuning_label(t))
            for t, c in TUNING_COLOURS.items()
        ]
        handles += [
            plt.Line2D([], [], ls="", marker=m, color="k", label=f"wheel class {w}")
            for w, m in WHEEL_MARKERS.items()
            if w in {r.wheel for r in rows}
        ]
        fig.legend(handles=handles, fontsize=8, ncol=len(handles), loc="lower center")
        fig.suptitle(
            f"Validation on {on} (Fig. {18 if on == Dataset.DSA else 19}): steering class along x, "
            "grouped by gyro class",
            y=0.995,
        )
        fig.tight_layout(rect=(0, 0.03, 1, 0.985))
        path = out / f"sweep_{on}.png"
        save_figure(fig, path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def variance_shares(
    rows: list[SweepRow], tuned_on: Tuning, on: Dataset, key: str
) -> dict[str, float]:
    """Share of the variance of log10 ``key`` over the cells that each sensor's class explains
    (its main effect: the variance of the class means over the total variance); NaN for a
    sensor with one class in the table."""
    sel = [r for r in rows if r.tuned_on == tuned_on and r.validated_on == on]
    y = np.log10([max(r.value(key), 1e-12) for r in sel]) if sel else np.zeros(0)  # 0 allowed
    total = y.var() if y.size > 1 else 0.0
    shares = {}
    for f in FACTORS:
        levels = np.array([r.factor(f) for r in sel])
        if len(set(levels.tolist())) < 2:
            shares[f] = float("nan")
            continue
        means = {lv: y[levels == lv].mean() for lv in set(levels.tolist())}
        between = np.mean([(means[lv] - y.mean()) ** 2 for lv in levels])
        shares[f] = float(between / total) if total > 0 else 0.0
    return shares


def shares_by_tuning(rows: list[SweepRow], key: str = "e_rp") -> dict:
    """``variance_shares`` per tuning and validation set ("DSE->DSA": {sensor: share}); a
    sensor with one class in the table explains 0."""
    out = {}
    for tuned in sorted({r.tuned_on for r in rows}):
        for on in sorted({r.validated_on for r in rows}):
            shares = variance_shares(rows, tuned, on, key)
            out[f"{tuned}->{on}"] = {f: 0.0 if np.isnan(v) else v for f, v in shares.items()}
    return out


def findings(rows: list[SweepRow]) -> list[str]:
    """Plain statements computed from the table."""
    lines = []
    for label, s in shares_by_tuning(rows).items():
        tuned, on = label.split("->")
        how = tuning_label(tuned)
        parts = ", ".join(f"{f} {100 * v:.0f} %" for f, v in s.items())
        lines.append(f"Variance of log e_r,p explained ({how}, validated on {on}): {parts}.")
    by_key = {r.key: r for r in rows}
    for tuned in sorted({r.tuned_on for r in rows} - {Tuning.NONE}):
        for on in sorted({r.validated_on for r in rows}):
            sel = [r for r in rows if r.tuned_on == tuned and r.validated_on == on]
            by_wheel: dict[int, list[float]] = {}
            gains: dict[int, list[float]] = {}
            for r in sel:
                by_wheel.setdefault(r.wheel, []).append(r.e_rp)
                base = by_key.get((r.wheel, r.steer, r.gyro, Tuning.NONE, on))
                if base is not None:
                    gains.setdefault(r.gyro, []).append(base.e_rp / r.e_rp)
            if len(by_wheel) > 1:
                med = {w: float(np.median(v)) for w, v in by_wheel.items()}
                lo, hi = min(med, key=med.get), max(med, key=med.get)
                lines.append(
                    f"After {tuned} tuning, validated on {on}: the median e_r,p with wheel class "
                    f"{hi} is {med[hi] / med[lo]:.2f}× that with wheel class {lo}."
                )
            if gains:
                text = ", ".join(f"G{g} {np.median(v):.1f}×" for g, v in sorted(gains.items()))
                classes = sorted(gains)
                pays = [
                    g for g in classes if all(np.median(gains[h]) > 1.5 for h in classes if h >= g)
                ]
                verdict = (
                    f"from gyro class {pays[0]} on" if pays else "for no gyro class throughout"
                )
                lines.append(
                    f"{tuned} tuning, validated on {on}: median improvement over Table 1 by gyro "
                    f"class: {text}; it pays (> 1.5×) {verdict}."
                )
    return lines + consistency(rows)


def consistency_medians(rows: list[SweepRow]) -> list[dict]:
    """Per tuning (untuned, DSE, DSA) and validation dataset (DSA, DSE) that has rows: the
    median over its cells of the mean NIS per step (χ² expectation 9) and of the mean NEES of
    (v, ω, β) (expectation 3), cells without a value (NaN) left out, and how many rows."""
    out = []
    for tuned in Tuning:
        for on in (Dataset.DSA, Dataset.DSE):
            sel = [r for r in rows if r.tuned_on == tuned and r.validated_on == on]
            if sel:
                out.append(
                    {
                        "tuned_on": tuned,
                        "validated_on": on,
                        "nis_median": float(np.nanmedian([r.nis_mean for r in sel])),
                        "nees_median": float(np.nanmedian([r.nees_mean for r in sel])),
                        "rows": len(sel),
                    }
                )
    return out


def consistency(rows: list[SweepRow]) -> list[str]:
    """Per tuning and validation dataset: the cells with lost filters, and the median NIS and
    NEES over the cells (``consistency_medians``) next to their χ² expectations."""
    medians = {(m["tuned_on"], m["validated_on"]): m for m in consistency_medians(rows)}
    lines = []
    for tuned in sorted({r.tuned_on for r in rows}):
        how = tuning_label(tuned)
        for on in sorted({r.validated_on for r in rows}):
            sel = [r for r in rows if r.tuned_on == tuned and r.validated_on == on]
            lost = [r for r in sel if r.lost_share > 0]
            worst = max(sel, key=lambda r: r.lost_share)
            where = (
                f"{len(lost)} of {len(sel)} cells lose filters (most: W{worst.wheel}-"
                f"S{worst.steer}-G{worst.gyro}, {100 * worst.lost_share:.1f} %)"
                if lost
                else f"no cell of {len(sel)} loses a filter"
            )
            m = medians[(tuned, on)]
            text = ", ".join(
                f"median {name} {m[median]:.3g} (χ² {EXPECTED[key]:g})"
                for key, median, name in (
                    ("nis_mean", "nis_median", "NIS"),
                    ("nees_mean", "nees_median", "NEES of v, ω, β"),
                )
            )
            lines.append(f"{how[0].upper()}{how[1:]}, validated on {on}: {where}; {text}.")
    return lines


def write_report(rows: list[SweepRow], out: Path, spec_text: str) -> Path:
    figures = sweep_figures(rows, out)
    lines = ["# Sensitivity sweep", "", spec_text, "", "## Findings", ""]
    lines += [f"- {f}" for f in findings(rows)]
    lines += ["", "## Figures", ""] + [f"![{p.stem}]({p.name})" for p in figures]
    lines += ["", f"The table: [results.csv](results.csv) ({len(rows)} rows).", ""]
    path = out / "report.md"
    write_text_atomic(path, "\n".join(lines))
    return path
