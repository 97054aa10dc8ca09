"""Statistics over seeds: the median's bootstrap interval covers as it should, paired ratios."""

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.optimize.tuning.seeds import median_interval, paired_ratio, repetition_intervals


def test_the_interval_covers_the_true_median_about_90_percent_of_the_time():
    """Lognormal(0, 1) has median 1; 10 seeds per claim, 300 claims."""
    rng = np.random.default_rng(7)
    hits = [median_interval(rng.lognormal(0.0, 1.0, 10)) for _ in range(300)]
    coverage = np.mean([iv.lo <= 1.0 <= iv.hi for iv in hits])
    assert 0.8 <= coverage <= 0.97
    assert all(iv.lo <= iv.median <= iv.hi for iv in hits)


def test_five_seeds_give_about_their_range():
    """With 5 values the percentile bootstrap of the median spans (nearly) min..max, whose exact
    coverage of the median is 1 − 2 · 0.5⁵ = 93.75 %."""
    iv = median_interval([5.0, 1.0, 3.0, 2.0, 4.0])
    assert iv.median == 3.0
    assert 1.0 <= iv.lo <= 2.0 and 4.0 <= iv.hi <= 5.0


def test_same_values_same_interval_and_degenerate_cases():
    x = [0.3, 0.1, 0.7, 0.2]
    assert median_interval(x) == median_interval(list(x))
    assert median_interval([2.0]).to_json() == {"median": 2.0, "lo": 2.0, "hi": 2.0}
    assert median_interval([4.0, 4.0, 4.0]).lo == 4.0


@pytest.mark.parametrize(("values", "match"), [([], "no values"), ([1.0, np.nan], "non-finite")])
def test_bad_values_are_refused(values, match):
    with pytest.raises(OdobenchError, match=match):
        median_interval(values)


def test_paired_ratio_known_answer():
    p = paired_ratio([1.1, 2.0, 3.0, 0.5], [1.0, 2.0, 2.0, 1.0])
    assert p.ratios == (1.1, 1.0, 1.5, 0.5)
    assert p.within_share == 0.75  # 1.1, 1.0 and 0.5 are within 20 % (or better)
    assert p.ratio.median == pytest.approx(1.05)
    with pytest.raises(OdobenchError, match="reference values"):
        paired_ratio([1.0], [0.0])
    with pytest.raises(OdobenchError, match="2 values against 1"):
        paired_ratio([1.0, 2.0], [1.0])


def test_repetition_intervals_resample_repetitions():
    rng = np.random.default_rng(3)
    truth = np.exp(0.5)  # the mean of lognormal(0, 1)
    runs = [repetition_intervals(rng.lognormal(0.0, 1.0, (35, 8))) for _ in range(50)]
    coverage = np.mean([r["mean"].lo <= truth <= r["mean"].hi for r in runs])
    assert 0.7 <= coverage <= 0.97
    x = np.arange(12.0).reshape(3, 4)
    r = repetition_intervals(x)
    assert r["mean"].value == 5.5 and r["median"].value == 5.5
    assert r["p95"].value == pytest.approx(np.percentile(x, 95))
    assert all(e.lo <= e.value <= e.hi for e in r.values())
    one = repetition_intervals(x[:, :1])
    assert one["mean"].to_json() == {"value": 4.0, "lo": 4.0, "hi": 4.0}
    with pytest.raises(OdobenchError, match="non-finite"):
        repetition_intervals(np.array([[1.0, np.inf]]))
