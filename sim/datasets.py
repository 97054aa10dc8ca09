"""The two datasets as lists of test cases (Drives): DSA's maneuvers and DSE's segments."""

from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import NamedTuple

from odobench.errors import OdobenchError
from odobench.progress import progress as progress_bar
from odobench.sim.cache import cached_simulate
from odobench.sim.drive import default_vehicle
from odobench.sim.dsa import dsa_maneuvers
from odobench.sim.dse import DSEParams, dse_maneuver, split_segments
from odobench.sim.feasible import feasible_set_for
from odobench.sim.record import Drive
from odobench.sim.world import DEFAULT_WORLD, World, load_world


class PaperSize(NamedTuple):
    """A dataset's size in the paper's Table 5."""

    distance_m: float
    duration_s: float


PAPER_TABLE5 = {"DSA": PaperSize(515.0, 603.0), "DSE": PaperSize(219.0, 264.0)}


class Dataset(StrEnum):
    """The paper's two datasets; a ``str`` (``Dataset.DSA == "DSA"``), so it keys JSON."""

    DSA = "DSA"
    DSE = "DSE"

    @classmethod
    def parse(cls, text: str) -> "Dataset":
        try:
            return cls(str(text).upper())
        except ValueError:
            raise OdobenchError(f"dataset: expected DSA or DSE, got {text!r}") from None


TUNED_ON = (Dataset.DSE, Dataset.DSA)  # the order tunings run and are reported in
VALIDATED_ON = (Dataset.DSA, Dataset.DSE)  # the order validations are reported in


@dataclass(frozen=True)
class DatasetDrives:
    """cases: the test cases; source: the simulated Drives they come from (DSE: one);
    cached: how many of the sources came from the cache."""

    dataset: Dataset
    cases: list[Drive]
    sources: list[Drive]
    cached: int


def load_dataset(
    dataset: Dataset | str,
    *,
    cache: str | Path | None = None,
    dse: DSEParams | None = None,
    progress: bool = False,
    world: World | str = DEFAULT_WORLD,
) -> DatasetDrives:
    """Simulate (or load from the cache) a dataset's Drives in ``world`` (a World, a name or a
    world file). The maneuvers follow the vehicle's nominal geometry (what its designers, and
    its controller, know of it)."""
    dataset = dataset if isinstance(dataset, Dataset) else Dataset.parse(dataset)
    dse = dse or DSEParams()
    world = load_world(world)
    geometry = default_vehicle().geometry
    if dataset is Dataset.DSA:
        maneuvers = [m.maneuver for m in dsa_maneuvers(geometry)]
    else:
        maneuvers = [dse_maneuver(geometry, feasible_set_for(geometry.r_xy), dse)[0]]
    sources, cached = [], 0
    for m in progress_bar(
        maneuvers,
        desc=f"simulating {dataset.value}",
        unit="maneuver",
        enabled=progress,
        leave=False,
    ):
        drive, hit = cached_simulate(m, world=world, directory=cache)
        sources.append(drive)
        cached += hit
    cases = sources if dataset is Dataset.DSA else split_segments(sources[0], dse.segment_m)
    return DatasetDrives(dataset=dataset, cases=cases, sources=sources, cached=cached)
