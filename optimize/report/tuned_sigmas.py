"""What the tuning chose: each sensor's tuned measurement σ by its class, against the sensor's
own error of one sample and Table 1's σ; the tuned filters' consistency (NIS, NEES); and how
their accuracy depends on the σ's common scale (``tuning.common_scale``).

Renders a sweep's task results (``SweepDir.load``), its rows (``SweepRow``) and the probes'
records (``studies.probes``); runs no filter.
"""

import itertools
import math
from pathlib import Path

import numpy as np

from odobench import conventions
from odobench.estimator.noise import TABLE1
from odobench.estimator.noise import TUNED as SIGMA_NAMES
from odobench.optimize.report.sweep_report import TUNING_COLOURS, tuning_label
from odobench.optimize.tuning.results import TaskResult
from odobench.optimize.tuning.sweep_rows import SweepRow, cell_name
from odobench.optimize.tuning.tunings import OPTIMIZED, Tuning
from odobench.sim.datasets import Dataset
from odobench.sim.figures import pyplot
from odobench.sim.files import save_figure
from odobench.sim.sensors.config import SensorConfig

# the measurement σ's and the sensor (class axis of a cell) each describes
SENSOR_SIGMAS = (
    ("sigma_wheel_speed", 0, "wheel speed", "m/s"),
    ("sigma_steer", 1, "steering angle", "rad"),
    ("sigma_yaw_rate", 2, "yaw rate", "rad/s"),
)
SPREAD = (10.0, 90.0)  # percentiles of a class's tuned σ over its cells


def own_sigma(name: str, cls: int, tyre_radius: float, dt: float = conventions.SAMPLE_TIME):
    """The error σ of one sample of the sensor ``name`` (a SENSOR_SIGMAS name) of class
    ``cls``: ``sample_sigma`` of its spec (m/s, rad or rad/s)."""
    axis = next(a for n, a, _, _ in SENSOR_SIGMAS if n == name)
    classes = [1, 1, 1]
    classes[axis] = cls
    config = SensorConfig.from_classes(*classes)
    if name == "sigma_wheel_speed":
        return config.wheel.sample_sigma(tyre_radius, dt)
    if name == "sigma_steer":
        return config.steering.sample_sigma()
    return config.gyro.sample_sigma(dt)


def tuned_sigmas(results: list[TaskResult], tyre_radius: float) -> list[dict]:
    """Per sensor and class: its own σ of a sample, Table 1's, and per tuning the median and
    the SPREAD percentiles of the tuned σ over the cells of that class (None where no cell
    of it is tuned so). ``results``: the grid's ``TaskResult``s."""
    out = []
    for name, axis, sensor, unit in SENSOR_SIGMAS:
        k = SIGMA_NAMES.index(name)
        for cls in sorted({r.cell[axis] for r in results}):
            row = {
                "sigma": name,
                "sensor": sensor,
                "unit": unit,
                "class": cls,
                "own": own_sigma(name, cls, tyre_radius),
                "table1": getattr(TABLE1, name),
            }
            for tuned in OPTIMIZED:
                values = [
                    float(r.sigmas[k])
                    for r in results
                    if r.tuned_on == tuned and r.cell[axis] == cls
                ]
                row[tuned] = (
                    {
                        "median": float(np.median(values)),
                        "p10": float(np.percentile(values, SPREAD[0])),
                        "p90": float(np.percentile(values, SPREAD[1])),
                        "cells": len(values),
                    }
                    if values
                    else None
                )
            out.append(row)
    return out


