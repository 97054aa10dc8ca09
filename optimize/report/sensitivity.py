"""The paper's sensitivity findings (section VII.A.2, Fig. 18/19) checked against a sweep's
table, the seed-to-seed variation that decides which differences count, and which sensor
classes reach a target accuracy.

Rows are ``SweepDir.rows()`` dicts: wheel, steer, gyro, tuned_on ("none", "DSE", "DSA"),
validated_on ("DSA", "DSE") and the criteria (e_rp in m/m, e_rtheta_deg_per_m, lost_share …).
Every cell has one seed in the main table; the *seed band* comes from a second seed on a
subset of cells (the same cells, tunings and validations with another sweep seed): the factor
that 90 % of the |log ratios| between the two seeds stay within. A difference between two
numbers of one table counts only where it exceeds that band.

Verdicts are those of ``claims`` plus *partly reproduced* for a finding with two parts of which
one holds, and *pending* for every finding of a partial run (its cells are not a balanced
design yet: shares and medians over them mislead).
"""

import csv
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from odobench.optimize.report.claims import (
    INCONCLUSIVE,
    NOT_REPRODUCED,
    REPRODUCED,
    SAME_WITHIN,
    Claim,
    interval_text,
)
from odobench.optimize.tuning.seeds import median_interval
from odobench.sim.files import atomic_target, write_json_atomic, write_text_atomic

PARTLY = "partly reproduced"
PENDING = "pending"  # a partial run: the verdicts wait for the whole grid
FACTORS = ("wheel", "steer", "gyro")
FACTOR_NAMES = {"wheel": "wheel speed sensor", "steer": "steering angle sensor", "gyro": "gyro"}
METRICS = {"e_rp": "e_r,p", "e_rtheta_deg_per_m": "e_r,θ"}
TUNED = ("DSE", "DSA")
ALMOST_ALL = 0.9  # finding (d)'s "almost all cells"
BAND_QUANTILE = 90.0
TARGETS = (0.01, 0.003, 0.001)  # e_r,p of 1 %, 0.3 %, 0.1 % of the distance


Cell = tuple[int, int, int]


def index(rows: list[dict]) -> dict[tuple, dict]:
    """{(wheel, steer, gyro, tuned_on, validated_on): row}."""
    return {(r["wheel"], r["steer"], r["gyro"], r["tuned_on"], r["validated_on"]): r for r in rows}


def cells(rows: list[dict]) -> list[Cell]:
    return sorted({(r["wheel"], r["steer"], r["gyro"]) for r in rows})


def variance_shares(rows: list[dict], tuned_on: str, on: str, key: str) -> dict[str, float]:
    """Share of the variance of log10 ``key`` over the cells that each sensor's class explains
    (its main effect: the variance of the class means over the total variance)."""
    sel = [r for r in rows if r["tuned_on"] == tuned_on and r["validated_on"] == on]
    if len(sel) < 2:
        return dict.fromkeys(FACTORS, float("nan"))
    y = np.log10([max(r[key], 1e-12) for r in sel])
    total = y.var()
    shares = {}
    for f in FACTORS:
        levels = np.array([r[f] for r in sel])
        means = {lv: y[levels == lv].mean() for lv in set(levels.tolist())}
        between = np.mean([(means[lv] - y.mean()) ** 2 for lv in levels])
        shares[f] = float(between / total) if total > 0 else 0.0
    return shares


def class_effect(rows: list[dict], factor: str, tuned_on: str, on: str) -> float:
    """Median e_r,p over the cells of the factor's worst class over that of its best (≥ 1)."""
    sel = [r for r in rows if r["tuned_on"] == tuned_on and r["validated_on"] == on]
    by = {}
    for r in sel:
        by.setdefault(r[factor], []).append(r["e_rp"])
    if len(by) < 2:
        return float("nan")
    med = [float(np.median(v)) for v in by.values()]
    return max(med) / min(med)


