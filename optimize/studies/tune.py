"""One tuning run (paper VI): the 7 σ's tuned with an optimizer on a dataset, with its figures.

Writes DIR/result.json, DIR/convergence.png, DIR/error_bands.png (Fig. 5) and DIR/bundles.png
(Fig. 16); the figures first, so that result.json is the run's last word.
"""

from dataclasses import dataclass
from pathlib import Path

from odobench.optimize.report.plots import bundle_figure, convergence_figure, error_band_figure
from odobench.optimize.studies.views import bundle_cases
from odobench.optimize.tuning.tune import TuneOutcome, TuneSettings, tune
from odobench.sim.datasets import Dataset, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.files import write_json_atomic
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.world import World


@dataclass(frozen=True)
class TuneSpec:
    """Tune ``config``'s σ's on ``dataset`` in ``world`` with ``settings``; outputs under
    ``out`` (claimed by the caller); Drives from ``cache`` (None: the user's cache)."""

    config: SensorConfig
    dataset: Dataset
    settings: TuneSettings
    world: World
    out: Path
    cache: Path | None = None


def run(spec: TuneSpec) -> TuneOutcome:
    cases = load_dataset(spec.dataset, cache=spec.cache, progress=True, world=spec.world).cases
    r_xy = default_vehicle().geometry.r_xy
    outcome = tune(
        cases, spec.config, spec.settings, r_xy=r_xy, dataset=str(spec.dataset), progress=True
    )
    result, out = outcome.record, spec.out
    label = f"{spec.config.name} tuned on {spec.dataset}"
    convergence_figure(
        list(result.cost_history),
        result.criterion_before["e_rp"],
        out / "convergence.png",
        f"{result.optimizer} convergence: {label}",
    )
    error_band_figure(
        outcome.evaluator.grid,
        outcome.before,
        outcome.after,
        out / "error_bands.png",
        f"Errors against distance: {label}",
    )
    ev = outcome.evaluator
    bundle_figure(
        ev.cases,
        ev.reps,
        ev.reached,
        outcome.before,
        outcome.after,
        bundle_cases(spec.dataset, [d.name for d in cases]),
        out / "bundles.png",
        f"Before (Table 1) and after tuning: {label}",
    )
    write_json_atomic(out / "result.json", result.to_json())
    return outcome