def matched_summary(records: list[dict], rows: list[SweepRow]) -> dict | None:
    """Per steering class, the coarsest encoder over the finest (same steering and gyro
    class) on DSA, untuned with Table 1's σ_steer and with the sensor's own, as medians over
    the pairs; the median e_r,p over all probed cells both ways; and the largest relative
    difference between a record's Table 1 e_r,p and the table's untuned row (a closure)."""
    scored = [r for r in records if None not in r["e_rp"]]  # both ways finite
    unscored, records = len(records) - len(scored), scored
    if not records:
        return None
    by = {tuple(int(c[1:]) for c in r["cell"].split("-")): r for r in records}
    table = {
        r.cell: r.e_rp for r in rows if r.tuned_on == Tuning.NONE and r.validated_on == Dataset.DSA
    }
    wheels = sorted({c[0] for c in by})
    closure = [abs(r["e_rp"][0] / table[c] - 1.0) for c, r in by.items() if c in table]
    per_steer = []
    if len(wheels) > 1:
        lo, hi = wheels[0], wheels[-1]
        for s in sorted({c[1] for c in by}):
            pairs = [
                (by[(lo, s, g)]["e_rp"], by[(hi, s, g)]["e_rp"])
                for g in sorted({c[2] for c in by})
                if (lo, s, g) in by and (hi, s, g) in by
            ]
            if pairs:
                per_steer.append(
                    {
                        "steer": s,
                        "pairs": len(pairs),
                        "table1": float(np.median([a[0] / b[0] for a, b in pairs])),
                        "matched": float(np.median([a[1] / b[1] for a, b in pairs])),
                    }
                )
    return {
        "wheels": [wheels[0], wheels[-1]],
        "per_steer": per_steer,
        "cells": len(records),
        "unscored": unscored,
        "e_rp_table1_median": float(np.median([r["e_rp"][0] for r in records])),
        "e_rp_matched_median": float(np.median([r["e_rp"][1] for r in records])),
        "failed_share_max": float(max(max(v or 0.0 for v in r["failed_share"]) for r in records)),
        "closure": float(max(closure)) if closure else None,
    }


def _values(probes: list[dict], key: str) -> np.ndarray:
    """(probes, scales) of one kept quantity, NaN where a probe had none (None in JSON)."""
    return np.array([[np.nan if v is None else v for v in p[key]] for p in probes], float)


def scale_summary(probes: list[dict], rows: list[SweepRow]) -> list[dict]:
    """Per tuning and factor k: the median and range over the probed cells of e_rp(k) /
    e_rp(1), the median NIS and NEES and the largest share lost or diverged; with the
    largest relative difference between a probe's e_rp at k = 1 and the table's (a closure:
    the same σ's on the same noise)."""
    table = {(cell_name(r.cell), r.tuned_on, r.validated_on): r for r in rows}
    out = []
    for tuned in OPTIMIZED:
        sel = [p for p in probes if p["tuned_on"] == tuned]
        if not sel:
            continue
        scales = sel[0]["scales"]
        one = scales.index(1.0)
        e = _values(sel, "e_rp")
        closure = [
            abs(p["e_rp"][one] / table[key].e_rp - 1.0)
            for p in sel
            if (key := (p["cell"], tuned, p["validated_on"])) in table
        ]
        for j, k in enumerate(scales):
            ratio = e[:, j] / e[:, one]
            out.append(
                {
                    "tuned_on": tuned,
                    "k": k,
                    "cells": len(sel),
                    "e_rp_ratio_median": float(np.median(ratio)),
                    "e_rp_ratio_min": float(ratio.min()),
                    "e_rp_ratio_max": float(ratio.max()),
                    "nis_median": float(np.median(_values(sel, "nis_mean")[:, j])),
                    "nees_median": float(np.median(_values(sel, "nees_mean")[:, j])),
                    "failed_share_max": float(_values(sel, "failed_share")[:, j].max()),
                    "closure": float(max(closure)) if closure else None,
                    "probed": [p["cell"] for p in sel],
                    "reps": sel[0]["reps"],
                }
            )
    return out


