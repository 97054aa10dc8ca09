"""What the studies over seeds share: the loop over configurations × seeds and the budget they
record."""

from pathlib import Path

from odobench.optimize.studies.common import SeedStudySpec, budget_record, over_seeds
from odobench.optimize.tuning.tune import TuneSettings
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.world import load_world


def _spec(tmp_path: Path, *names: str) -> SeedStudySpec:
    return SeedStudySpec(
        configs=tuple(SensorConfig.parse(n) for n in names),
        settings=TuneSettings(particles=3, iterations=2, reps=4, seed=0, optimizer="random"),
        seeds=(5, 6),
        world=load_world("ideal"),
        out=tmp_path,
    )


def test_every_configuration_runs_every_seed_in_its_own_directory(tmp_path):
    spec = _spec(tmp_path, "real-um7", "W3-S3-G2")
    seen = []

    def one_seed(config, settings, out):
        seen.append((config.name, settings.seed, out))
        assert (settings.particles, settings.iterations, settings.reps) == (3, 2, 4)
        return settings.seed * 10

    runs = over_seeds(spec, one_seed, "test")
    assert runs == {"real-um7": [50, 60], "W3-S3-G2": [50, 60]}
    assert seen == [
        (cfg, s, tmp_path / cfg / f"seed-{s}") for cfg in ("real-um7", "W3-S3-G2") for s in (5, 6)
    ]
    flat = over_seeds(spec, lambda c, s, out: out, "test", per_config=False)
    assert flat["real-um7"] == [tmp_path / "seed-5", tmp_path / "seed-6"]


def test_the_budget_record_names_the_world_and_the_optimizer_where_one_tunes(tmp_path):
    spec = _spec(tmp_path, "real-um7")
    record = budget_record(spec)
    assert record == {
        "particles": 3,
        "iterations": 2,
        "reps": 4,
        "seed": 0,
        "world": {"name": "ideal", "hash": load_world("ideal").content_hash},
        "optimizer": "random",
    }
    assert "optimizer" not in budget_record(spec, optimizer=False)
