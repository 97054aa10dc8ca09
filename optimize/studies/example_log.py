"""The example real-drive files from a simulated DSA maneuver with the real-um7 sensors: the
log, the vehicle geometry and the floor marks of its true end pose."""

import math
from dataclasses import dataclass
from pathlib import Path

from odobench.errors import OdobenchError
from odobench.optimize.realdrive.reallog import (
    marks_for_pose,
    write_geometry,
    write_log,
    write_marks,
)
from odobench.optimize.tuning.evaluation import noise_seed
from odobench.sim.datasets import Dataset, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.sensors.corrupt import corrupt
from odobench.sim.world import World

FRONT_M, REAR_M = 2.25, 2.25  # laser pointers at the centres of the front and rear plates
ACCURACY_M = 0.002  # a laser distance meter, 1σ
SENSORS = "real-um7"


@dataclass(frozen=True)
class ExampleLogSpec:
    """out: the folder (claimed by the caller); maneuver: a DSA maneuver's name; seed: the
    experiment seed of the sensors' validation stream."""

    out: Path
    maneuver: str
    seed: int
    world: World


def run(spec: ExampleLogSpec) -> list[Path]:
    """Write NAME.csv, NAME.marks.toml and geometry.toml into ``spec.out``; their paths."""
    cases = load_dataset(Dataset.DSA, world=spec.world).cases
    drive = next((d for d in cases if d.name == spec.maneuver), None)
    if drive is None:
        raise OdobenchError(f"--maneuver: no DSA maneuver named {spec.maneuver!r}")
    meas = corrupt(drive, SensorConfig.parse(SENSORS), seed=noise_seed(spec.seed, "validate"))[0]
    g = default_vehicle().geometry
    out = spec.out
    start = (float(drive.x[0]), float(drive.y[0]), float(drive.yaw[0]))
    log = write_log(out / f"{drive.name}.csv", drive.t, meas, start)
    geometry = write_geometry(out / "geometry.toml", g.r_xy, g.tyre_radius)
    end = (float(drive.x[-1]), float(drive.y[-1]), float(drive.yaw[-1]))
    # reference points 4 m apart, 3 m to the left of the end pose's heading line
    c, s = math.cos(end[2]), math.sin(end[2])
    left = (-s, c)
    ref1 = (end[0] + 3 * left[0] - 2 * c, end[1] + 3 * left[1] - 2 * s)
    ref2 = (end[0] + 3 * left[0] + 2 * c, end[1] + 3 * left[1] + 2 * s)
    marks = marks_for_pose(
        end, ref1=ref1, ref2=ref2, side=1, front_m=FRONT_M, rear_m=REAR_M, accuracy_m=ACCURACY_M
    )
    return [log, write_marks(out / f"{drive.name}.marks.toml", marks), geometry]