def tuned_sigmas_figure(table: list[dict], path: Path) -> Path | None:
    """One panel per sensor: the tuned σ's median and SPREAD over the cells of each class,
    per tuning, beside the sensor's own σ of a sample and Table 1's (log axis)."""
    if not table:
        return None
    plt = pyplot()
    fig, axes = plt.subplots(1, len(SENSOR_SIGMAS), figsize=(13, 4))
    for ax, (name, _, sensor, unit) in zip(axes, SENSOR_SIGMAS, strict=True):
        sel = [r for r in table if r["sigma"] == name]
        x = np.array([r["class"] for r in sel])
        ax.plot(x, [r["own"] for r in sel], "k-", lw=1.5, label="the sensor's σ of a sample")
        ax.plot(x, [r["table1"] for r in sel], "k:", lw=1.2, label="Table 1 (untuned)")
        for offset, tuned in zip((-0.08, 0.08), OPTIMIZED, strict=True):
            got = [(c, r[tuned]) for c, r in zip(x, sel, strict=True) if r[tuned]]
            if not got:
                continue
            c, v = zip(*got, strict=True)
            med = np.array([s["median"] for s in v])
            lo = med - np.array([s["p10"] for s in v])
            hi = np.array([s["p90"] for s in v]) - med
            ax.errorbar(
                np.array(c) + offset,
                med,
                yerr=[lo, hi],
                fmt="o",
                color=TUNING_COLOURS[tuned],
                capsize=3,
                label=f"{tuned}-tuned: median, {SPREAD[0]:g}–{SPREAD[1]:g} % of cells",
            )
        ax.set_yscale("log")
        ax.set_xticks(x)
        ax.set_xlabel(f"{sensor} sensor class")
        ax.set_ylabel(f"{name} ({unit})")
        ax.grid(alpha=0.3, which="both", axis="y")
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle("What the tuning chose: each sensor's measurement σ by its class", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def common_scale_figure(summary: list[dict], path: Path) -> Path | None:
    """e_rp(k) / e_rp(1) (median and range over the probed cells) and the median NIS over
    the common factor k of every σ, per tuning."""
    if not summary:
        return None
    plt = pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 3.8))
    for tuned in OPTIMIZED:
        sel = [s for s in summary if s["tuned_on"] == tuned]
        if not sel:
            continue
        k = np.array([s["k"] for s in sel])
        med = np.array([s["e_rp_ratio_median"] for s in sel])
        colour = TUNING_COLOURS[tuned]
        left.plot(k, med, "o-", color=colour, label=f"{tuned}-tuned, on {tuned}")
        left.fill_between(
            k,
            [s["e_rp_ratio_min"] for s in sel],
            [s["e_rp_ratio_max"] for s in sel],
            color=colour,
            alpha=0.2,
            label=f"{tuned}-tuned: range over the cells",
        )
        right.plot(k, [s["nis_median"] for s in sel], "o-", color=colour, label=f"{tuned}-tuned")
    right.axhline(9.0, color="k", ls=":", label="χ² expectation 9")
    for ax in (left, right):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("common factor k of every tuned σ")
        ax.grid(alpha=0.3, which="both")
    left.set_ylabel("e_r,p(k) / e_r,p(1), median over cells")
    right.set_ylabel("mean NIS per step (median over cells)")
    left.legend(fontsize=8)
    right.legend(fontsize=8)
    cells = summary[0]["probed"]
    fig.suptitle(
        f"Every tuned σ times one factor k, on the cells {cells[0]} … {cells[-1]} "
        f"({len(cells)}), their validation noise",
        fontsize=10,
    )
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def _sig(v: float) -> str:
    """Two significant digits, without an exponent from 1e-4 to 1e6 (130, not 1.3e+02)."""
    return f"{float(f'{v:.2g}'):g}"


def _ratio_range(checks: list[dict]) -> str:
    """The range of √(median NIS / 9) over ``checks`` ("a–b", or one value)."""
    r = sorted(math.sqrt(c["nis_median"] / 9.0) for c in checks)
    return f"{r[0]:.2g}" if f"{r[0]:.2g}" == f"{r[-1]:.2g}" else f"{r[0]:.2g}–{r[-1]:.2g}"


def _passes(sel: list[dict], key: str, expectation: float) -> str:
    """Between which probed factors the median ``key`` passes ``expectation``, with e_r,p
    there ("" where it does not within the probe)."""
    for a, b in itertools.pairwise(sel):
        if a[key] > expectation >= b[key]:
            return (
                f"between k = {a['k']:g} ({a[key]:.3g}, e_r,p {a['e_rp_ratio_median']:.3g}×) "
                f"and k = {b['k']:g} ({b[key]:.3g}, {b['e_rp_ratio_median']:.3g}×)"
            )
    return ""


