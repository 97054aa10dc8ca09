"""The paper's claims against a comparison's intervals: verdicts from known intervals."""

import pytest

from odobench.optimize.report.claims import (
    INCONCLUSIVE,
    NOT_REPRODUCED,
    NOT_TESTABLE,
    REPRODUCED,
    claims,
    claims_table,
    in_claim_range,
)
from odobench.sim.sensors.config import SensorConfig


def interval(median, lo, hi):
    return {"median": median, "lo": lo, "hi": hi}


def entry(ratio_dsa, ratio_dse, steps=None):
    steps = steps or interval(0.38, 0.37, 0.39)
    row = {
        "end_pos_mean_m": interval(0.01, 0.008, 0.012),
        "end_yaw_mean_deg": interval(0.02, 0.01, 0.03),
    }
    return {
        "paired": {
            "DSA": {"ratio": ratio_dsa, "within_20pct_share": 0.8},
            "DSE": {"ratio": ratio_dse, "within_20pct_share": 1.0},
        },
        "effort_ratio_DSE_to_DSA": {"filter_steps": steps, "wall_s": steps},
        "validation": {"DSA": {"DSE-tuned": row}},
    }


SAMPLES = {"DSE": 38, "DSA": 100}


@pytest.mark.parametrize(
    ("ratio", "verdict"),
    [
        (interval(1.05, 0.95, 1.15), REPRODUCED),
        (interval(1.5, 1.3, 1.9), NOT_REPRODUCED),
        (interval(1.1, 0.9, 1.4), INCONCLUSIVE),
    ],
)
def test_dse_tuned_as_good_on_dsa_follows_the_ratio_interval(ratio, verdict):
    rows = claims(entry(ratio, interval(0.5, 0.4, 0.6)), SensorConfig.parse("real-um7"), 5, SAMPLES)
    assert rows[0].verdict == verdict
    assert rows[1].verdict == REPRODUCED  # DSA-tuned worse on DSE: the whole interval < 1


def test_outside_the_claims_sensor_classes_the_first_claim_is_not_tested():
    assert in_claim_range(SensorConfig.parse("real-um7"))  # the paper's YRS 4
    assert not in_claim_range(SensorConfig.parse("real-bno055"))  # "comparable to No. 3"
    assert in_claim_range(SensorConfig.parse("W2-S1-G4"))
    assert not in_claim_range(SensorConfig.parse("W1-S5-G8"))  # wheel class 1
    assert not in_claim_range(SensorConfig.parse("W5-S5-G3"))  # gyro class 3
    rows = claims(
        entry(interval(1.0, 0.9, 1.1), interval(1.1, 1.02, 1.3)),
        SensorConfig.parse("W5-S5-G3"),
        5,
        SAMPLES,
    )
    assert rows[0].verdict == NOT_TESTABLE
    assert rows[1].verdict == NOT_REPRODUCED
    assert rows[3].verdict == NOT_TESTABLE  # the real vehicle's end errors


def test_the_effort_claim_is_the_data_size_ratio():
    base = entry(interval(1, 0.9, 1.1), interval(0.5, 0.4, 0.6))
    assert claims(base, SensorConfig.parse("real-um7"), 5, SAMPLES)[2].verdict == REPRODUCED
    most = entry(interval(1, 0.9, 1.1), interval(0.5, 0.4, 0.6), steps=interval(0.7, 0.69, 0.71))
    row = claims(most, SensorConfig.parse("real-um7"), 5, {"DSE": 70, "DSA": 100})[2]
    assert row.verdict == NOT_REPRODUCED and "30 %" in row.reason and "70 against 100" in row.reason
    table = claims_table(claims(base, SensorConfig.parse("real-um7"), 5, SAMPLES))
    assert table.count("\n") == 5 and "**reproduced**" in table


def test_a_tie_on_dse_is_no_advantage_and_an_effort_interval_across_the_band_is_open():
    tie = entry(interval(1, 0.9, 1.1), interval(1.0, 1.0, 1.0), steps=interval(0.5, 0.45, 0.55))
    rows = claims(tie, SensorConfig.parse("real-um7"), 5, SAMPLES)
    assert rows[1].verdict == NOT_REPRODUCED  # all ratios exactly 1: DSA-tuned not worse
    assert rows[2].verdict == INCONCLUSIVE  # a saving of 45–55 % straddles the 50 % edge
