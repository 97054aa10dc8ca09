"""The sensitivity study's filter runs beyond the sweep: the probes of what the tuning chose
(every tuned σ times a common factor, ``tuning.common_scale``; Table 1 with the steering
sensor's own σ_steer) and the traces of the cells beyond the seed band
(``tuning.attribution``), each scored on its cell's validation noise.

Their results are data files in the run directory, reused while their basis (the cell, its
seed and repetitions, the σ's and the test cases) is the same:

- ``common_scale.json`` and ``matched_steering.json``: ``{"format": PROBE_FORMAT, "records":
  {"<cell>.<tuning>.on-<dataset>": record}}``, each record its basis and its scores;
- ``attributions/<cell>.<tuning>-over-<against>.on-<dataset>.json``: one trace each,
  ``{"format": PROBE_FORMAT, ...basis, ...Attribution.to_json()}``.

Files of a publication written before these formats carried a version (a bare mapping of
records, a trace without "format") read as the same records.
"""

from collections.abc import Callable
from pathlib import Path

import numpy as np

from odobench.estimator.noise import TABLE1, TUNED
from odobench.optimize.report.sensitivity import trace_key
from odobench.optimize.report.tuned_sigmas import own_sigma
from odobench.optimize.tuning.attribution import attribute
from odobench.optimize.tuning.common_scale import SCALES, probe_scale
from odobench.optimize.tuning.evaluation import Evaluator
from odobench.optimize.tuning.results import TaskResult
from odobench.optimize.tuning.sweep_rows import cell_seed
from odobench.optimize.tuning.tune import load_sigmas
from odobench.optimize.tuning.tunings import OPTIMIZED, Tuning
from odobench.progress import progress as progress_bar
from odobench.sim.datasets import Dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.files import read_json_record, write_json_atomic
from odobench.sim.record import Drive
from odobench.sim.sensors.config import SensorConfig

PROBE_FORMAT = 1
COMMON_SCALE_FILE = "common_scale.json"
MATCHED_STEERING_FILE = "matched_steering.json"
ATTRIBUTIONS = "attributions"

Cases = Callable[[Dataset], list[Drive]]  # a dataset's test cases


def read_probe_file(path: Path) -> dict[str, dict]:
    """The records of a probe file (key -> record, in the file's order); {} where there is
    none, it is unreadable or of another format (they are computed again)."""
    payload = read_json_record(path) or {}
    if "format" not in payload:  # written before the file carried its format
        return payload
    if payload.get("format") != PROBE_FORMAT or not isinstance(payload.get("records"), dict):
        return {}
    return payload["records"]


def write_probe_file(path: Path, records: dict[str, dict]) -> None:
    write_json_atomic(path, {"format": PROBE_FORMAT, "records": records})


def read_attribution(path: Path) -> dict | None:
    """A kept trace (see the module), or None where there is none or of another format."""
    record = read_json_record(path)
    if record is None or record.get("format", PROBE_FORMAT) != PROBE_FORMAT:
        return None
    return record


def _test_cases(cases: list[Drive]) -> list[list[str]]:
    """Which simulated test cases: a dataset built anew from other models is another."""
    return [[c.meta.maneuver, c.meta.model_hash] for c in cases]


def _evaluator(cases: list[Drive], cell: str, seed: int, reps: int) -> Evaluator:
    return Evaluator(
        cases,
        SensorConfig.parse(cell),
        reps=reps,
        seed=seed,
        purpose="validate",
        r_xy=default_vehicle().geometry.r_xy,
    )


def _kept_probes(
    tasks: list[TaskResult],
    path: Path,
    seed: int,
    reps: int,
    cases: Cases,
    progress: bool,
    *,
    desc: str,
    on_of: Callable[[TaskResult], Dataset],
    basis_of: Callable[[TaskResult], dict],
    score: Callable[[Evaluator, TaskResult], dict],
) -> list[dict]:
    """One scored record per task, on its cell's validation noise (``reps`` repetitions, the
    cell's seed from the sweep ``seed``) on the data set ``on_of(task)``: ``score(evaluator,
    task)`` -> dict, kept in ``path`` beside its basis (the cell, seed, repetitions, test
    cases and ``basis_of(task)``) and reused while that is the same."""
    kept = read_probe_file(path)
    records, loaded = [], {}
    for task in progress_bar(tasks, desc=desc, unit="cell", enabled=progress):
        on = on_of(task)
        if on not in loaded:
            loaded[on] = cases(on)
        cell = SensorConfig.from_classes(*task.cell).name
        basis = {
            "cell": cell,
            "tuned_on": task.tuned_on,
            "validated_on": on.value,
            "seed": cell_seed(seed, task.cell),
            "reps": reps,
            **basis_of(task),
            "test_cases": _test_cases(loaded[on]),
        }
        key = f"{cell}.{task.tuned_on}.on-{on}"
        record = kept.get(key)
        if not isinstance(record, dict) or any(record.get(k) != v for k, v in basis.items()):
            record = {**basis, **score(_evaluator(loaded[on], cell, basis["seed"], reps), task)}
        records.append((key, record))
    if records:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_probe_file(path, dict(records))
    return [record for _, record in records]


