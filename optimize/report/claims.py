"""The paper's dataset-transfer claims (section VII) side by side with a comparison's data
(``odobench compare``'s JSON), each with a verdict computed from the intervals over seeds.

Verdicts: *reproduced* (the 90 % interval over seeds lies on the claim's side of its
threshold), *not reproduced* (it lies on the other side), *inconclusive* (it straddles the
threshold: more seeds would decide), *not testable here* (the claim is about something this
bench does not have).
"""

from dataclasses import dataclass

from odobench.sim.sensors.config import GYRO_CLASSES, WHEEL_PPR, SensorConfig, deg_per_sqrt_h

REPRODUCED, NOT_REPRODUCED, INCONCLUSIVE, NOT_TESTABLE = (
    "reproduced",
    "not reproduced",
    "inconclusive",
    "not testable here",
)
SAME_WITHIN = 1.2  # "about the same accuracy": DSE-tuned at most 20 % behind DSA-tuned
PAPER_SAVING = 0.60  # "reduce the optimization effort by approximately 60 %"
SAVING_TOLERANCE = 0.10  # "approximately": 50–70 %


@dataclass(frozen=True)
class Claim:
    claim: str
    paper: str
    ours: str
    verdict: str
    reason: str


def _interval(v: dict, fmt: str = ".3g", scale: float = 1.0) -> str:
    return f"{v['median'] * scale:{fmt}} [{v['lo'] * scale:{fmt}}, {v['hi'] * scale:{fmt}}]"


def _percent(v: dict) -> str:
    return f"{v['median'] * 100:.0f} % [{v['lo'] * 100:.0f}, {v['hi'] * 100:.0f}] %"


def _side(v: dict, threshold: float) -> str:
    """REPRODUCED if the whole interval is ≤ threshold, NOT_REPRODUCED if it is above."""
    if v["hi"] <= threshold:
        return REPRODUCED
    if v["lo"] > threshold:
        return NOT_REPRODUCED
    return INCONCLUSIVE


def in_claim_range(config: SensorConfig) -> bool:
    """Wheel sensor better than class 1 and yaw-rate sensor better than class 3 (Fig. 18)."""
    return config.wheel.ppr > WHEEL_PPR[1] and config.gyro.arw < deg_per_sqrt_h(GYRO_CLASSES[3][0])


def claims(entry: dict, config: SensorConfig, seeds: int, samples: dict) -> list[Claim]:
    """entry: ``compare.json``'s ``sensors[cfg]``; samples: {"DSE"|"DSA": samples in the
    dataset}, the input that sets the tuning cost."""
    n = f"{seeds} seeds"
    on_dsa, on_dse = entry["paired"]["DSA"], entry["paired"]["DSE"]
    out = []
    if in_claim_range(config):
        verdict = _side(on_dsa["ratio"], SAME_WITHIN)
        reason = {
            REPRODUCED: f"the interval of the paired ratio lies below {SAME_WITHIN}",
            NOT_REPRODUCED: f"the interval of the paired ratio lies above {SAME_WITHIN}",
            INCONCLUSIVE: f"the interval of the paired ratio straddles {SAME_WITHIN}",
        }[verdict]
    else:
        verdict, reason = NOT_TESTABLE, "these sensors are outside the claim's classes"
    out.append(
        Claim(
            "DSE-tuned ≈ DSA-tuned, validated on DSA",
            "almost the same accuracy when the wheel sensor is better than class 1 and the "
            "yaw-rate sensor better than class 3 (Fig. 18)",
            f"e_r,p DSE-tuned / DSA-tuned {_interval(on_dsa['ratio'])}, within 20 % in "
            f"{on_dsa['within_20pct_share'] * 100:.0f} % of {n}",
            verdict,
            reason,
        )
    )
    verdict = _side(on_dse["ratio"], 1.0)
    out.append(
        Claim(
            "DSA-tuned worse than DSE-tuned, validated on DSE",
            "the DSA-tuned odometry cannot reach the same accuracy in almost all cases (Fig. 19)",
            f"e_r,p DSE-tuned / DSA-tuned {_interval(on_dse['ratio'])}, {n}",
            verdict,
            {
                REPRODUCED: "the whole interval of the ratio lies below 1",
                NOT_REPRODUCED: "the whole interval of the ratio lies above 1",
                INCONCLUSIVE: "the interval of the ratio straddles 1",
            }[verdict],
        )
    )
    steps = entry["effort_ratio_DSE_to_DSA"]["filter_steps"]
    wall = entry["effort_ratio_DSE_to_DSA"]["wall_s"]
    size = samples["DSE"] / samples["DSA"]
    saving = 1.0 - steps["median"]
    close = abs(saving - PAPER_SAVING) <= SAVING_TOLERANCE
    out.append(
        Claim(
            "DSE cuts the tuning effort",
            "by approximately 60 % without losing accuracy",
            f"DSE / DSA: filter-steps {_percent(steps)}, wall time {_percent(wall)}; "
            f"data size {size * 100:.0f} %",
            REPRODUCED if close else NOT_REPRODUCED,
            f"a {saving * 100:.0f} % saving; it is the datasets' size ratio "
            f"({samples['DSE']} against {samples['DSA']} samples), an input of the dataset "
            "design rather than a finding of the tuning (PSO runs every case in every iteration)",
        )
    )
    dse_on_dsa = entry["validation"]["DSA"]["DSE-tuned"]
    out.append(
        Claim(
            "End errors of the tuned odometry",
            "the real vehicle's mean end error 11 cm and 0.4°",
            f"simulated, DSE-tuned on DSA: mean end position "
            f"{_interval(dse_on_dsa['end_pos_mean_m'], '.2g', 100)} cm, orientation "
            f"{_interval(dse_on_dsa['end_yaw_mean_deg'], '.2g')}°",
            NOT_TESTABLE,
            "no real vehicle here: the simulation's truth has none of the real drive's "
            "unmodelled errors (ground, tyre wear, marks measured by hand)",
        )
    )
    return out


def claims_table(rows: list[Claim]) -> str:
    """A markdown table: claim, the paper, ours, verdict (with its reason)."""
    lines = ["| Claim | Paper | Ours | Verdict |", "| --- | --- | --- | --- |"]
    for c in rows:
        lines.append(f"| {c.claim} | {c.paper} | {c.ours} | **{c.verdict}**: {c.reason} |")
    return "\n".join(lines)
