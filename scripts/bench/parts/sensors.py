"""The sensor models' throughput: samples × repetitions corrupted per second, for a
10-minute Drive and 32 repetitions of W5-S2-G4."""

import time

from bench.inputs import ten_minute_drive


def run(repeat: int) -> dict:
    from odobench.sim.sensors.config import SensorConfig
    from odobench.sim.sensors.corrupt import corrupt

    drive, reps = ten_minute_drive(), 32
    config = SensorConfig.parse("W5-S2-G4")
    corrupt(drive, config, seed=0, reps=2)  # warm-up
    walls = []
    for i in range(repeat):
        start = time.perf_counter()
        corrupt(drive, config, seed=i, reps=reps)
        walls.append(time.perf_counter() - start)
    samples = len(drive.t) * reps
    return {
        "sensors_samples_x_reps_per_s": round(samples / min(walls)),
        "sensors_drive_s": round(drive.duration, 1),
        "sensors_reps": reps,
        "sensors_wall_s": round(min(walls), 4),
    }