def _scale_sentence(summary: list[dict], tuned: str) -> str:
    """What the probe of one tuning shows: e_r,p below k = 1, at the next k above, and
    between which factors the median NIS and NEES pass their expectations."""
    sel = [s for s in summary if s["tuned_on"] == tuned]
    one = next((s for s in sel if s["k"] == 1.0), None)
    below = [s for s in sel if s["k"] < 1.0]
    above = [s for s in sel if s["k"] > 1.0]
    if one is None or not below or not above:
        return ""
    lo = min(s["e_rp_ratio_min"] for s in below)
    hi = max(s["e_rp_ratio_max"] for s in below)
    first = above[0]
    text = (
        f"{tuned}-tuned on {tuned}: down to k = {below[0]['k']:g}, e_r,p stays within "
        f"{lo:.3g}–{hi:.3g}× of its tuned value while the median NIS grows "
        f"{below[0]['nis_median'] / one['nis_median']:.3g}×; at k = {first['k']:g} e_r,p is "
        f"{first['e_rp_ratio_median']:.3g}× (median; {first['e_rp_ratio_min']:.3g}–"
        f"{first['e_rp_ratio_max']:.3g}× over the cells)"
    )
    for key, name, expectation in (("nis_median", "NIS", 9.0), ("nees_median", "NEES", 3.0)):
        where = _passes(sel, key, expectation)
        if where:
            text += f"; the median {name} passes its expectation {expectation:g} {where}"
    return text + "."


def _matched_lines(matched: dict | None, table: list[dict]) -> list[str]:
    """The untuned filter with the steering sensor's own σ_steer against Table 1's."""
    steer = [r for r in table if r["sigma"] == "sigma_steer"]
    if not matched or not steer:
        return []
    lo, hi = steer[0], steer[-1]
    closure = matched["closure"]
    if closure is None:
        reproduced = ""
    elif closure == 0.0:
        reproduced = "; Table 1's score reproduces the table's untuned e_r,p to the last bit"
    else:
        reproduced = f"; Table 1's score reproduces the table's untuned e_r,p within {closure:.1g}"
    w_lo, w_hi = matched["wheels"]
    lines = [
        "",
        f"Untuned, every cell's filter weighs the steering angles with Table 1's σ_steer = "
        f"{_sig(lo['table1'])} rad, whatever the sensor: "
        f"{_sig(lo['own'] / lo['table1'])}× below class {lo['class']}'s own σ, "
        f"{_sig(hi['table1'] / hi['own'])}× above class {hi['class']}'s. The untuned filter "
        "again with σ_steer set to the sensor's own σ (the rest Table 1), on DSA with each "
        f"cell's validation noise ({matched['cells']} cells"
        + (f", {matched['unscored']} more without a finite e_r,p" if matched["unscored"] else "")
        + f"{reproduced}): median e_r,p "
        f"{matched['e_rp_table1_median']:.3g} with Table 1's σ_steer, "
        f"{matched['e_rp_matched_median']:.3g} with the sensor's own (lost or diverged: at most "
        f"{100 * matched['failed_share_max']:.2g} %). Untuned comparisons between classes mix "
        "a sensor's quality with how far Table 1's σ lies from it."
        + (
            f" The wheel sensor's effect untuned both ways, W{w_lo}/W{w_hi} at the same "
            "steering and gyro classes (median over the gyro classes):"
            if matched["per_steer"]
            else ""
        ),
    ]
    if matched["per_steer"]:
        lines += [
            "",
            f"| steering class | W{w_lo}/W{w_hi} untuned, Table 1's σ_steer | with the sensor's "
            "own σ_steer | pairs |",
            "| --- | --- | --- | --- |",
            *(
                f"| {r['steer']} | {r['table1']:.3g} | {r['matched']:.3g} | {r['pairs']} |"
                for r in matched["per_steer"]
            ),
        ]
    return lines


