"""A rerun recording of test cases: the reference path, the vehicle with its wheels turned,
the Monte-Carlo estimates of each set of σ's, ideal and measured signals, the errors and the
95th-quantile error band; one tab per test case, with the sensors, σ's, seed and repetitions
as the recording's properties."""

import difflib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from odobench.errors import OdobenchError
from odobench.estimator.noise import TUNED
from odobench.optimize.report.recording import new_recording_id, write_recording
from odobench.optimize.studies.views import case_views
from odobench.optimize.tuning.evaluation import Evaluator
from odobench.optimize.tuning.tune import resolve_reps
from odobench.sim.cache import cached_simulate
from odobench.sim.datasets import Dataset, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.library import REFERENCE, maneuver_by_name
from odobench.sim.record import Drive
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.world import World


@dataclass(frozen=True)
class ViewSpec:
    """The cases of ``maneuver`` (a reference maneuver, DSA maneuver or DSE segment) or of
    ``dataset`` (every test case); ``sigmas``: label -> (7,) σ's, each shown as estimates
    over ``reps`` repetitions (a count or "auto") of the validation noise of ``seed``;
    ``sigmas_from``: where the tuned ones came from (for the properties); ``path``: the
    recording file."""

    config: SensorConfig
    sigmas: dict[str, np.ndarray]
    sigmas_from: str
    reps: int | str
    seed: int
    world: World
    path: Path
    maneuver: str | None = None
    dataset: Dataset | None = None
    cache: Path | None = None


def find_cases(
    maneuver: str | None, dataset: Dataset | None, cache: Path | None, world: World
) -> list[Drive]:
    if dataset:
        return load_dataset(dataset, cache=cache, progress=True, world=world).cases
    if maneuver in REFERENCE:
        return [cached_simulate(maneuver_by_name(maneuver), world=world, directory=cache)[0]]
    names = {"reference maneuvers": list(REFERENCE)}
    for ds in (Dataset.DSA, Dataset.DSE):
        cases = load_dataset(ds, cache=cache, world=world).cases
        for case in cases:
            if case.name == maneuver:
                return [case]
        names[f"{ds.value} {'maneuvers' if ds is Dataset.DSA else 'segments'}"] = [
            c.name for c in cases
        ]
    raise OdobenchError(unknown_case_message(maneuver, names))


def unknown_case_message(name: str, names: dict) -> str:
    """--maneuver's error: the closest names, then every valid one by kind (DSE's as a range)."""
    every = [n for group in names.values() for n in group]
    close = difflib.get_close_matches(name, every, n=3, cutoff=0.6)
    lines = [f"--maneuver: no reference maneuver, DSA maneuver or DSE segment named {name!r}"]
    if close:
        lines[0] += f"; did you mean {' or '.join(close)}?"
    for kind, group in names.items():
        shown = (
            f"{group[0]} … {group[-1]}" if kind.startswith("DSE") and group else ", ".join(group)
        )
        lines.append(f"  {kind}: {shown}")
    return "\n".join(lines)


def run(spec: ViewSpec) -> Path:
    """Write the recording; its path."""
    cases = find_cases(spec.maneuver, spec.dataset, spec.cache, spec.world)
    r_xy = default_vehicle().geometry.r_xy
    reps, _ = resolve_reps(spec.reps, cases, spec.config, seed=spec.seed, r_xy=r_xy)
    evaluator = Evaluator(
        cases, spec.config, reps=reps, seed=spec.seed, purpose="validate", r_xy=r_xy
    )
    labelled = spec.sigmas
    stacked = np.stack(list(labelled.values()))
    tracks = dict(zip(labelled, evaluator.tracks(stacked), strict=True))
    crit = evaluator.evaluate_sigmas(stacked).criteria
    band = {"grid": evaluator.grid, **{k: crit.pos_line[i] for i, k in enumerate(labelled)}}
    shown = spec.maneuver or str(spec.dataset)
    write_recording(
        spec.path,
        case_views(evaluator, tracks),
        r_xy,
        band=band,
        recording_id=new_recording_id(f"view-{shown}"),
        properties={
            "sensors": spec.config.name,
            "cases": shown,
            "seed": spec.seed,
            "reps": reps,
            "sigmas_from": spec.sigmas_from,
            **{
                f"sigmas_{label}": dict(zip(TUNED, map(float, sigmas), strict=True))
                for label, sigmas in labelled.items()
            },
        },
    )
    return spec.path
