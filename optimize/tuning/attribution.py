"""Why one set of σ's scores worse than another: swap one σ at a time, and the test cases.

A tuning that validates badly (a seed that stands out) is traced against a good one by
giving it the good one's value of each σ in turn, all scored in one call on the same held-out
noise (common random numbers: a difference between two rows is the σ's, never the noise's),
and by the test cases whose end errors carry the difference.
"""

from dataclasses import dataclass

import numpy as np

from odobench.estimator.noise import TUNED
from odobench.optimize.tuning.evaluation import Evaluator, pose_errors


@dataclass(frozen=True)
class Attribution:
    """e_rp (m/m) of ``sigmas``, of ``reference`` and of ``sigmas`` with the reference's
    value of one σ (``swapped``: σ name -> e_rp); ``cases``: per test case its name and mean
    end position error (m, over the repetitions) under both, the case where ``sigmas`` is
    most worse than the reference first (where it is better: last)."""

    e_rp: float
    e_rp_reference: float
    swapped: dict[str, float]
    cases: list[dict]

    def to_json(self) -> dict:
        return {
            "e_rp": self.e_rp,
            "e_rp_reference": self.e_rp_reference,
            "swapped": self.swapped,
            "cases": self.cases,
        }


def swap_rows(sigmas: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """(2 + 7, 7): ``sigmas``, ``reference``, then ``sigmas`` with reference's σ k (k in
    ``TUNED`` order)."""
    rows = np.tile(np.asarray(sigmas, float), (2 + len(TUNED), 1))
    rows[1] = reference
    for k in range(len(TUNED)):
        rows[2 + k, k] = reference[k]
    return rows


def attribute(evaluator: Evaluator, sigmas: np.ndarray, reference: np.ndarray) -> Attribution:
    """Score ``sigmas`` (7,), ``reference`` (7,) and the seven single swaps on the
    evaluator's noise; see ``Attribution``."""
    evaluation = evaluator.evaluate_sigmas(swap_rows(sigmas, reference), nees=False)
    e_rp = evaluation.criteria.e_rp
    # the last grid column is each series' end; series are case-major (c · reps + r)
    end, _ = pose_errors(evaluation.poses[:, :, -1], evaluator.truth[None, :, -1])
    per_case = end[:2].reshape(2, len(evaluator.cases), evaluator.reps).mean(axis=2)
    order = np.argsort(per_case[1] - per_case[0], kind="stable")  # most worse first
    cases = [
        {
            "case": evaluator.cases[c].meta.maneuver,
            "end_pos_mean_m": float(per_case[0, c]),
            "end_pos_mean_m_reference": float(per_case[1, c]),
        }
        for c in order
    ]
    return Attribution(
        e_rp=float(e_rp[0]),
        e_rp_reference=float(e_rp[1]),
        swapped={name: float(e_rp[2 + k]) for k, name in enumerate(TUNED)},
        cases=cases,
    )