@dataclass(frozen=True)
class SeedBand:
    """How far a second seed moves the table's numbers: ``single`` the factor that 90 % of
    the per-row ratios seed b / seed a stay within (both ways), ``paired`` the same for the
    paired ratios of two tunings in one cell (DSE-tuned / DSA-tuned, DSE-tuned / untuned);
    n the rows compared."""

    single: float
    paired: float
    n: int
    n_paired: int

    def to_json(self) -> dict:
        return {
            "single": self.single,
            "paired": self.paired,
            "n": self.n,
            "n_paired": self.n_paired,
        }


def _band(ratios: list[float]) -> float:
    if not ratios:
        return float("nan")
    return float(10 ** np.percentile(np.abs(np.log10(ratios)), BAND_QUANTILE))


def _pairs(table: dict) -> dict[tuple, float]:
    """Per (cell, validation): the paired ratios DSE-tuned / DSA-tuned and DSE-tuned / untuned
    of e_r,p, keyed (cell, on, which)."""
    out = {}
    for w, s, g, tuned, on in table:
        if tuned != "DSE":
            continue
        dse = table[(w, s, g, "DSE", on)]["e_rp"]
        for other in ("DSA", "none"):
            row = table.get((w, s, g, other, on))
            if row is not None and row["e_rp"] > 0:
                out[((w, s, g), on, other)] = dse / row["e_rp"]
    return out


def seed_band(rows_a: list[dict], rows_b: list[dict]) -> SeedBand:
    """The seed band from two sweeps with different seeds over (partly) the same cells."""
    a, b = index(rows_a), index(rows_b)
    common = sorted(set(a) & set(b))
    single = [b[k]["e_rp"] / a[k]["e_rp"] for k in common if a[k]["e_rp"] > 0 and b[k]["e_rp"] > 0]
    pa, pb = _pairs(a), _pairs(b)
    paired = [pb[k] / pa[k] for k in sorted(set(pa) & set(pb))]
    return SeedBand(_band(single), _band(paired), len(single), len(paired))


def _shares_text(s: dict[str, float]) -> str:
    return ", ".join(f"{f} {100 * s[f]:.0f} %" for f in FACTORS)


def gyro_dominates(rows: list[dict]) -> Claim:
    """(a) The yaw-rate sensor dominates position and orientation accuracy, more so after
    tuning: the gyro's variance share is the largest of the three for both metrics, untuned
    and tuned, and larger tuned than untuned."""
    largest, grows, parts = True, True, []
    for key, name in METRICS.items():
        for on in ("DSA", "DSE"):
            base = variance_shares(rows, "none", on, key)
            tuned = [variance_shares(rows, t, on, key) for t in TUNED if _has(rows, t, on)]
            for s in [base, *tuned]:
                largest &= s["gyro"] >= max(s["wheel"], s["steer"])
            if tuned:
                grows &= all(s["gyro"] > base["gyro"] for s in tuned)
                after = " / ".join(f"{100 * s['gyro']:.0f}" for s in tuned)
                parts.append(
                    f"{name} on {on}: gyro {100 * base['gyro']:.0f} % untuned, {after} % "
                    f"{'/'.join(t for t in TUNED if _has(rows, t, on))}-tuned"
                )
    verdict = REPRODUCED if largest and grows else PARTLY if largest else NOT_REPRODUCED
    reason = {
        REPRODUCED: "the gyro's share is the largest everywhere and grows with tuning",
        PARTLY: "the gyro's share is the largest everywhere but does not grow with tuning "
        "everywhere",
        NOT_REPRODUCED: "another sensor's share exceeds the gyro's somewhere",
    }[verdict]
    return Claim(
        "(a) the yaw-rate sensor dominates position and orientation accuracy, more so after tuning",
        "Fig. 18/19: accuracy follows the YRS class; tuning widens the gap",
        "variance of log error explained: " + "; ".join(parts),
        verdict,
        reason,
    )


def _has(rows: list[dict], tuned_on: str, on: str) -> bool:
    return any(r["tuned_on"] == tuned_on and r["validated_on"] == on for r in rows)


