"""What the tuning chose: tuned σ's by class beside the sensors' own (known tables), the
filters' consistency, and the common-scale probe on real filters (NIS ∝ 1/k², k = 1 the
validation's own numbers)."""

import math

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.estimator.noise import TABLE1, TUNED
from odobench.optimize.report.sweep_report import consistency_medians
from odobench.optimize.report.tuned_sigmas import (
    matched_summary,
    own_sigma,
    scale_summary,
    section,
    tuned_sigmas,
)
from odobench.optimize.studies.probes import matched_steering
from odobench.optimize.tuning.common_scale import probe_scale
from odobench.optimize.tuning.evaluation import Evaluator
from odobench.optimize.tuning.metrics import SCALARS
from odobench.optimize.tuning.results import TaskResult
from odobench.optimize.tuning.sweep_rows import SweepRow
from odobench.sim.drive import default_vehicle
from odobench.sim.sensors.config import SensorConfig

RADIUS, DT = 0.32, 0.01


def row(cell, tuned_on, on, **criteria) -> SweepRow:
    """A sweep row with ``criteria`` (the others 0)."""
    return SweepRow.of(cell, tuned_on, on, dict.fromkeys(SCALARS, 0.0) | criteria)


def task(cell, tuned_on: str, wheel_speed: float) -> TaskResult:
    sigmas = TABLE1.tuned()
    sigmas[TUNED.index("sigma_wheel_speed")] = wheel_speed
    return TaskResult(
        name=f"W{cell[0]}-S{cell[1]}-G{cell[2]}.{tuned_on}",
        cell=cell,
        tuned_on=tuned_on,
        seed=1,
        budget={},
        tuning=None,
        sigmas=sigmas,
        validation={},
    )


def test_own_sigmas_are_the_sensor_specs_sample_sigmas():
    assert own_sigma("sigma_wheel_speed", 1, RADIUS) == pytest.approx(
        2 * math.pi / 96 * RADIUS / DT / math.sqrt(6)
    )
    assert own_sigma("sigma_steer", 3, RADIUS) == pytest.approx(
        math.radians(math.hypot(1.0, 0.1 / math.sqrt(12)))
    )
    assert own_sigma("sigma_yaw_rate", 8, RADIUS) == pytest.approx(
        math.hypot(math.radians(0.05) / 60 / math.sqrt(DT), math.radians(2e-7) / math.sqrt(12))
    )


def test_tuned_sigmas_by_class_with_known_medians():
    results = [
        *(task((1, 2, 3), "DSE", v) for v in (0.1, 0.2, 0.3, 0.4, 0.5)),
        task((5, 2, 3), "DSE", 0.01),
        task((5, 2, 3), "none", TABLE1.sigma_wheel_speed),
    ]
    table = tuned_sigmas(results, RADIUS)
    wheel = [r for r in table if r["sigma"] == "sigma_wheel_speed"]
    assert [r["class"] for r in wheel] == [1, 5]
    w1, w5 = wheel
    assert w1["DSE"] == {"median": 0.3, "p10": pytest.approx(0.14), "p90": 0.46, "cells": 5}
    assert w5["DSE"]["median"] == 0.01 and w1["DSA"] is None  # no DSA-tuned cell
    assert w1["own"] == pytest.approx(40 * w5["own"])  # 96 against 3840 pulses
    assert w1["table1"] == TABLE1.sigma_wheel_speed
    # the other sensors: one class each, its σ as Table 1's
    steer = [r for r in table if r["sigma"] == "sigma_steer"]
    assert len(steer) == 1 and steer[0]["DSE"]["median"] == TABLE1.sigma_steer
    text = "\n".join(section(table, [], [], []))
    assert "wheel speed (class 1 over 5) own 40, DSE-tuned 30." in text


def test_consistency_is_the_median_over_cells():
    rows = [
        row((1, 1, g), "DSE", "DSA", nis_mean=v, nees_mean=2 * v)
        for g, v in ((1, 9.0), (2, 90.0), (3, 900.0), (4, float("nan")))
    ]
    (c,) = consistency_medians(rows)  # a cell without a value is left out
    assert (c["nis_median"], c["nees_median"], c["rows"]) == (90.0, 180.0, 4)


