"""The paper's sensitivity findings (section VII.A.2, Fig. 18/19) checked against a sweep's
table, the seed-to-seed variation that decides which differences count, and which sensor
classes reach a target accuracy.

Rows are ``sweep_rows.SweepRow``: the cell's classes, the tuning (``Tuning``), the dataset
validated on (``Dataset``) and the criteria (e_rp in m/m, e_rtheta_deg_per_m in °/m, …).
Every cell has one seed in the main table; the *seed band* comes from a second seed on a
subset of cells (the same cells, tunings and validations with another sweep seed): the factor
that 90 % of the |log ratios| between the two seeds stay within, for single numbers and for
each kind of paired ratio. A per-cell difference counts only where it exceeds its band; a
statement over many cells rests on the median over them (with its bootstrap interval) or on
how consistently a ratio keeps its sign (noise alone would flip about half the cells).

Each finding is judged on e_r,p and on e_r,θ (the two panels of Fig. 18/19). Verdicts are
those of ``claims`` plus *partly reproduced* for a finding with two parts (or two metrics) of
which one holds, and *pending* for every finding of a partial run (its cells are not a balanced
design yet: shares and medians over them mislead), beside the verdict its cells give so far.
A finding that needs two classes of a sensor where the grid has one is *inconclusive* and says
so.
"""

import itertools
import math
from collections import Counter
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy.stats import fisher_exact, norm

from odobench.errors import OdobenchError
from odobench.optimize.report.claims import (
    INCONCLUSIVE,
    NOT_REPRODUCED,
    REPRODUCED,
    SAME_WITHIN,
    Claim,
    claims_table,
    interval_text,
)
from odobench.optimize.report.sweep_report import (
    consistency_medians,
    sweep_figures,
    tuning_label,
    variance_shares,
)
from odobench.optimize.report.tuned_sigmas import (
    common_scale_figure,
    matched_summary,
    scale_summary,
    tuned_sigmas,
    tuned_sigmas_figure,
)
from odobench.optimize.report.tuned_sigmas import section as tuned_sigmas_section
from odobench.optimize.tuning.results import TaskResult
from odobench.optimize.tuning.seeds import median_interval
from odobench.optimize.tuning.sweep_rows import (
    FACTORS,
    Cell,
    SweepRow,
    cell_name,
    cell_seed,
    task_name,
    write_rows,
)
from odobench.optimize.tuning.tunings import OPTIMIZED, Tuning
from odobench.sim.datasets import VALIDATED_ON, Dataset
from odobench.sim.figures import pyplot
from odobench.sim.files import save_figure, write_json_atomic, write_text_atomic

PARTLY = "partly reproduced"
PENDING = "pending"  # a partial run: the verdicts wait for the whole grid
SENSOR = {"wheel": "wheel sensor", "steer": "steering sensor", "gyro": "gyro"}
METRICS = {"e_rp": "e_r,p", "e_rtheta_deg_per_m": "e_r,θ"}
ALMOST_ALL = 0.9  # finding (d)'s "almost all cells"
FISHER_ALPHA = 0.05  # finding (e): gyro 1–2 cells beyond the band more often than the others
BAND_QUANTILE = 90.0
TARGETS = (0.01, 0.003, 0.001)  # e_r,p of 1 %, 0.3 %, 0.1 % of the distance
SHOWN_OUTLIERS = 10  # cells beyond the seed band listed in report.md (all in the JSON)


def check_rows(rows: list[SweepRow]) -> None:
    """Every criterion the findings read is a finite number > 0 (a filter's error is never
    exactly 0; a 0 or NaN would be a defect upstream, not a result)."""
    for r in rows:
        for key in METRICS:
            v = r.value(key)
            if not (math.isfinite(v) and v > 0):
                raise OdobenchError(
                    f"sensitivity: {task_name(r.cell, r.tuned_on)} on {r.validated_on}: "
                    f"{key} = {v!r} (a finite number > 0 expected)"
                )


def index(rows: list[SweepRow]) -> dict[tuple, SweepRow]:
    """{(wheel, steer, gyro, tuned_on, validated_on): row}."""
    return {r.key: r for r in rows}


def cells(rows: list[SweepRow]) -> list[Cell]:
    return sorted({r.cell for r in rows})


def classes(rows: list[SweepRow], factor: str) -> list[int]:
    return sorted({r.factor(factor) for r in rows})


def _has(rows: list[SweepRow], tuned_on: Tuning, on: Dataset) -> bool:
    return any(r.tuned_on == tuned_on and r.validated_on == on for r in rows)


def class_effect(
    rows: list[SweepRow], factor: str, tuned_on: Tuning, on: Dataset, key="e_rp"
) -> float:
    """How far the poorest sensor lies behind the best: ``key`` with the factor's lowest
    (worst) class in the table over that with its highest (best), all else equal (the cells
    paired by the other sensors' classes), the median over the pairs; < 1 where the better
    sensor does worse; NaN with one class, or where this tuning and validation have no such
    pair (a partial run)."""
    if len(classes(rows, factor)) < 2:
        return float("nan")
    pairs = _class_pairs(rows, factor, tuned_on, on, key)
    return float(np.median(pairs)) if pairs else float("nan")


@dataclass(frozen=True)
class SeedBand:
    """How far a second seed moves the table's numbers of one metric, each as the factor that
    90 % of the ratios seed b / seed a stay within (both ways): ``single`` a row's value,
    ``tunings`` the paired ratio DSA-tuned / DSE-tuned of one cell and validation, ``untuned``
    the paired ratio DSE-tuned / untuned; n_* how many ratios each rests on."""

    single: float
    tunings: float
    untuned: float
    n_single: int
    n_tunings: int
    n_untuned: int

    def to_json(self) -> dict:
        """The fields, a band without ratios (NaN) as None."""
        return {
            k: (None if isinstance(v, float) and math.isnan(v) else v)
            for k, v in self.__dict__.items()
        }


def _band(ratios: list[float]) -> float:
    if not ratios:
        return float("nan")
    return float(10 ** np.percentile(np.abs(np.log10(ratios)), BAND_QUANTILE))


def _paired(table: dict, a: str, b: str, key: str) -> dict[tuple, float]:
    """{(cell, validation): ``key`` tuned on a / tuned on b} wherever both are there."""
    out = {}
    for w, s, g, tuned, on in table:
        if tuned == a and (w, s, g, b, on) in table:
            out[((w, s, g), on)] = table[(w, s, g, a, on)].value(key) / table[
                (w, s, g, b, on)
            ].value(key)
    return out


def seed_band(rows_a: list[SweepRow], rows_b: list[SweepRow], key: str = "e_rp") -> SeedBand:
    """The seed band of ``key`` (a metric of ``METRICS``) from two sweeps with different seeds
    over (partly) the same cells."""
    check_rows(rows_a)
    check_rows(rows_b)
    a, b = index(rows_a), index(rows_b)
    single = [b[k].value(key) / a[k].value(key) for k in sorted(set(a) & set(b))]
    bands = []
    for x, y in ((Tuning.DSA, Tuning.DSE), (Tuning.DSE, Tuning.NONE)):
        pa, pb = _paired(a, x, y, key), _paired(b, x, y, key)
        bands.append([pb[k] / pa[k] for k in sorted(set(pa) & set(pb))])
    return SeedBand(_band(single), _band(bands[0]), _band(bands[1]), len(single), *map(len, bands))


