"""MuJoCo's real-time factor on one core: simulated seconds per wall second, the best of
``repeat`` runs per maneuver after a warm-up."""


def run(repeat: int) -> dict:
    from odobench.sim.drive import default_vehicle, simulate
    from odobench.sim.library import maneuver_by_name

    vehicle = default_vehicle()
    by_maneuver = {}
    simulated, wall = 0.0, 0.0
    for name in ("straight", "circle"):
        maneuver = maneuver_by_name(name)
        simulate(maneuver, vehicle=vehicle)  # warm-up
        best = min(simulate(maneuver, vehicle=vehicle).wall_time for _ in range(repeat))
        by_maneuver[name] = round(maneuver.duration / best, 1)
        simulated += maneuver.duration
        wall += best
    return {
        "sim_realtime_factor": round(simulated / wall, 1),
        "sim_realtime_factor_by_maneuver": by_maneuver,
        "sim_physics_step_s": vehicle.timestep,
    }
