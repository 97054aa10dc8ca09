"""How much each sensor's class matters, per world: coarse / fine ratios from 2 × 2 × 2 sweeps.

Each sweep directory is an ``odobench sweep`` over two classes of each sensor, in some world
and with some seed; sweeps of the same world and different seeds pool. Per world and sensor:
the ratios of the metric with its coarse class to that with its fine one, over the other
sensors' classes and the seeds (``tuning.factor_ratios``). Writes DIR/factors.json and
DIR/factors.md.
"""

import csv
import json
from dataclasses import dataclass
from pathlib import Path

from odobench.errors import OdobenchError
from odobench.optimize.report.factors import write_factors_report
from odobench.optimize.tuning.factor_ratios import (
    FACTORS,
    as_float_rows,
    dominant,
    factor_ratios,
    matters,
    rows_with_seed,
)
from odobench.sim.files import write_json_atomic

FORMAT_VERSION = 1  # of factors.json


@dataclass(frozen=True)
class FactorsSpec:
    """sweeps: finished sweep directories; the rows compared: those tuned on ``tuned_on``
    ("none" for Table 1's σ's) and validated on ``validated_on``, by ``metric`` (a criterion
    of results.csv)."""

    sweeps: tuple[Path, ...]
    tuned_on: str = "DSE"
    validated_on: str = "DSA"
    metric: str = "e_rp"


def read_sweep(path: Path) -> tuple[str, int, list[dict]]:
    """(world name, sweep seed, rows) of a sweep directory."""
    try:
        identity = json.loads((path / "sweep.json").read_text(encoding="utf-8"))["identity"]
        with (path / "results.csv").open(encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        task = json.loads(next((path / "tasks").glob("*.json")).read_text(encoding="utf-8"))
    except (OSError, KeyError, StopIteration, json.JSONDecodeError, UnicodeDecodeError) as e:
        raise OdobenchError(f"--sweep '{path}': not a finished sweep directory ({e})") from None
    world = (task.get("world") or {}).get("name")
    if world is None or (task["world"]["hash"] != identity.get("world_hash")):
        raise OdobenchError(f"--sweep '{path}': its tasks record no world of this sweep")
    return world, int(identity["seed"]), as_float_rows(rows)


def pooled_rows(spec: FactorsSpec) -> tuple[dict[str, list[dict]], dict[str, list[int]]]:
    """The sweeps' rows and seeds per world; a world's seed given twice is refused."""
    pooled: dict[str, list[dict]] = {}
    seeds: dict[str, list[int]] = {}
    for path in spec.sweeps:
        world, seed, rows = read_sweep(path)
        if seed in seeds.get(world, []):
            raise OdobenchError(f"--sweep '{path}': world {world} seed {seed} given twice")
        pooled.setdefault(world, []).extend(rows_with_seed(rows, seed))
        seeds.setdefault(world, []).append(seed)
    return pooled, seeds


def run(spec: FactorsSpec, out: Path, pooled=None) -> dict:
    """factors.json's content, written with factors.md under ``out`` (claimed by the
    caller); ``pooled``: ``pooled_rows(spec)`` if already read."""
    rows, seeds = pooled or pooled_rows(spec)
    worlds = {
        w: factor_ratios(
            r, tuned_on=spec.tuned_on, validated_on=spec.validated_on, metric=spec.metric
        )
        for w, r in rows.items()
    }
    report = {
        "format_version": FORMAT_VERSION,
        "metric": spec.metric,
        "tuned_on": spec.tuned_on,
        "validated_on": spec.validated_on,
        "sweeps": [str(p) for p in spec.sweeps],
        "seeds": seeds,
        "worlds": {
            w: {
                "factors": r,
                "matter": [f for f in FACTORS if matters(r[f]["ratio"])],
                "dominant": dominant(r),
            }
            for w, r in worlds.items()
        },
    }
    write_json_atomic(out / "factors.json", report)
    write_factors_report(out, report)
    return report