def _finite(*values: float) -> bool:
    return all(np.isfinite(v) for v in values)


def _combined(claim: str, paper: str, judged: dict[str, tuple[str, str, str]], need: str) -> Claim:
    """One Claim from a verdict per metric (``judged``: {metric: (ours, verdict, reason)}).
    ``need`` "all" (the paper says it of both panels): the same verdict in both is it; one
    reproduced (or partly) and the other not, or undecided, makes it *partly* (the reason says
    which); else not reproduced where one is. "any" (a claim that such cells exist): the best
    of the two."""
    verdicts = [v for _, v, _ in judged.values()]
    order = (REPRODUCED, PARTLY, INCONCLUSIVE, NOT_REPRODUCED)
    if need == "any" or len(set(verdicts)) == 1:
        verdict = min(verdicts, key=order.index)
    elif REPRODUCED in verdicts or PARTLY in verdicts:
        verdict = PARTLY
    elif NOT_REPRODUCED in verdicts:
        verdict = NOT_REPRODUCED
    else:
        verdict = INCONCLUSIVE
    ours = "; ".join(f"{m}: {o}" for m, (o, _, _) in judged.items())
    reason = "; ".join(f"{m} {v}: {r}" for m, (_, v, r) in judged.items())
    return Claim(claim, paper, ours, verdict, reason)


def gyro_dominates(rows: list[SweepRow]) -> Claim:
    """(a) The yaw-rate sensor dominates position and orientation accuracy, more so after
    tuning (issue 19's reading of the paper's "plays an essential role … especially after the
    optimization, the potential of high-precision yaw rate sensors is fully exploited"). Per
    metric, on both validations: *dominates* where the gyro's variance share is the largest of
    the three sensors untuned and after each tuning; *more so after tuning* where its worst
    class lies further behind its best after each tuning than untuned (``class_effect``: class
    1 over the highest class, all else equal). Both: reproduced for that metric; one: partly;
    neither: not."""
    claim = (
        "(a) the yaw-rate sensor dominates position and orientation accuracy, more so after tuning"
    )
    paper = (
        "“The yaw rate sensor plays an essential role in position and angular accuracy. "
        "Especially after the optimization, the potential of high-precision yaw rate sensors "
        "is fully exploited.”"
    )
    gyros = classes(rows, "gyro")
    judged = {}
    for key, name in METRICS.items():
        beaten, narrows, parts, compared = [], [], [], 0
        for on in VALIDATED_ON:
            tunings = [t for t in OPTIMIZED if _has(rows, t, on)]
            if not tunings:  # "more so after tuning" needs a tuning
                return Claim(claim, paper, f"no tuned cells on {on}", INCONCLUSIVE, "no data")
            shares = {t: variance_shares(rows, t, on, key) for t in (Tuning.NONE, *tunings)}
            gaps = {t: class_effect(rows, "gyro", t, on, key) for t in (Tuning.NONE, *tunings)}
            # per tuning, the other sensors' shares that exist (a sensor with one class in
            # that tuning's cells has none)
            others = [
                [v for f, v in s.items() if f != "gyro" and np.isfinite(v)] for s in shares.values()
            ]
            if not _finite(*(s["gyro"] for s in shares.values()), *gaps.values()) or not all(
                others
            ):
                return Claim(
                    claim,
                    paper,
                    "one class of the gyro, or of every other sensor",
                    INCONCLUSIVE,
                    "the grid cannot compare the sensors",
                )
            compared += len(shares)
            for t, s in shares.items():
                top = max((f for f in FACTORS if f != "gyro" and np.isfinite(s[f])), key=s.get)
                if s[top] > s["gyro"]:
                    beaten.append(
                        (
                            s[top] - s["gyro"],
                            f"on {on} {tuning_label(t)} the {SENSOR[top]}'s {100 * s[top]:.0f} % "
                            f"against {100 * s['gyro']:.0f} %",
                        )
                    )
            narrows += [
                f"on {on} {tuning_label(t)} {gaps[t]:.3g}× against {gaps['none']:.3g}× untuned"
                for t in tunings
                if gaps[t] <= gaps[Tuning.NONE]
            ]
            parts.append(
                f"on {on} gyro share "
                + ", ".join(f"{100 * shares[t]['gyro']:.0f} % {tuning_label(t)}" for t in shares)
                + f", G{gyros[0]}/G{gyros[-1]} at the same wheel and steering classes (median) "
                + ", ".join(f"{gaps[t]:.3g}× {tuning_label(t)}" for t in gaps)
            )
        said = []
        if beaten:
            said.append(
                f"another sensor's share exceeds the gyro's in {len(beaten)} of {compared}, "
                "most: " + ", ".join(text for _, text in sorted(beaten, reverse=True)[:3])
            )
        else:
            said.append("the gyro's share is the largest everywhere")
        if narrows:
            said.append("after tuning its classes lie no further apart " + ", ".join(narrows))
        else:
            said.append("its classes lie further apart after every tuning")
        verdict = (
            REPRODUCED
            if not beaten and not narrows
            else NOT_REPRODUCED
            if beaten and narrows
            else PARTLY
        )
        judged[name] = ("; ".join(parts), verdict, "; ".join(said))
    return _combined(claim, paper, judged, "all")


def _class_pairs(
    rows: list[SweepRow],
    factor: str,
    tuned_on: str,
    on: str,
    key: str = "e_rp",
    lo: int | None = None,
    hi: int | None = None,
) -> list[float]:
    """Per combination of the other sensors' classes: ``key`` with the factor's class ``lo``
    over that with its class ``hi`` (default: its lowest and its highest in the table, the two
    extremes of one sensor, all else equal)."""
    table = index(rows)
    lo = classes(rows, factor)[0] if lo is None else lo
    hi = classes(rows, factor)[-1] if hi is None else hi
    out = []
    for c in cells(rows):
        if c[FACTORS.index(factor)] != lo:
            continue
        other = list(c)
        other[FACTORS.index(factor)] = hi
        a, b = table.get((*c, tuned_on, on)), table.get((*other, tuned_on, on))
        if a is not None and b is not None:
            out.append(a.value(key) / b.value(key))
    return out


def class_steps(
    rows: list[SweepRow], tuned_on: Tuning, on: Dataset, key: str = "e_rp"
) -> list[dict]:
    """What one class better buys: per sensor and pair of neighbouring classes in the table,
    ``key`` with the lower class over that with the next, all else equal (the cells paired
    by the other sensors' classes), as the median over the pairs with its bootstrap
    interval; the factor, the two classes and the number of pairs with it."""
    out = []
    for factor in FACTORS:
        present = classes(rows, factor)
        for a, b in itertools.pairwise(present):
            r = _class_pairs(rows, factor, tuned_on, on, key, lo=a, hi=b)
            if r:
                out.append(
                    {"factor": factor, "from": a, "to": b, "pairs": len(r)}
                    | median_interval(r).to_json()
                )
    return out


