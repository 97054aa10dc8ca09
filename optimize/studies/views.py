"""Glue from evaluations to what a person reads: test cases with their measurements and
estimated tracks as plain arrays (recordings, exports), and per-case end errors (reports)."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from odobench.optimize.report.recording import CaseView
from odobench.optimize.report.tum import lost_from, tum_path, write_tum
from odobench.optimize.tuning.evaluation import Evaluator
from odobench.optimize.tuning.metrics import Evaluation, pose_errors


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


@dataclass(frozen=True)
class TumExport:
    """What ``export_tum`` wrote: the files, and per estimate file whose filter diverged or
    lost its track, the time (s) from which its poses are missing (marked in the file)."""

    files: list[Path]
    lost: dict

    def summary(self) -> str:
        n = len(self.files)
        return f"{n} TUM files, {len(self.lost)} of them with a lost tail (marked '# lost from')"


def export_tum(directory: Path, evaluator: Evaluator, tracks: dict) -> TumExport:
    """Per test case: the reference and, for each label and every repetition, the estimate
    (TUM, named by ``tum.tum_path``); lost tails are marked in the files and counted."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written, lost = [], {}
    for view in case_views(evaluator, tracks):
        written.append(write_tum(tum_path(directory, view.name, ""), view.t, *view.truth.T))
        for label, poses in view.estimates.items():
            for rep, pose in enumerate(poses):
                path = write_tum(tum_path(directory, view.name, label, rep), view.t, *pose.T)
                written.append(path)
                cut = lost_from(view.t, *pose.T)
                if cut is not None:
                    lost[path.name] = float(view.t[cut])
    return TumExport(written, lost)


@dataclass(frozen=True)
class CaseRow:
    """One test case under one configuration, over its ``reps`` repetitions: end position
    error mean / max (m) and end orientation error mean / max (°); ``lost``: how many
    repetitions' filters diverged or lost their track (``estimator.ukf``), so have no end pose
    and score the penalties."""

    case: str
    reps: int
    end_pos_mean_m: float
    end_pos_max_m: float
    end_yaw_mean_deg: float
    end_yaw_max_deg: float
    lost: int


def case_rows(evaluator: Evaluator, evaluation: Evaluation, k: int = 0) -> list[CaseRow]:
    """Per test case of ``evaluator`` (in its order), the end errors of configuration k."""
    end = evaluation.poses[k, :, -1]  # (K, 3), the last column is each case's end
    pos, yaw = pose_errors(end, evaluator.truth[:, -1])
    lost = np.isnan(end).any(axis=-1)  # poses are blanked from divergence or loss on
    reps = evaluator.reps
    rows = []
    for c, drive in enumerate(evaluator.cases):
        s = slice(c * reps, (c + 1) * reps)
        rows.append(
            CaseRow(
                case=drive.name,
                reps=reps,
                end_pos_mean_m=float(pos[s].mean()),
                end_pos_max_m=float(pos[s].max()),
                end_yaw_mean_deg=float(yaw[s].mean()),
                end_yaw_max_deg=float(yaw[s].max()),
                lost=int(lost[s].sum()),
            )
        )
    return rows


BUNDLE_CASES = {"DSA": ("crab-right-2m", "opposite-right-5m")}  # the paper's Fig. 16 examples


def bundle_cases(dataset: str, names: list[str]) -> list[int]:
    """Indices of the two test cases whose trajectory bundles are drawn."""
    wanted = [names.index(n) for n in BUNDLE_CASES.get(dataset, ()) if n in names]
    return wanted or list(range(min(2, len(names))))
