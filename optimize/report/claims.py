"""The paper's dataset-transfer claims (section VII) side by side with a comparison's data
(``odobench compare``'s JSON), each with a verdict computed from the intervals over seeds.

Verdicts: *reproduced* (the 90 % interval over seeds lies on the claim's side of its
threshold), *not reproduced* (it lies on the other side), *inconclusive* (it straddles the
threshold: more seeds would decide), *not testable here* (the claim is about something this
bench does not have).
"""

from dataclasses import dataclass

from odobench.sim.sensors.config import SensorConfig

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


def interval_text(v: dict, fmt: str = ".3g", scale: float = 1.0) -> str:
    """'median [lo, hi]' of an interval's JSON, scaled and formatted."""
    return f"{v['median'] * scale:{fmt}} [{v['lo'] * scale:{fmt}}, {v['hi'] * scale:{fmt}}]"


def _percent(v: dict) -> str:
    return f"{v['median'] * 100:.0f} % [{v['lo'] * 100:.0f}, {v['hi'] * 100:.0f}] %"


def _side(v: dict, threshold: float, strict: bool = False) -> str:
    """REPRODUCED if the whole interval is ≤ threshold (< with ``strict``), NOT_REPRODUCED if
    it lies above, INCONCLUSIVE if it straddles it."""
    if v["hi"] < threshold or (not strict and v["hi"] == threshold):
        return REPRODUCED
    if v["lo"] > threshold or (strict and v["lo"] == threshold):
        return NOT_REPRODUCED
    return INCONCLUSIVE


# The paper's own placing of its real IMUs among the yaw-rate classes of Table 4 (section
# VII.B: the UM7 results resemble "Fig. 18 YRS 4", the BNO055 is "comparable to ... No.3"); the
# encoders (3840 PPR) are wheel class 5.
PRESET_CLASSES = {"real-um7": (5, 4), "real-bno055": (5, 3)}  # (wheel, yaw-rate)


def sensor_classes(config: SensorConfig) -> tuple[int, int] | None:
    """(wheel, yaw-rate) class of a class combination or of a preset the paper places."""
    if config.classes is not None:
        return config.classes[0], config.classes[2]
    return PRESET_CLASSES.get(config.name)


def in_claim_range(config: SensorConfig) -> bool:
    """Wheel sensor better than class 1 and yaw-rate sensor better than class 3 (Fig. 18)."""
    classes = sensor_classes(config)
    return classes is not None and classes[0] > 1 and classes[1] > 3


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
            f"e_r,p DSE-tuned / DSA-tuned {interval_text(on_dsa['ratio'])}, within 20 % in "
            f"{on_dsa['within_20pct_share'] * 100:.0f} % of {n}",
            verdict,
            reason,
        )
    )
    verdict = _side(on_dse["ratio"], 1.0, strict=True)  # a tie is no advantage
    out.append(
        Claim(
            "DSA-tuned worse than DSE-tuned, validated on DSE",
            "the DSA-tuned odometry cannot reach the same accuracy in almost all cases (Fig. 19)",
            f"e_r,p DSE-tuned / DSA-tuned {interval_text(on_dse['ratio'])}, {n}",
            verdict,
            {
                REPRODUCED: "the whole interval of the ratio lies below 1",
                NOT_REPRODUCED: "the whole interval of the ratio lies at or above 1",
                INCONCLUSIVE: "the interval of the ratio straddles 1",
            }[verdict],
        )
    )
    steps = entry["effort_ratio_DSE_to_DSA"]["filter_steps"]
    wall = entry["effort_ratio_DSE_to_DSA"]["wall_s"]
    size = samples["DSE"] / samples["DSA"]
    saving = {"median": 1.0 - steps["median"], "lo": 1.0 - steps["hi"], "hi": 1.0 - steps["lo"]}
    low, high = PAPER_SAVING - SAVING_TOLERANCE, PAPER_SAVING + SAVING_TOLERANCE
    if low <= saving["lo"] and saving["hi"] <= high:
        verdict = REPRODUCED
    elif saving["hi"] < low or saving["lo"] > high:
        verdict = NOT_REPRODUCED
    else:
        verdict = INCONCLUSIVE
    out.append(
        Claim(
            "DSE cuts the tuning effort",
            "by approximately 60 % without losing accuracy",
            f"DSE / DSA: filter-steps {_percent(steps)}, wall time {_percent(wall)}; "
            f"data size {size * 100:.0f} %",
            verdict,
            f"a saving of {_percent(saving)} in filter-steps against the paper's 50–70 %; by "
            f"construction: it is the datasets' size ratio ({samples['DSE']} against "
            f"{samples['DSA']} samples; the optimizer runs every case in every iteration), an "
            'input of the dataset design rather than a finding of the tuning. "Without losing '
            'accuracy" is the first claim',
        )
    )
    dse_on_dsa = entry["validation"]["DSA"]["DSE-tuned"]
    out.append(
        Claim(
            "End errors of the tuned odometry",
            "the real vehicle's mean end error 11 cm and 0.4°",
            f"simulated, DSE-tuned on DSA: mean end position "
            f"{interval_text(dse_on_dsa['end_pos_mean_m'], '.2g', 100)} cm, orientation "
            f"{interval_text(dse_on_dsa['end_yaw_mean_deg'], '.2g')}°",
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