def wheel_stops_mattering(rows: list[dict], band: SeedBand | None) -> Claim:
    """(b) After tuning the wheel sensor's PPR no longer matters: its class effect (worst over
    best class median e_r,p) after tuning is within the seed band."""
    effects = {
        (t, on): class_effect(rows, "wheel", t, on)
        for t in ("none", *TUNED)
        for on in ("DSA", "DSE")
        if _has(rows, t, on)
    }
    shares = {k: variance_shares(rows, *k, "e_rp")["wheel"] for k in effects}
    tuned = {k: v for k, v in effects.items() if k[0] != "none"}
    ours = "; ".join(
        f"{'untuned' if t == 'none' else t + '-tuned'} on {on}: {v:.2f}× "
        f"({100 * shares[(t, on)]:.0f} % of the variance)"
        for (t, on), v in effects.items()
    )
    if band is None or not np.isfinite(band.single) or not tuned:
        verdict, reason = INCONCLUSIVE, "no seed band to tell a class effect from noise"
    elif all(v <= band.single for v in tuned.values()):
        verdict = REPRODUCED
        reason = f"every tuned wheel-class effect is within the seed band ({band.single:.2f}×)"
    elif all(v > band.single for v in tuned.values()):
        verdict = NOT_REPRODUCED
        reason = f"every tuned wheel-class effect exceeds the seed band ({band.single:.2f}×)"
    else:
        verdict = PARTLY
        reason = f"some tuned wheel-class effects exceed the seed band ({band.single:.2f}×)"
    return Claim(
        "(b) after tuning, the wheel sensor's PPR stops mattering",
        "Fig. 18/19: the wheel markers coincide after optimization",
        "median e_r,p of the worst wheel class over the best: " + ours,
        verdict,
        reason,
    )


def _ratios(rows: list[dict], a: str, b: str, on: str, keep) -> list[float]:
    table = index(rows)
    out = []
    for w, s, g in cells(rows):
        if not keep(w, s, g):
            continue
        ra, rb = table.get((w, s, g, a, on)), table.get((w, s, g, b, on))
        if ra is not None and rb is not None and rb["e_rp"] > 0:
            out.append(ra["e_rp"] / rb["e_rp"])
    return out


def dse_as_good_on_dsa(rows: list[dict]) -> Claim:
    """(c) DSE-tuned ≈ DSA-tuned on DSA where the wheel sensor is better than class 1 and the
    gyro better than class 3: the median over those cells of the paired ratio, with its
    interval over cells, against ``SAME_WITHIN``."""
    inside = _ratios(rows, "DSE", "DSA", "DSA", lambda w, s, g: w > 1 and g > 3)
    outside = _ratios(rows, "DSE", "DSA", "DSA", lambda w, s, g: not (w > 1 and g > 3))
    claim = "(c) DSE-tuned ≈ DSA-tuned on DSA with wheel class > 1 and gyro class > 3"
    paper = "Fig. 18: almost the same accuracy level"
    if not inside:
        return Claim(claim, paper, "no such cells tuned both ways", INCONCLUSIVE, "no data")
    iv = median_interval(inside).to_json()
    within = float(np.mean(np.asarray(inside) <= SAME_WITHIN))
    ours = (
        f"DSE-tuned / DSA-tuned e_r,p over {len(inside)} cells: {interval_text(iv)} "
        f"(median [90 % interval over cells]), {100 * within:.0f} % of cells within "
        f"{100 * (SAME_WITHIN - 1):.0f} %"
    )
    if outside:
        ours += f"; the other {len(outside)} cells: median {np.median(outside):.3g}"
    if iv["hi"] <= SAME_WITHIN:
        verdict, reason = REPRODUCED, f"the whole interval is ≤ {SAME_WITHIN}"
    elif iv["lo"] > SAME_WITHIN:
        verdict, reason = NOT_REPRODUCED, f"the whole interval is > {SAME_WITHIN}"
    else:
        verdict, reason = INCONCLUSIVE, f"the interval straddles {SAME_WITHIN}"
    return Claim(claim, paper, ours, verdict, reason)