def test_scale_summary_ratios_and_the_closure_with_the_table():
    probes = [
        {
            "cell": cell,
            "tuned_on": "DSE",
            "validated_on": "DSE",
            "scales": [0.1, 1.0, 10.0],
            "e_rp": [1.1 * e, e, 4.0 * e],
            "nis_mean": [100.0 * n, n, n / 100.0],
            "nees_mean": [None, 3.0, 3.0],  # no filter left: None in the kept JSON
            "failed_share": [0.0, 0.0, 0.25],
            "reps": 8,
        }
        for cell, e, n in (("W1-S1-G1", 0.01, 500.0), ("W1-S1-G2", 0.02, 1000.0))
    ]
    rows = [row((1, 1, 1), "DSE", "DSE", e_rp=0.01), row((1, 1, 2), "DSE", "DSE", e_rp=0.021)]
    low, one, high = scale_summary(probes, rows)
    assert low["e_rp_ratio_median"] == pytest.approx(1.1) and np.isnan(low["nees_median"])
    assert one["e_rp_ratio_median"] == 1.0 and one["nis_median"] == 750.0
    assert high["e_rp_ratio_max"] == pytest.approx(4.0) and high["failed_share_max"] == 0.25
    assert one["closure"] == pytest.approx(1 / 21)  # 0.02 against the table's 0.021
    assert one["probed"] == ["W1-S1-G1", "W1-S1-G2"] and one["reps"] == 8
    text = "\n".join(section([], [], [low, one, high], []))
    # NIS 750 at k = 1 and 7.5 at k = 10; NEES 3 never above 3
    assert (
        "the median NIS passes its expectation 9 between k = 1 (750, e_r,p 1×) and k = 10" in text
    )
    assert "NEES passes" not in text and "in results.csv within 0.05" in text


def test_the_common_scale_on_real_filters(datasets):
    """Table 1's σ's times k on two DSE segments: k = 1 is the plain evaluation to the last
    bit, and the NIS falls as 1/k² (the innovations stay, the covariance the filter claims
    scales by k²), while e_r,p moves far less."""
    evaluator = Evaluator(
        datasets["DSE"].cases[:2],
        SensorConfig.parse("W3-S3-G4"),
        reps=2,
        seed=3,
        purpose="validate",
        r_xy=default_vehicle().geometry.r_xy,
    )
    sigmas = TABLE1.tuned()
    probe = probe_scale(evaluator, sigmas, (0.5, 1.0, 2.0))
    plain = evaluator.evaluate_sigmas(sigmas[None]).criteria
    assert probe.e_rp[1] == plain.e_rp[0] and probe.nis_mean[1] == plain.nis_mean[0]
    k = np.array(probe.scales)
    nis_k2 = np.array(probe.nis_mean) * k**2
    np.testing.assert_allclose(nis_k2, nis_k2[1], rtol=0.25)
    assert probe.failed_share == [0.0, 0.0, 0.0]
    with pytest.raises(OdobenchError, match="scales must be finite factors > 0"):
        probe_scale(evaluator, sigmas, (0.0, 1.0))


def test_the_matched_steering_summary_pairs_the_coarsest_encoder_with_the_finest():
    # W1/W5 at S1: 0.2 with Table 1's σ_steer, 1.0 with the sensor's own; W3 is not paired
    records = [
        {"cell": "W1-S1-G4", "e_rp": [0.002, 0.004], "failed_share": [0.0, 0.0]},
        {"cell": "W5-S1-G4", "e_rp": [0.010, 0.004], "failed_share": [0.0, 0.1]},
        {"cell": "W3-S1-G4", "e_rp": [0.005, 0.004], "failed_share": [0.0, 0.0]},
    ]
    rows = [row((w, 1, 4), "none", "DSA", e_rp=e) for w, e in ((1, 0.002), (5, 0.010), (3, 0.005))]
    m = matched_summary(records, rows)
    assert m["wheels"] == [1, 5] and m["closure"] == 0.0 and m["failed_share_max"] == 0.1
    (s1,) = m["per_steer"]
    assert (s1["steer"], s1["pairs"]) == (1, 1)
    assert s1["table1"] == pytest.approx(0.2) and s1["matched"] == pytest.approx(1.0)
    assert (m["e_rp_table1_median"], m["e_rp_matched_median"]) == (0.005, 0.004)
    assert matched_summary([], rows) is None
    lost = {"cell": "W2-S1-G4", "e_rp": [0.003, None], "failed_share": [0.0, 1.0]}
    assert matched_summary([*records, lost], rows)["unscored"] == 1  # counted, not averaged
    # the σ's it scores: Table 1's with the steering sensor's own σ_steer
    sigmas = matched_steering((1, 1, 4), RADIUS)
    assert sigmas[TUNED.index("sigma_steer")] == pytest.approx(math.radians(5.0), rel=1e-3)
    np.testing.assert_array_equal(np.delete(sigmas, 6), np.delete(TABLE1.tuned(), 6))
