"""DSA and DSE simulated in MuJoCo (cached), compared as in Table 5 and plotted: Fig. 17 (state
coverage), Fig. 13 (the DSE path) and the DSA gallery, with datasets.json."""

import time
from dataclasses import dataclass
from pathlib import Path

from odobench.sim.coverage import coverage
from odobench.sim.datasets import PAPER_TABLE5, VALIDATED_ON, Dataset, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.dsa import dsa_maneuvers
from odobench.sim.feasible import feasible_set_for
from odobench.sim.figures import dsa_gallery_figure, dse_path_figure, state_coverage_figure
from odobench.sim.files import write_json_atomic
from odobench.sim.world import World

FORMAT_VERSION = 1  # of datasets.json


@dataclass(frozen=True)
class DatasetsSpec:
    """out: the folder for figures and JSON (claimed by the caller)."""

    out: Path
    world: World
    cache: Path | None = None


@dataclass(frozen=True)
class DatasetsOutcome:
    """table: per dataset its Table 5 row (cases, distance m, duration s, coverage, CV, the
    paper's distance and duration) and how many Drives came from the cache; wall_s: the
    simulation's wall time."""

    table: dict[str, dict]
    wall_s: float

    def to_json(self) -> dict:
        return {"format_version": FORMAT_VERSION, **self.table}  # the datasets name the keys


def run(spec: DatasetsSpec) -> DatasetsOutcome:
    start = time.perf_counter()
    data = {
        d: load_dataset(d, cache=spec.cache, progress=True, world=spec.world) for d in VALIDATED_ON
    }
    wall = time.perf_counter() - start
    geometry = default_vehicle().geometry
    feasible = feasible_set_for(geometry.r_xy)
    table = {}
    for name, ds in data.items():
        cov = coverage(ds.cases, feasible)
        table[name] = {
            "maneuvers": len(ds.cases),
            "distance_m": round(sum(d.distance for d in ds.cases), 1),
            "duration_s": round(sum(d.duration for d in ds.cases), 1),
            "coverage": round(cov.coverage, 3),
            "homogeneity_cv": round(cov.homogeneity_cv, 3),
            "paper_distance_m": PAPER_TABLE5[name].distance_m,
            "paper_duration_s": PAPER_TABLE5[name].duration_s,
            "cached": ds.cached,
        }
    dsa, dse, out = data[Dataset.DSA], data[Dataset.DSE], spec.out
    state_coverage_figure(dsa.cases, dse.cases, feasible, out / "state_coverage.png")
    dse_path_figure(dse.sources[0], dse.cases, out / "dse_path.png")
    dsa_gallery_figure(dsa_maneuvers(geometry), dsa.cases, out / "dsa_gallery.png")
    outcome = DatasetsOutcome(table, wall)
    write_json_atomic(
        out / "datasets.json", {**outcome.to_json(), "simulation_wall_s": round(wall, 2)}
    )
    return outcome