def dsa_worse_on_dse(rows: list[dict], band: SeedBand | None) -> Claim:
    """(d) DSA-tuned does worse than DSE-tuned on DSE in almost all cells."""
    r = np.asarray(_ratios(rows, "DSA", "DSE", "DSE", lambda w, s, g: True))
    claim = "(d) DSA-tuned does worse than DSE-tuned on DSE in almost all cells"
    paper = "Fig. 19: in almost all cases"
    if r.size == 0:
        return Claim(claim, paper, "no cells tuned both ways", INCONCLUSIVE, "no data")
    worse = float(np.mean(r > 1.0))
    ours = f"DSA-tuned / DSE-tuned e_r,p > 1 in {100 * worse:.0f} % of {r.size} cells"
    if band is not None and np.isfinite(band.paired):
        ours += f", by more than the seed band ({band.paired:.2f}×) in "
        ours += f"{100 * np.mean(r > band.paired):.0f} %"
    ours += f"; median ratio {np.median(r):.3g}"
    verdict = REPRODUCED if worse >= ALMOST_ALL else NOT_REPRODUCED
    reason = f"{'at least' if verdict == REPRODUCED else 'fewer than'} {ALMOST_ALL:.0%} of cells"
    return Claim(claim, paper, ours, verdict, reason)


def tuning_can_hurt_poor_gyros(rows: list[dict], band: SeedBand | None) -> Claim:
    """(e) With gyro classes 1–2 the DSE-tuned filter can be worse than the untuned one on
    DSE: the cells where it is, beyond the seed band, in classes 1–2 and in the others."""
    claim = "(e) with gyro classes 1–2, DSE-tuned can be worse than untuned on DSE"
    paper = "Fig. 19: outliers with YRS 1 and 2 above the unoptimized odometry"
    poor = np.asarray(_ratios(rows, "DSE", "none", "DSE", lambda w, s, g: g <= 2))
    good = np.asarray(_ratios(rows, "DSE", "none", "DSE", lambda w, s, g: g > 2))
    if poor.size == 0:
        return Claim(claim, paper, "no cells with gyro class 1–2", INCONCLUSIVE, "no data")
    has_band = band is not None and np.isfinite(band.paired)
    limit = band.paired if has_band else 1.0
    beyond = (
        f"{int(np.sum(poor > limit))} beyond the seed band {limit:.2f}×"
        if has_band
        else "no seed band yet"
    )
    ours = (
        f"DSE-tuned worse than untuned in {int(np.sum(poor > 1))} of {poor.size} cells with "
        f"gyro 1–2 ({beyond}), in {int(np.sum(good > 1))} of {good.size} with gyro 3–8; "
        f"worst ratio {poor.max():.3g} (gyro 1–2)"
    )
    if not has_band and np.any(poor > 1):
        verdict, reason = INCONCLUSIVE, "such cells exist; no seed band to weigh them"
    elif np.any(poor > limit):
        verdict, reason = REPRODUCED, "such cells exist beyond the seed band"
    elif np.any(poor > 1):
        verdict, reason = INCONCLUSIVE, "such cells exist, but within the seed band"
    else:
        verdict, reason = NOT_REPRODUCED, "tuning helps in every cell with gyro 1–2"
    return Claim(claim, paper, ours, verdict, reason)


def steering_share(rows: list[dict]) -> Claim:
    """The steering sensor's part (the paper shows it on the x-axis but states nothing)."""
    parts = []
    for t in ("none", *TUNED):
        for on in ("DSA", "DSE"):
            if _has(rows, t, on):
                s = variance_shares(rows, t, on, "e_rp")["steer"]
                e = class_effect(rows, "steer", t, on)
                how = "untuned" if t == "none" else f"{t}-tuned"
                parts.append(f"{how} on {on}: {100 * s:.0f} %, {e:.2f}×")
    return Claim(
        "the steering angle sensor's share",
        "not stated (the x-axis of Fig. 18/19)",
        "variance share of log e_r,p and worst/best class median: " + "; ".join(parts),
        "—",
        "no claim to check; for the record",
    )


