"""Statistics over seeds: a median with its bootstrap interval, and paired ratios.

A claim about a configuration is a set of independent runs (seeds: a tuning seed and noise
streams each), summarized by the median and a percentile-bootstrap interval of the median.
Two configurations are compared *paired*: on the same seed's validation noise, so the noise
the two share cancels in their ratio.
"""

from dataclasses import dataclass

import numpy as np

from odobench.errors import OdobenchError

CONFIDENCE = 0.90
RESAMPLES = 9999
BOOT_SEED = 20261212  # the bootstrap's own resampling stream, fixed: same inputs, same interval


@dataclass(frozen=True)
class Interval:
    """median of the values and the ``CONFIDENCE`` percentile-bootstrap interval [lo, hi]."""

    median: float
    lo: float
    hi: float

    def to_json(self) -> dict:
        return {"median": self.median, "lo": self.lo, "hi": self.hi}


def median_interval(values) -> Interval:
    """Median of ``values`` (n,) over seeds, with its bootstrap interval; one value gives a
    zero-width interval (said so where it is shown), NaN or inf is refused."""
    x = np.asarray(values, dtype=float).ravel()
    if x.size == 0:
        raise OdobenchError("median_interval: no values")
    if not np.all(np.isfinite(x)):
        raise OdobenchError(f"median_interval: non-finite value among {x.tolist()}")
    m = float(np.median(x))
    if x.size == 1 or np.ptp(x) == 0:
        return Interval(m, m, m)
    from scipy.stats import bootstrap  # scipy.stats takes most of a second to import

    res = bootstrap(
        (x,),
        np.median,
        confidence_level=CONFIDENCE,
        n_resamples=RESAMPLES,
        method="percentile",
        rng=np.random.default_rng(BOOT_SEED),
    )
    ci = res.confidence_interval
    return Interval(m, float(min(ci.low, m)), float(max(ci.high, m)))


@dataclass(frozen=True)
class Paired:
    """Per-seed ratios a_k / b_k of two configurations on the same noise: their median and
    interval, and the share of seeds with a within ``tolerance`` of b (|a/b − 1| ≤ tolerance,
    or a better than b)."""

    ratio: Interval
    within_share: float
    ratios: tuple[float, ...]

    def to_json(self) -> dict:
        return {
            "ratio": self.ratio.to_json(),
            "within_20pct_share": self.within_share,
            "ratios": list(self.ratios),
        }


def paired_ratio(a, b, tolerance: float = 0.2) -> Paired:
    """a, b (n,): a criterion of two configurations on the same n seeds (b > 0)."""
    a, b = np.asarray(a, dtype=float).ravel(), np.asarray(b, dtype=float).ravel()
    if a.shape != b.shape:
        raise OdobenchError(f"paired_ratio: {a.size} values against {b.size}")
    if not np.all(b > 0):
        raise OdobenchError("paired_ratio: the reference values must be > 0")
    r = a / b
    return Paired(median_interval(r), float(np.mean(r <= 1.0 + tolerance)), tuple(r.tolist()))


QUANTILE = 95.0  # the p95 of end errors, as in the criteria
REP_RESAMPLES = 2000


@dataclass(frozen=True)
class Estimate:
    """A statistic's value over all series and its bootstrap interval [lo, hi]."""

    value: float
    lo: float
    hi: float

    def to_json(self) -> dict:
        return {"value": self.value, "lo": self.lo, "hi": self.hi}


def repetition_intervals(values) -> dict[str, Estimate]:
    """Mean, median and p95 of end errors ``values`` (cases, reps) over all series, each with
    the ``CONFIDENCE`` percentile-bootstrap interval over *repetitions*: the noise draws are
    the independent units (a repetition is resampled with all its cases), the cases are the
    fixed test set. One repetition gives zero-width intervals. Nominal 90 %; with 8
    repetitions of 35 cases the interval of a lognormal mean covers it ~82 % of the time
    (tests/optimize/test_seeds.py): few units make a percentile bootstrap a little narrow."""
    x = np.asarray(values, dtype=float)
    if x.ndim != 2 or x.size == 0:
        raise OdobenchError(f"repetition_intervals: expected (cases, reps) values, got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise OdobenchError("repetition_intervals: non-finite end error")
    stats = {
        "mean": lambda a: a.mean(axis=-1),
        "median": lambda a: np.median(a, axis=-1),
        "p95": lambda a: np.percentile(a, QUANTILE, axis=-1),
    }
    reps = x.shape[1]
    draw = np.random.default_rng(BOOT_SEED).integers(0, reps, size=(REP_RESAMPLES, reps))
    boot = x[:, draw].transpose(1, 0, 2).reshape(REP_RESAMPLES, -1)  # (B, cases · reps)
    alpha = 100 * (1 - CONFIDENCE) / 2
    out = {}
    for name, stat in stats.items():
        value = float(stat(x.ravel()))
        if reps == 1:
            out[name] = Estimate(value, value, value)
            continue
        lo, hi = np.percentile(stat(boot), (alpha, 100 - alpha))
        out[name] = Estimate(value, float(min(lo, value)), float(max(hi, value)))
    return out