def section(
    table: list[dict], checks: list[dict], summary: list[dict], figures, matched=None
) -> list[str]:
    """report.md's "What the tuning chose"."""
    lines = [
        "## What the tuning chose",
        "",
        "Each sensor's tuned measurement σ, median over the cells of its class "
        f"[{SPREAD[0]:g}–{SPREAD[1]:g} % of them], beside the sensor's own error σ of one "
        "sample and Table 1's σ, which the untuned filter uses for every class. The sensor's "
        "own σ: wheel, a pulse's speed step 2πr / (PPR Δt) over √6, the RMS while rolling "
        "with the fractional pulses per sample spread evenly (at a parking speed a coarse "
        "encoder's error varies around it); consecutive errors cancel, so a drive's distance "
        "is off by less than one pulse and a white-noise R of this σ overstates what the "
        "filter integrates. Steering: √(accuracy² + resolution² / 12). Gyro: √(ARW² / Δt + "
        "resolution² / 12), the white part only, a lower bound where the bias instability "
        "dominates a maneuver's heading error (the best classes).",
        "",
        "| σ | class | the sensor's σ of a sample | Table 1 | DSE-tuned | DSA-tuned |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in table:
        cols = [
            "—"
            if r[t] is None
            else f"{_sig(r[t]['median'])} [{_sig(r[t]['p10'])}, {_sig(r[t]['p90'])}]"
            for t in OPTIMIZED
        ]
        lines.append(
            f"| {r['sigma']} ({r['unit']}) | {r['class']} | {_sig(r['own'])} | "
            f"{_sig(r['table1'])} | {cols[0]} | {cols[1]} |"
        )
    trends = []
    for name, _, sensor, _ in SENSOR_SIGMAS:
        sel = [r for r in table if r["sigma"] == name]
        if len(sel) < 2:
            continue
        lo, hi = sel[0], sel[-1]
        tuned = [
            f"{t}-tuned {_sig(lo[t]['median'] / hi[t]['median'])}"
            for t in OPTIMIZED
            if lo[t] and hi[t]
        ]
        trends.append(
            f"{sensor} (class {lo['class']} over {hi['class']}) own {_sig(lo['own'] / hi['own'])}, "
            + ", ".join(tuned)
        )
    if trends:
        lines += [
            "",
            "The lowest class's σ over the highest's: "
            + "; ".join(trends)
            + ". A tuned ratio near 1 means the tuning does not follow the sensor's class. "
            "Each cell's σ's also carry a common scale that the criterion hardly fixes (the "
            "probe below): read the classes' trends, not single values.",
        ]
    lines += _matched_lines(matched, table)
    if checks:
        tuned = [c for c in checks if c["tuned_on"] != Tuning.NONE]
        untuned = [c for c in checks if c["tuned_on"] == Tuning.NONE]
        lines += [
            "",
            "Consistency, median over cells of the mean NIS per step (χ² expectation 9) and of "
            "the mean NEES of (v, ω, β) (expectation 3): "
            + "; ".join(
                f"{tuning_label(c['tuned_on'])} on {c['validated_on']} NIS {c['nis_median']:.3g}, "
                f"NEES {c['nees_median']:.3g}"
                for c in checks
            )
            + ". The criterion (eq. 4) scores the position errors only; nothing holds a "
            "tuned σ to the error it describes"
            + (
                "; √(NIS / 9), the factor by which the innovation σ's a filter claims are too "
                f"small (below 1: too large), is {_ratio_range(tuned)} tuned"
                + (f", {_ratio_range(untuned)} untuned" if untuned else "")
                if tuned
                else ""
            )
            + ".",
        ]
    if summary:
        closure = [s["closure"] for s in summary if s["closure"] is not None]
        if not closure:
            reproduced = ""
        elif max(closure) == 0.0:
            reproduced = "; k = 1 reproduces the cell's e_r,p in results.csv to the last bit"
        else:
            reproduced = (
                f"; k = 1 reproduces the cell's e_r,p in results.csv within {max(closure):.1g}"
            )
        first = summary[0]
        lines += [
            "",
            "Every tuned σ of a cell times one factor k, scored on the cell's validation noise "
            f"({first['reps']} repetitions) on the data set it was tuned on, for the seed band's "
            f"cells ({', '.join(first['probed'])}){reproduced}. Scaling keeps the σ's ratios: "
            "a linear filter whose initial covariance scaled too would keep its estimates and "
            "claim k² times its covariance; this one is not linear, and its pose noise, start "
            "speed doubt and direction variance floor do not scale. "
            + " ".join(_scale_sentence(summary, t) for t in OPTIMIZED),
            "",
            "| tuning | k | e_r,p(k) / e_r,p(1), median [range over cells] | median NIS "
            "(expectation 9) | median NEES (expectation 3) | lost or diverged (largest share "
            "over cells) |",
            "| --- | --- | --- | --- | --- | --- |",
        ]
        for s in summary:
            lines.append(
                f"| {s['tuned_on']}-tuned on {s['tuned_on']} | {s['k']:g} | "
                f"{s['e_rp_ratio_median']:.3g} [{s['e_rp_ratio_min']:.3g}, "
                f"{s['e_rp_ratio_max']:.3g}] | {s['nis_median']:.3g} | {s['nees_median']:.3g} | "
                f"{100 * s['failed_share_max']:.2g} % |"
            )
    lines.append("")
    lines += [f"![{f.stem}]({f.name})" for f in figures if f is not None]
    return [*lines, ""]