def paper_findings(rows: list[dict], band: SeedBand | None, complete: bool = True) -> list[Claim]:
    """Findings (a)–(e) and the steering share; ``complete`` False (a partial run) turns
    every verdict into *pending*, the numbers stay for a first look."""
    found = [
        gyro_dominates(rows),
        wheel_stops_mattering(rows, band),
        dse_as_good_on_dsa(rows),
        dsa_worse_on_dse(rows, band),
        tuning_can_hurt_poor_gyros(rows, band),
        steering_share(rows),
    ]
    if complete:
        return found
    return [replace(c, verdict=PENDING, reason="a partial run") for c in found]


def cheapest(rows: list[dict], target: float, tuned_on: str = "DSE", on: str = "DSA") -> list[Cell]:
    """The class combinations that reach e_r,p ≤ ``target`` after tuning on ``tuned_on``
    (validated on ``on``) and that no other reaching combination undercuts: none with every
    class ≤ and one < (the Pareto-minimal ones; without prices, "cheaper" means a lower class
    of some sensor and no higher one)."""
    table = index(rows)
    reach = [
        c
        for c in cells(rows)
        if (*c, tuned_on, on) in table and table[(*c, tuned_on, on)]["e_rp"] <= target
    ]
    return [
        c
        for c in reach
        if not any(o != c and all(x <= y for x, y in zip(o, c, strict=True)) for o in reach)
    ]


def cell_name(cell: Cell) -> str:
    return f"W{cell[0]}-S{cell[1]}-G{cell[2]}"


def cheapest_table(rows: list[dict], targets=TARGETS) -> str:
    """Markdown: per target accuracy, the Pareto-minimal class combinations, DSE- and
    DSA-tuned, validated on DSA (the parking maneuvers)."""
    lines = [
        "| target e_r,p | DSE-tuned, on DSA | DSA-tuned, on DSA |",
        "| --- | --- | --- |",
    ]
    for target in targets:
        cols = []
        for tuned in TUNED:
            found = cheapest(rows, target, tuned, "DSA") if _has(rows, tuned, "DSA") else None
            if found is None:
                cols.append("not run")
            else:
                cols.append(", ".join(cell_name(c) for c in found) or "none reaches it")
        lines.append(f"| {100 * target:g} % | {cols[0]} | {cols[1]} |")
    return "\n".join(lines)


