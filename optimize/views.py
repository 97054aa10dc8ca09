"""Glue from evaluations to recordings and exports: test cases with their measurements and
estimated tracks as plain arrays."""

from pathlib import Path

import numpy as np

from optimize.evaluation import Evaluator
from optimize.recording import CaseView
from optimize.tum import write_tum


def case_views(
    evaluator: Evaluator, tracks: dict, cases: list[int] | None = None
) -> list[CaseView]:
    """tracks: label -> (K, T_max, 3) pose tracks of one configuration over all case ×
    repetition series of ``evaluator``; returns one CaseView per chosen case."""
    reps = evaluator.reps
    views = []
    for c in cases if cases is not None else range(len(evaluator.cases)):
        d = evaluator.cases[c]
        n = len(d.t)
        ideal = np.concatenate([d.wheel_speed, d.yaw_rate[:, None], d.steer], axis=1)
        views.append(
            CaseView(
                name=d.name,
                t=d.t,
                truth=np.stack([d.x, d.y, d.yaw], axis=1),
                steer=d.steer,
                ideal=ideal,
                measured=evaluator.measurements[c * reps, :n],
                estimates={
                    label: tr[c * reps : (c + 1) * reps, :n] for label, tr in tracks.items()
                },
            )
        )
    return views


def export_tum(directory: Path, evaluator: Evaluator, tracks: dict) -> list[Path]:
    """Per test case: the reference and, for each label, repetition 0's estimate (TUM)."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for view in case_views(evaluator, tracks):
        written.append(write_tum(directory / f"{view.name}.reference.tum", view.t, *view.truth.T))
        for label, poses in view.estimates.items():
            written.append(
                write_tum(directory / f"{view.name}.{label}.rep00.tum", view.t, *poses[0].T)
            )
    return written