def class_steps_table(rows: list[SweepRow], on: Dataset = Dataset.DSA) -> str:
    """Markdown: ``class_steps`` of e_r,p on ``on`` untuned, DSE- and DSA-tuned side by side."""
    by = {
        t: {(s["factor"], s["from"]): s for s in class_steps(rows, t, on)}
        for t in (Tuning.NONE, *OPTIMIZED)
    }
    keys = sorted(
        {k for steps in by.values() for k in steps}, key=lambda k: (FACTORS.index(k[0]), k[1])
    )
    lines = [
        f"| sensor | class step | {' | '.join(tuning_label(t) for t in by)} | pairs |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for k in keys:
        steps = [by[t].get(k) for t in by]
        first = next(s for s in steps if s is not None)
        cols = ["—" if s is None else interval_text(s) for s in steps]
        pairs = [0 if s is None else s["pairs"] for s in steps]  # one per tuning where they differ
        lines.append(
            f"| {SENSOR[k[0]]} | {first['from']} → {first['to']} | {' | '.join(cols)} | "
            f"{pairs[0] if len(set(pairs)) == 1 else ' / '.join(map(str, pairs))} |"
        )
    return "\n".join(lines)


def _within(v: dict) -> bool:
    return 1 / SAME_WITHIN <= v["lo"] and v["hi"] <= SAME_WITHIN


def _beyond(v: dict) -> bool:
    return v["lo"] > SAME_WITHIN or v["hi"] < 1 / SAME_WITHIN


def wheel_stops_mattering(rows: list[SweepRow]) -> Claim:
    """(b) After tuning the wheel sensor's PPR no longer matters: per steering and gyro class,
    the error with the coarsest encoder over that with the finest, both metrics; reproduced
    for a metric where, after both tunings on both datasets, the median over cells lies within
    ``SAME_WITHIN`` either way with its whole interval (over cells), not where one lies
    beyond it."""
    claim = "(b) after tuning, the wheel sensor's PPR stops mattering"
    paper = "“The PPR of the speed sensor does not plays a role after optimization.”"
    wheels = classes(rows, "wheel")
    if len(wheels) < 2:
        return Claim(claim, paper, "one wheel class in the grid", INCONCLUSIVE, "no data")
    judged = {}
    for key, name in METRICS.items():
        found, parts, pairs = {}, [], set()
        for t in (Tuning.NONE, *OPTIMIZED):
            for on in VALIDATED_ON:
                r = _class_pairs(rows, "wheel", t, on, key)
                if r:
                    found[(t, on)] = median_interval(r).to_json()
                    parts.append(f"{tuning_label(t)} on {on} {interval_text(found[(t, on)])}")
                    pairs.add(len(r))
        n = "no" if not pairs else "–".join(str(k) for k in sorted({min(pairs), max(pairs)}))
        ours = (
            f"W{wheels[0]}/W{wheels[-1]} at the same steering and gyro classes ({n} pairs), "
            "median [90 % bootstrap interval of the median] " + ", ".join(parts)
        )
        tuned = {k: v for k, v in found.items() if k[0] != Tuning.NONE}
        beyond = [f"{tuning_label(t)} on {on}" for (t, on), v in tuned.items() if _beyond(v)]
        straddles = [f"{tuning_label(t)} on {on}" for (t, on), v in tuned.items() if not _within(v)]
        if not tuned:
            judged[name] = (ours, INCONCLUSIVE, "no tuned cells")
        elif beyond:
            judged[name] = (
                ours,
                NOT_REPRODUCED,
                f"beyond {SAME_WITHIN}× either way with its whole interval " + ", ".join(beyond),
            )
        elif straddles:
            judged[name] = (
                ours,
                INCONCLUSIVE,
                f"the interval straddles {SAME_WITHIN}× " + ", ".join(straddles),
            )
        else:
            judged[name] = (ours, REPRODUCED, f"every tuned interval within {SAME_WITHIN}×")
    return _combined(claim, paper, judged, "all")


def _ratios(
    rows: list[SweepRow], a: Tuning, b: Tuning, on: Dataset, keep, key: str = "e_rp"
) -> list[float]:
    table = index(rows)
    out = []
    for w, s, g in cells(rows):
        if not keep(w, s, g):
            continue
        ra, rb = table.get((w, s, g, a, on)), table.get((w, s, g, b, on))
        if ra is not None and rb is not None:
            out.append(ra.value(key) / rb.value(key))
    return out


def dse_as_good_on_dsa(rows: list[SweepRow]) -> Claim:
    """(c) DSE-tuned ≈ DSA-tuned on DSA where the wheel sensor is better than class 1 and the
    gyro better than class 3: per metric, the median over those cells of DSE-tuned /
    DSA-tuned, decided by its bootstrap interval over cells: within ``SAME_WITHIN`` either way
    reproduced, beyond it not, straddling inconclusive (the share of single cells within is
    shown, not decided on: one cell's seed noise alone puts many beyond)."""
    claim = "(c) DSE-tuned ≈ DSA-tuned on DSA with wheel class > 1 and gyro class > 3"
    paper = (
        "“the odometry optimized by DSE (green) can reach almost the same accuracy level as the "
        "odometry optimized by DSA (pink) if the wheel speed sensors are better than no.1 and "
        "the yaw rate sensors better than no.3”"
    )
    judged = {}
    for key, name in METRICS.items():
        inside = _ratios(
            rows, Tuning.DSE, Tuning.DSA, Dataset.DSA, lambda w, s, g: w > 1 and g > 3, key
        )
        outside = _ratios(
            rows, Tuning.DSE, Tuning.DSA, Dataset.DSA, lambda w, s, g: not (w > 1 and g > 3), key
        )
        if not inside:
            return Claim(claim, paper, "no such cells tuned both ways", INCONCLUSIVE, "no data")
        iv = median_interval(inside).to_json()
        r = np.asarray(inside)
        within = float(np.mean((r <= SAME_WITHIN) & (r >= 1 / SAME_WITHIN)))
        ours = (
            f"DSE-tuned / DSA-tuned in {len(inside)} cells: median {interval_text(iv)}, "
            f"{100 * within:.0f} % of the cells within {100 * (SAME_WITHIN - 1):.0f} % either way"
        )
        if outside:  # the control group: the paper's condition should set them apart
            ours += (
                f"; the other {len(outside)} cells: median "
                f"{interval_text(median_interval(outside).to_json())}"
            )
        if _within(iv):
            judged[name] = (ours, REPRODUCED, f"the median's interval within {SAME_WITHIN}×")
        elif _beyond(iv):
            judged[name] = (ours, NOT_REPRODUCED, f"the median's interval beyond {SAME_WITHIN}×")
        else:
            judged[name] = (ours, INCONCLUSIVE, f"the median's interval straddles {SAME_WITHIN}×")
    return _combined(claim, paper, judged, "all")


def dsa_worse_on_dse(rows: list[SweepRow], bands: dict[str, SeedBand] | None) -> Claim:
    """(d) DSA-tuned does worse than DSE-tuned on DSE in almost all cells: per metric, by the
    sign of the paired ratio over the cells. Reproduced where at least ``ALMOST_ALL`` are
    above 1 (without an effect noise would put half of them below); not reproduced where the
    median's interval lies within ``SAME_WITHIN`` either way (the same accuracy by (c)'s
    yardstick) or ≤ 1, or more than 1 − ``ALMOST_ALL`` of the cells lie below 1 beyond the seed
    band (DSA-tuned better beyond noise); otherwise inconclusive (noise flips cells of a real
    effect too: fewer above 1 is no evidence against it)."""
    claim = "(d) DSA-tuned does worse than DSE-tuned on DSE in almost all cells"
    paper = "“The odometry optimized by DSA cannot achieve the same accuracy in almost all cases.”"
    judged = {}
    for key, name in METRICS.items():
        band = None if bands is None else bands[key]
        has_band = band is not None and np.isfinite(band.tunings)
        r = np.asarray(
            _ratios(rows, Tuning.DSA, Tuning.DSE, Dataset.DSE, lambda w, s, g: True, key)
        )
        if r.size == 0:
            return Claim(claim, paper, "no cells tuned both ways", INCONCLUSIVE, "no data")
        worse = float(np.mean(r > 1.0))
        iv = median_interval(r).to_json()
        ours = f"DSA-tuned / DSE-tuned > 1 in {100 * worse:.0f} % of {r.size} cells"
        better_beyond = float(np.mean(r < 1 / band.tunings)) if has_band else 0.0
        if has_band:
            worse_beyond = float(np.mean(r > band.tunings))
            ours += (
                f" (beyond the seed band {band.tunings:.2f}× in {100 * worse_beyond:.0f} %, "
                f"below it in {100 * better_beyond:.0f} %)"
            )
        ours += f"; median {interval_text(iv)}"
        if worse >= ALMOST_ALL:
            judged[name] = (ours, REPRODUCED, f"at least {ALMOST_ALL:.0%} of the cells above 1")
        elif _within(iv):
            judged[name] = (
                ours,
                NOT_REPRODUCED,
                f"the median's interval within {SAME_WITHIN}× either way: the same accuracy",
            )
        elif iv["hi"] <= 1.0:
            judged[name] = (ours, NOT_REPRODUCED, "the median's interval ≤ 1")
        elif better_beyond > 1 - ALMOST_ALL:
            judged[name] = (
                ours,
                NOT_REPRODUCED,
                f"DSA-tuned better beyond the seed band in more than {1 - ALMOST_ALL:.0%} of "
                "the cells",
            )
        else:
            judged[name] = (
                ours,
                INCONCLUSIVE,
                f"fewer than {ALMOST_ALL:.0%} above 1, but not better beyond the seed band",
            )
    return _combined(claim, paper, judged, "all")


def tuning_can_hurt_poor_gyros(rows: list[SweepRow], bands: dict[str, SeedBand] | None) -> Claim:
    """(e) With gyro classes 1–2 the DSE-tuned filter can be worse than the untuned one on DSE
    (a claim that such cells exist, in either metric): reproduced where such cells lie beyond
    the seed band and make a larger share of the gyro 1–2 cells than of the others beyond
    chance (the control group: noise and PSO's misses hit both; one-sided Fisher exact test,
    p < ``FISHER_ALPHA``), partly where they exist beyond the band but not distinguishably
    more often than with gyro 3–8 (or there are no such cells to compare)."""
    claim = "(e) with gyro classes 1–2, DSE-tuned can be worse than untuned on DSE"
    paper = (
        "“the DSE optimized odometry with yaw rate sensors no.1 and 2 are even worse than the "
        "unoptimized odometry (in Fig. 19)”"
    )
    judged = {}
    for key, name in METRICS.items():
        band = None if bands is None else bands[key]
        has_band = band is not None and np.isfinite(band.untuned)
        limit = band.untuned if has_band else 1.0
        poor = np.asarray(
            _ratios(rows, Tuning.DSE, Tuning.NONE, Dataset.DSE, lambda w, s, g: g <= 2, key)
        )
        good = np.asarray(
            _ratios(rows, Tuning.DSE, Tuning.NONE, Dataset.DSE, lambda w, s, g: g > 2, key)
        )
        if poor.size == 0:
            return Claim(claim, paper, "no cells with gyro class 1–2", INCONCLUSIVE, "no data")
        n_poor, n_good = int(np.sum(poor > limit)), int(np.sum(good > limit))
        ours = (
            f"DSE-tuned worse than untuned in {int(np.sum(poor > 1))} of {poor.size} cells with "
            f"gyro 1–2, {int(np.sum(good > 1))} of {good.size} with gyro 3–8"
        )
        p = float("nan")
        if has_band:
            ours += f"; beyond the seed band {limit:.2f}×: {n_poor} and {n_good}"
            if good.size and n_poor + n_good:
                _, p = fisher_exact(
                    [[n_poor, poor.size - n_poor], [n_good, good.size - n_good]],
                    alternative="greater",
                )
                ours += f" (Fisher p = {p:.2g})"
        else:
            ours += "; no seed band yet"
        ours += f"; the largest DSE-tuned / untuned with gyro 1–2: {poor.max():.3g}"
        if not np.any(poor > 1):
            judged[name] = (
                ours,
                NOT_REPRODUCED,
                "tuning helps in every cell with gyro 1–2 (the tuner scores Table 1's σ's "
                "among its first points, PSO, CMA-ES and random search alike, so a tuning never "
                "ends worse than untuned on its own tuning noise; only the held-out validation "
                "noise could make it so)",
            )
        elif not has_band:
            judged[name] = (ours, INCONCLUSIVE, "such cells exist; no seed band to weigh them")
        elif n_poor and p < FISHER_ALPHA:
            judged[name] = (ours, REPRODUCED, "beyond the seed band, more often than gyro 3–8")
        elif n_poor:
            judged[name] = (
                ours,
                PARTLY,
                "beyond the seed band, but not more often than with gyro 3–8 beyond chance"
                if good.size
                else "beyond the seed band; no gyro 3–8 cells to compare",
            )
        else:
            judged[name] = (ours, INCONCLUSIVE, "such cells exist, but within the seed band")
    return _combined(claim, paper, judged, "any")


def steering_share(rows: list[SweepRow]) -> Claim:
    """The steering sensor's part (the paper shows it on the x-axis but states nothing): its
    variance share and ``class_effect`` (class 1 over the highest, all else equal), both
    metrics."""
    steers = classes(rows, "steer")
    parts = []
    for key, name in METRICS.items():
        said = []
        for t in (Tuning.NONE, *OPTIMIZED):
            for on in VALIDATED_ON:
                if _has(rows, t, on):
                    s = variance_shares(rows, t, on, key)["steer"]
                    e = class_effect(rows, "steer", t, on, key)
                    said.append(f"{tuning_label(t)} on {on} {100 * s:.0f} %, {e:.3g}×")
        parts.append(f"{name}: " + ", ".join(said))
    ours = (
        f"variance share and S{steers[0]}/S{steers[-1]} at the same wheel and gyro classes "
        "(median): " + "; ".join(parts)
    )
    if len(steers) < 2:
        ours = "one steering class in the grid"
    return Claim(
        "the steering angle sensor's share",
        "not stated (the x-axis of Fig. 18/19)",
        ours,
        "—",
        "no claim to check; for the record",
    )


def paper_findings(
    rows: list[SweepRow], bands: dict[str, SeedBand] | None, complete: bool = True
) -> list[Claim]:
    """Findings (a)–(e) and the steering share (``bands``: the seed band of each metric of
    ``METRICS``); ``complete`` False (a partial run) turns every verdict into *pending*, the
    numbers and the verdict they give so far stay for a first look."""
    check_rows(rows)
    found = [
        gyro_dominates(rows),
        wheel_stops_mattering(rows),
        dse_as_good_on_dsa(rows),
        dsa_worse_on_dse(rows, bands),
        tuning_can_hurt_poor_gyros(rows, bands),
        steering_share(rows),
    ]
    if complete:
        return found
    return [
        replace(c, verdict=PENDING, reason=f"a partial run; so far {c.verdict}: {c.reason}")
        for c in found
    ]


# paired ratios whose cells stand out beyond the seed band: (numerator tuning, denominator
# tuning, validated on, which band factor)
STAND_OUT = (
    (Tuning.DSA, Tuning.DSE, Dataset.DSE, "tunings"),  # (d): DSA's σ's on DSE
    (Tuning.DSE, Tuning.DSA, Dataset.DSA, "tunings"),  # (c): DSE's σ's on DSA, as proposed
    (Tuning.DSE, Tuning.NONE, Dataset.DSE, "untuned"),  # (e): tuning worse than none on its own
    (Tuning.DSA, Tuning.NONE, Dataset.DSA, "untuned"),
)


def _stand_out_pairs(rows: list[SweepRow], band: SeedBand):
    """Every paired ratio ``standing_out`` weighs: (a, b, on, its band, cell, e_rp(a) / e_rp(b))
    for the kinds of ``STAND_OUT`` whose band is measured and the cells with both."""
    table = index(rows)
    for a, b, on, kind in STAND_OUT:
        limit = getattr(band, kind)
        if not np.isfinite(limit):
            continue
        for cell in cells(rows):
            ra, rb = table.get((*cell, a, on)), table.get((*cell, b, on))
            if ra is not None and rb is not None:
                yield a, b, on, limit, cell, ra.e_rp / rb.e_rp


# A band is how far a second seed moves a number (the 90th percentile of |log(b / a)|): the
# spread of a difference of two seeds' values, √2 that of one value. Noise normal in log with
# one value's σ = log(band) / (1.645 √2) puts a paired ratio whose true value is m beyond
# the band with probability P(Z > (log band − log m) / σ): 1 % at m = 1.
Z90 = 1.6448536269514722  # the two-sided 90 % point of the normal


def chance_beyond(rows: list[SweepRow], band: SeedBand | None) -> tuple[int, float]:
    """(how many paired ratios ``standing_out`` weighs, how many of them seed noise alone
    would put beyond their band) where each kind's cells share its median ratio as their true
    value (the systematic difference between two tunings is not a per-cell finding)."""
    if band is None:
        return 0, 0.0
    groups: dict[tuple, tuple[float, list[float]]] = {}
    for a, b, on, limit, _, ratio in _stand_out_pairs(rows, band):
        groups.setdefault((a, b, on), (limit, []))[1].append(ratio)
    n, expected = 0, 0.0
    for limit, r in groups.values():
        sigma = math.log10(limit) / (Z90 * math.sqrt(2.0))
        m = float(np.median(np.log10(r)))
        n += len(r)
        expected += len(r) * float(norm.sf((math.log10(limit) - m) / sigma))
    return n, expected


def standing_out(
    rows: list[SweepRow], band: SeedBand | None, tasks: Path, seed: int, reps: int
) -> list[dict]:
    """The cells whose paired ratio e_rp(a) / e_rp(b) on a dataset exceeds its seed band
    (``STAND_OUT``; DSA-tuned / untuned is weighed by the DSE-tuned / untuned band, the only
    one measured), the furthest beyond first, each with the ``odobench attribute`` command
    that traces it (σ's swapped one at a time on the cell's validation noise; ``tasks``: the
    grid's task folder, whose files hold the σ's; ``seed``: the grid's sweep seed; ``reps``:
    its repetitions, those of the cells' validations)."""
    if band is None:
        return []
    out = []
    for a, b, on, limit, cell, ratio in _stand_out_pairs(rows, band):
        if ratio <= limit:
            continue
        sigmas, against = (
            str(tasks / f"{task_name(cell, t)}.json") if t != Tuning.NONE else "table1"
            for t in (a, b)
        )
        validation_seed = cell_seed(seed, cell)
        out.append(
            {
                "cell": cell_name(cell),
                "ratio": f"{tuning_label(a)} / {tuning_label(b)} on {on}",
                "tuned_on": a,
                "against": b,
                "validated_on": on,
                "value": ratio,
                "band": limit,
                "sigmas": sigmas,
                "against_sigmas": against,
                "seed": validation_seed,
                "trace": f"odobench attribute --sensors {cell_name(cell)} --sigmas "
                f"{sigmas} --against {against} --dataset {on} --seed {validation_seed} "
                f"--reps {reps}",
            }
        )
    return sorted(out, key=lambda r: -r["value"] / r["band"])


def cheapest(
    rows: list[SweepRow], target: float, tuned_on: Tuning = Tuning.DSE, on: Dataset = Dataset.DSA
) -> list[Cell]:
    """The class combinations that reach e_r,p ≤ ``target`` after tuning on ``tuned_on``
    (validated on ``on``) and that no other reaching combination undercuts: none with every
    class ≤ and one < (the Pareto-minimal ones; without prices, "cheaper" means a lower class
    of some sensor and no higher one)."""
    table = index(rows)
    reach = [
        c
        for c in cells(rows)
        if (*c, tuned_on, on) in table and table[(*c, tuned_on, on)].e_rp <= target
    ]
    return [
        c
        for c in reach
        if not any(o != c and all(x <= y for x, y in zip(o, c, strict=True)) for o in reach)
    ]


def missed_above(
    rows: list[SweepRow], target: float, tuned_on: Tuning = Tuning.DSE, on: Dataset = Dataset.DSA
) -> tuple[int, int]:
    """How many class combinations have every class ≥ one that reaches e_r,p ≤ ``target``
    (so ≥ one of ``cheapest``'s), and how many of those miss it: a higher class need not
    help a tuned filter (its own tuning noise and seed), so the list is not a floor."""
    table = index(rows)
    if not _has(rows, tuned_on, on):
        return 0, 0
    tuned = [c for c in cells(rows) if (*c, tuned_on, on) in table]
    found = cheapest(rows, target, tuned_on, on)
    above = [c for c in tuned if any(all(x >= y for x, y in zip(c, f, strict=True)) for f in found)]
    missed = [c for c in above if table[(*c, tuned_on, on)].e_rp > target]
    return len(above), len(missed)


def cheapest_table(rows: list[SweepRow], targets=TARGETS, near: float | None = None) -> str:
    """Markdown: per target accuracy, the Pareto-minimal class combinations, DSE- and
    DSA-tuned, validated on DSA (the parking maneuvers); with ``near`` (the seed band of a
    single e_r,p) a combination that reaches its target by less than that factor is marked
    with *: another seed may miss it."""
    table = index(rows)
    lines = [
        "| target e_r,p | DSE-tuned, on DSA | DSA-tuned, on DSA |",
        "| --- | --- | --- |",
    ]
    for target in targets:
        cols = []
        for tuned in OPTIMIZED:
            found = (
                cheapest(rows, target, tuned, Dataset.DSA)
                if _has(rows, tuned, Dataset.DSA)
                else None
            )
            if found is None:
                cols.append("not run")
                continue
            names = [
                cell_name(c)
                + ("*" if near and table[(*c, tuned, Dataset.DSA)].e_rp * near > target else "")
                for c in found
            ]
            cols.append(", ".join(names) or "none reaches it")
        lines.append(f"| {100 * target:g} % | {cols[0]} | {cols[1]} |")
    return "\n".join(lines)


def shares_table(rows: list[SweepRow]) -> str:
    """Markdown: the variance shares of log e_r,p and log e_r,θ per tuning and validation."""
    lines = [
        "| tuning | validated on | metric | wheel | steering | gyro | rest |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for t in (Tuning.NONE, *OPTIMIZED):
        for on in VALIDATED_ON:
            if not _has(rows, t, on):
                continue
            for key, name in METRICS.items():
                s = variance_shares(rows, t, on, key)
                known = [s[f] for f in FACTORS if np.isfinite(s[f])]
                lines.append(
                    f"| {tuning_label(t)} | {on} | {name} | "
                    + " | ".join(
                        f"{100 * s[f]:.0f} %" if np.isfinite(s[f]) else "— (one class)"
                        for f in FACTORS
                    )
                    + f" | {100 * (1 - sum(known)):.0f} % |"
                )
    return "\n".join(lines)


def class_map_figure(
    rows: list[SweepRow], path: Path, tuned_on: Tuning = Tuning.DSE, on: Dataset = Dataset.DSA
):
    """Which classes reach which accuracy: per steering class, e_r,p (log colour scale) over
    wheel × gyro class after tuning on ``tuned_on``, validated on ``on``; each cell marked
    with the finest target it reaches (●: 0.1 %, ◐: 0.3 %, ○: 1 %). None if no such rows."""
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
            values[steers.index(st), wheels.index(w), gyros.index(g)] = np.log10(row.e_rp)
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
    bar.set_label("log10 e_r,p (m/m), lower is better")
    blank = ", blank: not run" if np.isnan(values).any() else ""
    fig.suptitle(
        f"{tuned_on}-tuned, validated on {on}: ● e_r,p ≤ 0.1 %, ◐ ≤ 0.3 %, ○ ≤ 1 %{blank}",
        fontsize=10,
    )
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def _standing_out_section(
    entries: list[dict], traced: list[dict], compared: int, by_chance: float
) -> list[str]:
    """report.md's cells beyond the seed band: how many (against how many noise alone would
    put there), which σ explains them, the furthest."""
    explained = Counter(t["best"]["sigma"] for t in traced if t["best"]["within_band"])
    alone = sum(explained.values())
    lines = [
        "## Cells beyond the seed band",
        "",
        f"{len(entries)} of {compared} paired ratios of a cell exceed their seed band; seed "
        f"noise alone would put ≈ {by_chance:.1f} there, were every cell's true ratio its "
        "kind's median and the noise normal in log (a band is how far a second seed moves a "
        "ratio, √2 the spread of one value: at a true ratio of 1, 1 % lie beyond). The "
        "excess is cells that differ from the rest. Each is traced by "
        "giving the worse tuning the other's value of one σ at a time, on the cell's "
        "validation noise (`odobench attribute`; kept in attributions/): in "
        f"{alone} of {len(traced)} one σ alone brings it within the band of the other — "
        + (", ".join(f"{name} in {n}" for name, n in explained.most_common()) or "none")
        + f"; in {len(traced) - alone} no single σ does (a combination). The "
        f"{min(len(entries), SHOWN_OUTLIERS)} furthest beyond the band (run the commands in "
        "this folder; every one in sensitivity.json):",
        "",
        "| cell | ratio | value | band | the σ whose swap helps most: e_r,p before → after "
        "the swap (the other tuning's) | test case most worse: mean end position error "
        "against the other tuning's | trace it with |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for o, t in list(zip(entries, traced, strict=True))[:SHOWN_OUTLIERS]:
        best, worst = t["best"], t["worst_case"]
        lines.append(
            f"| {o['cell']} | {o['ratio']} | {o['value']:.3g} | {o['band']:.3g}× | "
            f"{best['sigma']}: {t['e_rp']:.3g} → {best['e_rp']:.3g} (other: "
            f"{t['e_rp_reference']:.3g}){'' if best['within_band'] else ', not within the band'}"
            f" | {worst['case']}: {100 * worst['end_pos_mean_m']:.3g} cm against "
            f"{100 * worst['end_pos_mean_m_reference']:.3g} cm | `{o['trace']}` |"
        )
    return [*lines, ""]


@dataclass(frozen=True)
class SweepSummary:
    """What the report says of one of the study's sweeps: its settings, how many of its
    tasks are done, the tuning wall time summed over them (s) and, for the grid, where its
    task files lie as seen from the report's folder (the trace commands name them)."""

    seed: int
    reps: int
    particles: int
    iterations: int
    optimizer: str
    tune_on: tuple[Tuning, ...]
    cells: tuple[Cell, ...]
    tasks: int
    tasks_done: int
    tuning_wall_s: float
    tasks_path: Path
    validation_reps: int  # the validations' repetitions (the probes and traces use them too)


@dataclass(frozen=True)
class SensitivityData:
    """Everything the sensitivity report renders, as the study gathered it: the grid's rows
    and its task results (their σ's), the subset's rows at the second seed, the runs'
    history, the provenance (command, code, versions, machine), the probes' records
    (``studies.probes``: common scale, matched steering) and the traces of the cells beyond
    the seed band (``attribution_key`` -> record); ``tyre_radius`` in m."""

    grid: SweepSummary
    subset: SweepSummary
    rows: list[SweepRow]
    seed_rows: list[SweepRow]
    grid_results: list[TaskResult]
    runs: list[dict]
    provenance: dict
    common_scale: list[dict]
    matched_steering: list[dict]
    traces: dict[str, dict]
    tyre_radius: float

    @property
    def base_rows(self) -> list[SweepRow]:
        """The grid's rows of the subset's cells (the first seed of the seed band)."""
        keep = set(self.subset.cells)
        return [r for r in self.rows if r.cell in keep]


def seed_bands(base_rows: list[SweepRow], seed_rows: list[SweepRow]) -> dict | None:
    """The seed band of each metric of ``METRICS``, or None without rows of both seeds."""
    if not (base_rows and seed_rows):
        return None
    return {key: seed_band(base_rows, seed_rows, key) for key in METRICS}


def trace_key(entry: dict) -> str:
    """The name of a ``standing_out`` entry's trace (its file stem in attributions/)."""
    return f"{entry['cell']}.{entry['tuned_on']}-over-{entry['against']}.on-{entry['validated_on']}"


def explained(entry: dict, record: dict) -> dict:
    """A trace with the σ whose swap alone comes closest to the other tuning's e_rp
    (``best``: name, e_rp, and whether it lands within the entry's seed band of it) and the
    test case that carries most of the difference (``worst_case``)."""
    name, value = min(record["swapped"].items(), key=lambda kv: kv[1])
    return {
        **record,
        "best": {
            "sigma": name,
            "e_rp": value,
            "within_band": value <= entry["band"] * record["e_rp_reference"],
        },
        "worst_case": record["cases"][0],
    }


def write_publication(out: Path, data: SensitivityData) -> dict:
    """From the study's data write the results under ``out`` (see ``odobench sensitivity``):
    results.csv, seed_variation.csv, the figures, sensitivity.json and report.md; return what
    sensitivity.json holds. Runs no filter."""
    out.mkdir(parents=True, exist_ok=True)
    rows, seed_rows, base_rows = data.rows, data.seed_rows, data.base_rows
    check_rows(rows)
    check_rows(seed_rows)
    bands = seed_bands(base_rows, seed_rows)
    band = None if bands is None else bands["e_rp"]  # the cells beyond it are e_r,p's
    compared, by_chance = chance_beyond(rows, band)
    progress = {
        "grid_tasks": data.grid.tasks,
        "grid_tasks_done": data.grid.tasks_done,
        "subset_tasks": data.subset.tasks,
        "subset_tasks_done": data.subset.tasks_done,
    }
    done = data.grid.tasks_done == data.grid.tasks and data.subset.tasks_done == data.subset.tasks
    findings = paper_findings(rows, bands, complete=done) if rows else []
    table = index(rows)
    complete_cells = [
        c
        for c in cells(rows)
        if all((*c, t, on) in table for t in (Tuning.NONE, *OPTIMIZED) for on in VALIDATED_ON)
    ]
    runs = data.runs
    wall = {
        "runs_s": sum(r["wall_s"] for r in runs if r.get("wall_s") is not None),
        "runs_without_wall_time": sum(r.get("wall_s") is None for r in runs),
        "runs": len(runs),
        "tuning_summed_over_tasks_s": round(data.grid.tuning_wall_s + data.subset.tuning_wall_s, 1),
    }
    write_rows(out / "results.csv", rows)
    write_rows(
        out / "seed_variation.csv",
        [*base_rows, *seed_rows],
        seed=[data.grid.seed] * len(base_rows) + [data.subset.seed] * len(seed_rows),
    )
    figures = sweep_figures(rows, out) if rows else []
    class_map = class_map_figure(rows, out / "classes_DSA.png") if rows else None
    subset = data.subset
    wheels, steers = sorted({c[0] for c in subset.cells}), sorted({c[1] for c in subset.cells})
    entries = standing_out(
        rows, band, data.grid.tasks_path, data.grid.seed, data.grid.validation_reps
    )
    result = {
        **{k: data.provenance[k] for k in ("command", "code", "versions", "machine")},
        "budget": _spec_text(data.grid),
        "progress": progress,
        "complete_cells": len(complete_cells),
        "wall": wall,
        "seed_band": None if band is None else band.to_json(),
        "seed_band_e_rtheta": None if bands is None else bands["e_rtheta_deg_per_m"].to_json(),
        "seed_band_cells": f"W{wheels[0]}-S{steers[0]}, every gyro class"
        if len(wheels) == len(steers) == 1
        else ", ".join(cell_name(c) for c in sorted(subset.cells)),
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
        "standing_out": entries,
        # how many ratios were weighed, how many noise alone would put beyond the band
        "standing_out_compared": compared,
        "standing_out_by_chance": round(by_chance, 2),
        # what one class better buys on DSA: tuning -> steps of every sensor
        "class_steps": {t: class_steps(rows, t, Dataset.DSA) for t in (Tuning.NONE, *OPTIMIZED)},
        # target e_rp -> "DSE-tuned on DSA" -> [combinations at or above a listed one, of
        # them missing the target]
        "missed_above": {
            f"{t:g}": {
                f"{tuning_label(tuned)} on DSA": list(missed_above(rows, t, tuned, Dataset.DSA))
                for tuned in OPTIMIZED
            }
            for t in TARGETS
        },
        "cheapest": {  # target e_rp -> "DSE-tuned on DSA" -> cells; None: no such rows yet
            f"{t:g}": {
                f"{tuning_label(tuned)} on DSA": [
                    cell_name(c) for c in cheapest(rows, t, tuned, Dataset.DSA)
                ]
                if _has(rows, tuned, Dataset.DSA)
                else None
                for tuned in OPTIMIZED
            }
            for t in TARGETS
        },
    }
    sigma_table = tuned_sigmas(data.grid_results, data.tyre_radius)
    result["matched_steering"] = matched_summary(data.matched_steering, rows)
    result["tuned_sigmas"] = sigma_table
    result["consistency"] = consistency_medians(rows)
    result["common_scale"] = scale_summary(data.common_scale, rows)
    tuning_figures = [
        tuned_sigmas_figure(sigma_table, out / "tuned_sigmas.png"),
        common_scale_figure(result["common_scale"], out / "common_scale.png"),
    ]
    traced = [explained(e, data.traces[trace_key(e)]) for e in entries]
    result["explanations"] = [
        {k: t[k] for k in ("cell", "ratio", "e_rp", "e_rp_reference", "swapped", "best")}
        | {"worst_case": t["worst_case"]}
        for t in traced
    ]
    write_json_atomic(out / "sensitivity.json", result)
    write_text_atomic(
        out / "report.md", _report(result, rows, findings, figures, class_map, tuning_figures)
    )
    return result


TERMS = [
    "## Terms",
    "",
    "- A cell `W<w>-S<s>-G<g>`: the classes of the wheel speed sensor (pulses per revolution, "
    "Fig. 8: 96, 240, 480, 960, 3840), the steering angle sensor (Table 3) and the gyro "
    "(Table 4); a higher class is a better sensor.",
    "- e_r,p = S_P95 / L_max² (eq. 4, m/m): the area under the 95th percentile of the position "
    "error over the distance travelled, over the longest test case's distance squared (a P95 "
    "error growing as c · distance up to L_max gives c / 2); e_r,θ alike for the orientation "
    "(°/m). A target of 0.1 % is e_r,p ≤ 0.001.",
    "- DSA: the 35 parking maneuvers; DSE: the efficient maneuver's segments. Untuned: Table "
    "1's σ's for every cell; DSE- / DSA-tuned: PSO on that set. Every number is a validation "
    "on held-out noise.",
    "- A paired ratio: two tunings of one cell scored on the cell's same validation noise.",
    "- The seed band: the factor within which 90 % of the values (or paired ratios) move when "
    "the sweep seed changes (each cell's tuning noise, swarm and validation noise with it).",
    "- NIS: the normalized innovation squared per step (χ² expectation 9: four wheel speeds, "
    "the yaw rate, four steering angles); NEES: the normalized estimation error squared of "
    "(v, ω, β) against the truth (expectation 3).",
    "",
]


def _factor(v: float | None) -> str:
    """A band's factor, or — where it has no ratios yet."""
    return "—" if v is None else f"{v:.3g}×"


def _ranks_from_top(n: int) -> str:
    """Where numpy's (linear) 90th percentile of n values lies, counted from the largest."""
    if n < 2:
        return "at its only value" if n == 1 else "nowhere: no ratios"
    k = 0.1 * (n - 1)  # places below the largest
    lo, hi = math.floor(k) + 1, math.ceil(k) + 1
    if lo == hi:
        return f"at the {_largest(lo)}"
    return f"between the {_largest(lo)} and the {_largest(hi)}"


def _largest(k: int) -> str:
    """'largest', '2nd largest', … (k ≥ 1)."""
    if k == 1:
        return "largest"
    suffix = "th" if 10 <= k % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(k % 10, "th")
    return f"{k}{suffix} largest"


def _report(
    result: dict, rows, findings, figures, class_map: Path | None, tuning_figures=()
) -> str:
    p, w = result["progress"], result["wall"]
    partial = p["grid_tasks_done"] < p["grid_tasks"] or p["subset_tasks_done"] < p["subset_tasks"]
    band, theta = result["seed_band"], result["seed_band_e_rtheta"]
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
        f"{w['runs']} runs"
        + (
            f" ({w['runs_without_wall_time']} cut short or under way, unrecorded)"
            if w["runs_without_wall_time"]
            else ""
        )
        + f" (tuning summed over tasks: {w['tuning_summed_over_tasks_s'] / 3600:.2f} h).",
        "",
    ]
    failing = [r for r in rows if r.lost_share > 0 or r.diverged_share > 0]
    lines += [
        f"Filters lost or diverged in validation: in {len(failing)} of {len(rows)} rows"
        + (
            f" (at most {100 * max(r.lost_share for r in failing):.2g} % lost, "
            f"{100 * max(r.diverged_share for r in failing):.2g} % diverged)."
            if failing
            else "."
        ),
        "",
    ]
    if partial:
        lines += [
            "**Partial run: every number below is from the cells done so far and will change.**",
            "",
        ]
    lines += TERMS
    if band is not None:
        lines += [
            "## Seed band",
            "",
            f"A second seed on the subset's cells ({result['seed_band_cells']}) moves (90 % of "
            f"the ratios within): a single e_r,p by {_factor(band['single'])} "
            f"({band['n_single']} rows), the paired ratio DSA-tuned / DSE-tuned of a cell by "
            f"{_factor(band['tunings'])} ({band['n_tunings']}), DSE-tuned / untuned by "
            f"{_factor(band['untuned'])} ({band['n_untuned']}); e_r,θ by "
            f"{_factor(theta['single'])}, {_factor(theta['tunings'])} and "
            f"{_factor(theta['untuned'])}. A cell's difference inside its factor is not a "
            "finding. The band is measured at the subset's wheel and steering classes only, and "
            f"each factor rests on its n ratios: of {band['n_tunings']}, the 90th percentile "
            f"lies {_ranks_from_top(band['n_tunings'])}.",
            "",
        ]
    lines += ["## The paper's findings and ours", "", claims_table(findings), ""]
    if result["standing_out"]:
        lines += _standing_out_section(
            result["standing_out"],
            result["explanations"],
            result["standing_out_compared"],
            result["standing_out_by_chance"],
        )
    lines += [
        "## What explains the errors",
        "",
        "The share of the variance of log10 e_r,p (and of log10 e_r,θ) over the cells that "
        "each sensor's class explains alone (its main effect: the spread of the class means); "
        "the rest is their interactions and the cells' seed noise:",
        "",
        shares_table(rows),
        "",
    ]
    lines += tuned_sigmas_section(
        result.get("tuned_sigmas", []),
        result.get("consistency", []),
        result.get("common_scale", []),
        tuning_figures,
        result.get("matched_steering"),
    )
    lines += [
        "## What one class better buys",
        "",
        "e_r,p on DSA (the parking maneuvers) with a sensor's class over that with the next "
        "class up, all else equal: the median over the cells paired by the other two sensors' "
        "classes [90 % bootstrap interval of the median]; 2 means one class better halves the "
        "error, 1 that it buys nothing. Untuned, every steering class is weighed with "
        "Table 1's one σ_steer (see What the tuning chose), which is why untuned wheel steps "
        "can lie below 1:",
        "",
        class_steps_table(rows),
        "",
        "## Which sensors reach a target",
        "",
        "The class combinations that reach each e_r,p on DSA (the parking maneuvers) after "
        "tuning and that no other reaching combination undercuts (lower or equal classes "
        "throughout):",
        "",
        cheapest_table(rows, near=None if band is None else band["single"]),
        "",
        "A combination with every class at or above a listed one need not reach the target "
        "itself (a tuning's noise and seed; each cell has one): "
        + "; ".join(
            f"{tuning_label(tuned)}: "
            + ", ".join(
                f"{100 * t:g} % {m} of {n}"
                for t in TARGETS
                for n, m in [missed_above(rows, t, tuned, Dataset.DSA)]
            )
            for tuned in OPTIMIZED
            if _has(rows, tuned, Dataset.DSA)
        )
        + " miss it.",
        "",
    ]
    if band is not None:
        lines += [
            f"Each cell has one seed: one within {band['single']:.3g}× of a target (the seed "
            "band of a single e_r,p; marked *) may land on the other side of it with another "
            "seed.",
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


def _spec_text(spec: SweepSummary) -> str:
    validation = (
        f", {spec.validation_reps} repetitions" if spec.validation_reps != spec.reps else ""
    )
    return (
        f"{spec.optimizer} {spec.particles} particles × {spec.iterations} iterations × "
        f"{spec.reps} repetitions, tuned on {' and '.join(spec.tune_on)}, validated on DSA and "
        f"DSE with held-out noise{validation} (each cell its own seed, from sweep seed {spec.seed})"
    )