def shares_table(rows: list[dict]) -> str:
    """Markdown: the variance shares of log e_r,p and log e_r,θ per tuning and validation."""
    lines = [
        "| tuning | validated on | metric | wheel | steering | gyro |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for t in ("none", *TUNED):
        for on in ("DSA", "DSE"):
            if not _has(rows, t, on):
                continue
            for key, name in METRICS.items():
                s = variance_shares(rows, t, on, key)
                lines.append(
                    f"| {'untuned' if t == 'none' else t} | {on} | {name} | "
                    + " | ".join(f"{100 * s[f]:.0f} %" for f in FACTORS)
                    + " |"
                )
    return "\n".join(lines)


def class_map_figure(rows: list[dict], path: Path, tuned_on: str = "DSE", on: str = "DSA"):
    """Which classes reach which accuracy: per steering class, e_r,p (log colour scale) over
    wheel × gyro class after tuning on ``tuned_on``, validated on ``on``; each cell marked
    with the finest target it reaches (●: 0.1 %, ◐: 0.3 %, ○: 1 %). None if no such rows."""
    from odobench.sim.figures import pyplot
    from odobench.sim.files import save_figure

    table = index(rows)
    grid = cells(rows)
    if not any((*c, tuned_on, on) in table for c in grid):
        return None
    wheels = sorted({c[0] for c in grid})
    steers = sorted({c[1] for c in grid})
    gyros = sorted({c[2] for c in grid})
    values = np.full((len(steers), len(wheels), len(gyros)), np.nan)
    for w, st, g in grid:
        row = table.get((w, st, g, tuned_on, on))
        if row is not None:
            values[steers.index(st), wheels.index(w), gyros.index(g)] = np.log10(row["e_rp"])
    plt = pyplot()
    fig, axes = plt.subplots(
        1, len(steers), figsize=(2.2 + 2.1 * len(steers), 3.6), sharey=True, squeeze=False
    )
    lo, hi = np.nanmin(values), np.nanmax(values)
    marks = ((TARGETS[2], "●"), (TARGETS[1], "◐"), (TARGETS[0], "○"))
    for k, ax in enumerate(axes[0]):
        image = ax.imshow(
            values[k], origin="lower", cmap="viridis_r", vmin=lo, vmax=hi, aspect="auto"
        )
        for i in range(len(wheels)):
            for j in range(len(gyros)):
                v = values[k, i, j]
                mark = next((m for t, m in marks if np.isfinite(v) and 10**v <= t), "")
                light = np.isfinite(v) and (v - lo) < 0.4 * (hi - lo)  # yellow end of the map
                colour = "k" if light else "w"
                ax.text(j, i, mark, ha="center", va="center", color=colour, fontsize=9)
        ax.set_xticks(range(len(gyros)), [str(g) for g in gyros])
        ax.set_xlabel("gyro class")
        ax.set_title(f"steering class {steers[k]}", fontsize=9)
    axes[0][0].set_yticks(range(len(wheels)), [str(w) for w in wheels])
    axes[0][0].set_ylabel("wheel class")
    fig.subplots_adjust(bottom=0.17, top=0.84)
    bar = fig.colorbar(image, ax=axes[0].tolist(), shrink=0.9)
    bar.set_label("log10 e_r,p (m/m)")
    fig.suptitle(
        f"{tuned_on}-tuned, validated on {on}: ● ≤ 0.1 %, ◐ ≤ 0.3 %, ○ ≤ 1 % of the distance",
        fontsize=10,
    )
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def _tuning_wall_s(sweep) -> float:
    """Tuning wall time summed over a sweep's finished tasks (s)."""
    total = 0.0
    for task in sweep.spec.tasks():
        result = sweep.load(task)
        if result is not None and result.tuning is not None:
            total += float(result.tuning.get("wall_s", 0.0))
    return total


def _write_rows(path: Path, rows: list[dict], extra: tuple[str, ...] = ()) -> None:
    from odobench.optimize.tuning.sweep import COLUMNS

    with atomic_target(path) as tmp, tmp.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=(*extra, *COLUMNS), extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)


def _spec_text(spec) -> str:
    return (
        f"{spec.optimizer} {spec.particles} particles × {spec.iterations} iterations × "
        f"{spec.reps} repetitions, tuned on {' and '.join(spec.tune_on)}, validated on DSA and "
        f"DSE with held-out noise (each cell its own seed, from sweep seed {spec.seed})"
    )


def write_publication(out: Path, *, grid, subset, command: str, runs: list[dict]) -> dict:
    """From the grid's and the subset's sweep directories (``SweepDir``) write the results
    under ``out`` (see ``odobench sensitivity``) and return what sensitivity.json holds."""
    from odobench.optimize.report.sweep_report import sweep_figures
    from odobench.versions import code_version, machine, versions

    out.mkdir(parents=True, exist_ok=True)
    rows, seed_rows = grid.rows(), subset.rows()
    subset_cells = {tuple(c) for c in subset.spec.cells}
    base_rows = [r for r in rows if (r["wheel"], r["steer"], r["gyro"]) in subset_cells]
    band = seed_band(base_rows, seed_rows) if base_rows and seed_rows else None
    progress = {
        "grid_tasks": len(grid.spec.tasks()),
        "grid_tasks_done": sum(grid.done(t) for t in grid.spec.tasks()),
        "subset_tasks": len(subset.spec.tasks()),
        "subset_tasks_done": sum(subset.done(t) for t in subset.spec.tasks()),
    }
    done = (
        progress["grid_tasks_done"] == progress["grid_tasks"]
        and progress["subset_tasks_done"] == progress["subset_tasks"]
    )
    findings = paper_findings(rows, band, complete=done) if rows else []
    complete_cells = [
        c
        for c in cells(rows)
        if all((*c, t, on) in index(rows) for t in ("none", *TUNED) for on in ("DSA", "DSE"))
    ]
    wall = {
        "runs_s": sum(r["wall_s"] for r in runs if r.get("wall_s") is not None),
        "runs": len(runs),
        "tuning_summed_over_tasks_s": round(_tuning_wall_s(grid) + _tuning_wall_s(subset), 1),
    }
    _write_rows(out / "results.csv", rows)
    seed_table = [{"seed": grid.spec.seed, **r} for r in base_rows]
    seed_table += [{"seed": subset.spec.seed, **r} for r in seed_rows]
    _write_rows(out / "seed_variation.csv", seed_table, extra=("seed",))
    figures = sweep_figures(rows, out) if rows else []
    class_map = class_map_figure(rows, out / "classes_DSA.png") if rows else None
    result = {
        "command": command,
        "code": code_version(),
        "versions": versions(),
        "machine": machine(),
        "budget": _spec_text(grid.spec),
        "progress": progress,
        "complete_cells": len(complete_cells),
        "wall": wall,
        "seed_band": None if band is None else band.to_json(),
        "findings": [
            {
                "claim": c.claim,
                "paper": c.paper,
                "ours": c.ours,
                "verdict": c.verdict,
                "reason": c.reason,
            }
            for c in findings
        ],
        "cheapest": {
            f"{t:g}": {
                tuned: [cell_name(c) for c in cheapest(rows, t, tuned, "DSA")] for tuned in TUNED
            }
            for t in TARGETS
        },
    }
    write_json_atomic(out / "sensitivity.json", result)
    write_text_atomic(out / "report.md", _report(result, rows, findings, figures, class_map))
    return result


