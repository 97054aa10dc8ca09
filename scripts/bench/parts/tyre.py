"""The tyre rig: the measured cornering and slip stiffness, friction limit and relaxation
length against the tyre's parameters (one run: the rig's numbers are deterministic); with a
figures folder also ``tyre_curves.png`` there."""

import time
from pathlib import Path


def run(repeat: int, figures: Path | None = None) -> dict:
    from odobench.sim.figures import tyre_curves_figure
    from odobench.sim.tyre_rig import measure

    wall = time.perf_counter()
    result = measure()
    wall = time.perf_counter() - wall
    if figures is not None:
        curves = result["curves"]
        load = result["measured"]["wheel_load_n"]
        tyre_curves_figure(
            curves["lateral"], curves["longitudinal"], load, figures / "tyre_curves.png"
        )
    return {
        "tyre_params": result["params"],
        "tyre_measured": {k: round(v, 4) for k, v in result["measured"].items()},
        "tyre_rig_wall_s": round(wall, 2),
    }