def probe_common_scale(
    results: list[TaskResult], out: Path, seed: int, reps: int, cases: Cases, progress=False
) -> list[dict]:
    """``common_scale.probe_scale`` of each tuned task in ``results`` on the data set it was
    tuned on, with its cell's validation noise (so k = 1 is the table's validation); kept in
    out/common_scale.json."""
    return _kept_probes(
        [r for r in results if r.tuned_on in OPTIMIZED],
        out / COMMON_SCALE_FILE,
        seed,
        reps,
        cases,
        progress,
        desc="common scale",
        on_of=lambda task: Tuning(task.tuned_on).dataset,
        basis_of=lambda task: {
            "sigmas": [float(v) for v in task.sigmas],
            "scales": list(SCALES),
        },
        score=lambda evaluator, task: probe_scale(evaluator, task.sigmas).to_json(),
    )


def matched_steering(cell, tyre_radius: float) -> np.ndarray:
    """Table 1's σ's (7,) with σ_steer set to the cell's steering sensor's own σ of a sample
    (rad)."""
    sigmas = TABLE1.tuned()
    sigmas[TUNED.index("sigma_steer")] = own_sigma("sigma_steer", cell[1], tyre_radius)
    return sigmas


def probe_matched_steering(
    results: list[TaskResult],
    out: Path,
    seed: int,
    reps: int,
    tyre_radius: float,
    cases: Cases,
    progress: bool = False,
) -> list[dict]:
    """Each untuned task of ``results`` scored on DSA with its cell's validation noise twice:
    Table 1's σ's (the table's own untuned row, a closure) and ``matched_steering`` (e_rp:
    those two); kept in out/matched_steering.json."""

    def rows(task) -> np.ndarray:
        return np.stack([TABLE1.tuned(), matched_steering(task.cell, tyre_radius)])

    def score(evaluator, task) -> dict:
        c = evaluator.evaluate_sigmas(rows(task), nees=False).criteria
        return {  # JSON-ready: a value that is not finite is None
            key: [float(v) if np.isfinite(v) else None for v in values]
            for key, values in (("e_rp", c.e_rp), ("failed_share", c.lost_share + c.diverged_share))
        }

    return _kept_probes(
        [r for r in results if r.tuned_on == Tuning.NONE],
        out / MATCHED_STEERING_FILE,
        seed,
        reps,
        cases,
        progress,
        desc="matched steering σ",
        on_of=lambda task: Dataset.DSA,
        basis_of=lambda task: {"sigmas": rows(task).tolist()},
        score=score,
    )


def explanations(
    entries: list[dict], out: Path, reps: int, cases: Cases, progress: bool = False
) -> dict[str, dict]:
    """Each ``standing_out`` entry traced: ``attribution.attribute`` of its σ's against the
    other tuning's on the cell's validation noise (``reps`` repetitions). Kept in
    out/attributions/ (with the ``odobench attribute`` command that reruns it) and reused while
    its σ's are the task files', its seed, repetitions and test cases the same (σ paths are
    relative to ``out``); a record of a cell no longer beyond the band is removed. Returns
    ``trace_key(entry)`` -> record."""

    def sigmas_of(spec: str):
        return load_sigmas(spec if spec == "table1" else str(out / spec))[0].tolist()

    folder, found, loaded = out / ATTRIBUTIONS, {}, {}
    for e in progress_bar(entries, desc="tracing", unit="cell", enabled=progress):
        key = trace_key(e)
        path = folder / f"{key}.json"
        on = Dataset(e["validated_on"])
        if on not in loaded:
            loaded[on] = cases(on)
        basis = {
            "seed": e["seed"],
            "reps": reps,
            "sigmas_values": sigmas_of(e["sigmas"]),
            "against_values": sigmas_of(e["against_sigmas"]),
            "test_cases": _test_cases(loaded[on]),
        }
        record = read_attribution(path)
        if (
            record is None
            or any(record.get(k) != v for k, v in basis.items())
            or not ({"swapped", "cases", "e_rp", "e_rp_reference"} <= set(record))
        ):
            traced = attribute(
                _evaluator(loaded[on], e["cell"], e["seed"], reps),
                np.array(basis["sigmas_values"]),
                np.array(basis["against_values"]),
            )
            record = {
                "format": PROBE_FORMAT,
                "cell": e["cell"],
                "ratio": e["ratio"],
                "trace": e["trace"],
                **basis,
                **traced.to_json(),
            }
            folder.mkdir(exist_ok=True)
            write_json_atomic(path, record)
        found[key] = record
    for stale in folder.glob("*.json") if folder.is_dir() else ():
        if stale.stem not in found:  # a cell no longer beyond the band
            stale.unlink()
    return found


def stored_explanations(entries: list[dict], out: Path) -> dict[str, dict]:
    """The kept traces of ``entries`` as they are in out/attributions/, checked against
    nothing (a publication whose sweeps cannot be checked against this code)."""
    found = {}
    for e in entries:
        record = read_attribution(out / ATTRIBUTIONS / f"{trace_key(e)}.json")
        if record is not None:
            found[trace_key(e)] = record
    return found