def _report(result: dict, rows, findings, figures, class_map: Path | None) -> str:
    from odobench.optimize.report.claims import claims_table

    p, w = result["progress"], result["wall"]
    partial = p["grid_tasks_done"] < p["grid_tasks"] or p["subset_tasks_done"] < p["subset_tasks"]
    band = result["seed_band"]
    lines = [
        "# Sensitivity analysis (paper section VII.A.2, Fig. 18/19)",
        "",
        f"`{result['command']}` — code {result['code']}; "
        + ", ".join(f"{k} {v}" for k, v in result["versions"].items())
        + f"; {result['machine']['cpu']}, {result['machine']['cores']} cores, Python "
        f"{result['machine']['python']}.",
        "",
        f"Budget: {result['budget']}. Progress: {p['grid_tasks_done']} of {p['grid_tasks']} "
        f"grid tasks ({result['complete_cells']} complete cells), {p['subset_tasks_done']} of "
        f"{p['subset_tasks']} seed-band tasks. Wall time: {w['runs_s'] / 3600:.2f} h over "
        f"{w['runs']} runs (tuning summed over tasks: {w['tuning_summed_over_tasks_s'] / 3600:.2f}"
        " h).",
        "",
    ]
    if partial:
        lines += [
            "**Partial run: every number below is from the cells done so far and will change.**",
            "",
        ]
    if band is not None:
        lines += [
            "## Seed band",
            "",
            f"A second seed on the subset's cells moves a single e_r,p by up to "
            f"{band['single']:.2f}× (90 % of {band['n']} rows) and a paired ratio of two tunings "
            f"by up to {band['paired']:.2f}× (90 % of {band['n_paired']}): differences inside "
            "these factors are not findings.",
            "",
        ]
    lines += ["## The paper's findings and ours", "", claims_table(findings), ""]
    lines += ["## What explains the errors", "", shares_table(rows), ""]
    lines += [
        "## Which sensors reach a target",
        "",
        "The class combinations that reach each e_r,p on DSA (the parking maneuvers) after "
        "tuning and that no other reaching combination undercuts (lower or equal classes "
        "throughout):",
        "",
        cheapest_table(rows),
        "",
    ]
    if class_map is not None:
        lines += [f"![which classes reach which accuracy]({class_map.name})", ""]
    lines += ["## Figures", ""] + [f"![{f.stem}]({f.name})" for f in figures]
    lines += [
        "",
        f"Tables: [results.csv](results.csv) ({len(rows)} rows), "
        "[seed_variation.csv](seed_variation.csv); everything above: "
        "[sensitivity.json](sensitivity.json).",
        "",
    ]
    return "\n".join(lines)
