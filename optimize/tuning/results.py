"""Typed results of tuning, validation, comparison and sweep tasks, and their JSON form.

Each is a frozen dataclass with ``to_json()`` (a JSON-able dict, what the command writes) and
``from_json(payload, source)`` (which refuses a payload of another ``format_version``, naming
``source``). σ's are carried as (7,) arrays in the order of ``estimator.noise.TUNED`` and
written as an object keyed by name, so a file's key order never decides which σ is which.
Criteria rows (``metrics.Criteria.row()``) are objects keyed by the criterion's name.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from odobench.errors import OdobenchError
from odobench.estimator.noise import TUNED

FORMAT_VERSION = 1  # of every type below; a change of any JSON form raises it


def check_format(payload, kind: str, source: str) -> dict:
    """``payload`` as a dict of this ``format_version``, or an error naming ``source``."""
    if not isinstance(payload, dict):
        raise OdobenchError(f"{source}: not a {kind} (not a JSON object)")
    found = payload.get("format_version")
    if found != FORMAT_VERSION:
        raise OdobenchError(
            f"{source}: a {kind} of format_version {found!r}; this odobench reads "
            f"format_version {FORMAT_VERSION} (rerun the command that wrote it)"
        )
    return payload


def sigmas_by_name(sigmas) -> dict:
    """(7,) σ's in ``TUNED`` order -> {name: σ}."""
    return {name: float(value) for name, value in zip(TUNED, sigmas, strict=True)}


def sigmas_from_names(named, source: str) -> np.ndarray:
    """{name: σ} -> (7,) in ``TUNED`` order, whatever the object's key order."""
    if not isinstance(named, dict):
        raise OdobenchError(f'{source}: "sigmas" must be an object with {", ".join(TUNED)}')
    missing = [name for name in TUNED if name not in named]
    if missing:
        raise OdobenchError(f'{source}: "sigmas" lacks {", ".join(missing)}')
    return np.array([named[name] for name in TUNED], dtype=float)


def _get(payload: dict, key: str, kind: str, source: str):
    if key not in payload:
        raise OdobenchError(f"{source}: the {kind} lacks {key!r}")
    return payload[key]


@dataclass(frozen=True, eq=False)
class TuneResult:
    """What ``tune()`` found and how: DIR/result.json of ``odobench tune``."""

    sensors: str
    dataset: str
    sigmas: np.ndarray  # (7,) in TUNED order
    log10_sigmas: np.ndarray  # (7,) the PSO's best position
    q_diag: np.ndarray
    r_diag: np.ndarray
    cost_history: tuple[float, ...]
    criterion_before: dict  # Table 1 on the tuning noise
    criterion_after: dict  # the tuned σ's on the tuning noise
    wall_s: float
    filter_steps: int
    evaluations: int
    particles: int
    iterations: int
    reps: int
    reps_trace: tuple[dict, ...]
    seed: int
    noise_seed: int
    bounds_log10: tuple[tuple[float, ...], tuple[float, ...]]
    pso_options: dict
    test_cases: int
    versions: dict
    format_version: int = field(default=FORMAT_VERSION)

    KIND = "tune result"

    def to_json(self) -> dict:
        return {
            "format_version": self.format_version,
            "sensors": self.sensors,
            "dataset": self.dataset,
            "sigmas": sigmas_by_name(self.sigmas),
            "log10_sigmas": [float(v) for v in self.log10_sigmas],
            "q_diag": [float(v) for v in self.q_diag],
            "r_diag": [float(v) for v in self.r_diag],
            "cost_history": list(self.cost_history),
            "criterion_before": dict(self.criterion_before),
            "criterion_after": dict(self.criterion_after),
            "wall_s": self.wall_s,
            "filter_steps": self.filter_steps,
            "evaluations": self.evaluations,
            "particles": self.particles,
            "iterations": self.iterations,
            "reps": self.reps,
            "reps_trace": [dict(t) for t in self.reps_trace],
            "seed": self.seed,
            "noise_seed": self.noise_seed,
            "bounds_log10": [list(self.bounds_log10[0]), list(self.bounds_log10[1])],
            "pso_options": dict(self.pso_options),
            "test_cases": self.test_cases,
            "versions": dict(self.versions),
        }

    @classmethod
    def from_json(cls, payload, source: str = "tune result") -> "TuneResult":
        payload = check_format(payload, cls.KIND, source)

        def get(key):
            return _get(payload, key, cls.KIND, source)

        lo, hi = get("bounds_log10")
        return cls(
            sensors=get("sensors"),
            dataset=get("dataset"),
            sigmas=sigmas_from_names(get("sigmas"), source),
            log10_sigmas=np.array(get("log10_sigmas"), dtype=float),
            q_diag=np.array(get("q_diag"), dtype=float),
            r_diag=np.array(get("r_diag"), dtype=float),
            cost_history=tuple(get("cost_history")),
            criterion_before=dict(get("criterion_before")),
            criterion_after=dict(get("criterion_after")),
            wall_s=get("wall_s"),
            filter_steps=get("filter_steps"),
            evaluations=get("evaluations"),
            particles=get("particles"),
            iterations=get("iterations"),
            reps=get("reps"),
            reps_trace=tuple(get("reps_trace")),
            seed=get("seed"),
            noise_seed=get("noise_seed"),
            bounds_log10=(tuple(lo), tuple(hi)),
            pso_options=dict(get("pso_options")),
            test_cases=get("test_cases"),
            versions=dict(get("versions")),
        )


@dataclass(frozen=True)
class ValidationResult:
    """One set of σ's scored on held-out noise: what ``odobench validate --json`` prints (the
    criteria and the χ² expectations of the mean NIS and NEES, side by side)."""

    criteria: dict  # Criteria.row()
    expected: dict  # {"nis_expected": …, "nees_expected": …}
    format_version: int = FORMAT_VERSION

    KIND = "validation result"

    def to_json(self) -> dict:
        return {**self.criteria, **self.expected, "format_version": self.format_version}

    @classmethod
    def from_json(cls, payload, source: str = "validation result") -> "ValidationResult":
        payload = check_format(payload, cls.KIND, source)
        expected = {k: v for k, v in payload.items() if k.endswith("_expected")}
        rest = {k: v for k, v in payload.items() if k not in expected and k != "format_version"}
        return cls(criteria=rest, expected=expected)


@dataclass(frozen=True)
class ComparisonResult:
    """Tuned on DSE vs on DSA, both and Table 1 validated on both: DIR/compare.json.
    ``validation[on][candidate]`` is a criteria row (candidates: table1, DSE-tuned,
    DSA-tuned); ``tuning[dataset]`` holds wall_s and filter_steps."""

    sensors: str
    tuning: dict
    validation: dict
    chi2_expectations: dict
    settings: dict  # particles, iterations, reps (each tuning's and the validation's), seed
    format_version: int = FORMAT_VERSION

    KIND = "comparison"

    @property
    def effort_ratio(self) -> dict:
        """DSE's tuning effort over DSA's."""
        dse, dsa = self.tuning["DSE"], self.tuning["DSA"]
        return {
            "wall_s": round(dse["wall_s"] / dsa["wall_s"], 3),
            "filter_steps": round(dse["filter_steps"] / dsa["filter_steps"], 3),
        }

    def to_json(self) -> dict:
        return {
            "format_version": self.format_version,
            "sensors": self.sensors,
            "tuning": self.tuning,
            "validation": self.validation,
            "chi2_expectations": self.chi2_expectations,
            "effort_ratio_DSE_to_DSA": self.effort_ratio,
            "settings": self.settings,
        }

    @classmethod
    def from_json(cls, payload, source: str = "comparison") -> "ComparisonResult":
        payload = check_format(payload, cls.KIND, source)
        keys = ("sensors", "tuning", "validation", "chi2_expectations", "settings")
        return cls(**{k: _get(payload, k, cls.KIND, source) for k in keys})


@dataclass(frozen=True)
class SweepTask:
    """One sweep task: tune the cell [wheel, steer, gyro] on ``tuned_on`` (or not: "none")
    with the budget, validate on DSA and DSE."""

    name: str
    cell: tuple[int, int, int]
    tuned_on: str  # none | DSE | DSA
    seed: int
    particles: int
    iterations: int
    reps: int

    @property
    def budget(self) -> dict:
        return {"particles": self.particles, "iterations": self.iterations, "reps": self.reps}


@dataclass(frozen=True, eq=False)
class TaskResult:
    """A sweep task's result: DIR/tasks/<name>.json. ``tuning`` (None for "none"): wall_s,
    filter_steps, criterion_after, cost_history; ``validation[on]``: a criteria row."""

    name: str
    cell: tuple[int, int, int]
    tuned_on: str
    seed: int
    budget: dict
    tuning: dict | None
    sigmas: np.ndarray  # (7,) in TUNED order
    validation: dict
    format_version: int = FORMAT_VERSION

    KIND = "sweep task file"

    def to_json(self) -> dict:
        return {
            "format_version": self.format_version,
            "name": self.name,
            "cell": list(self.cell),
            "tuned_on": self.tuned_on,
            "seed": self.seed,
            "budget": dict(self.budget),
            "tuning": self.tuning,
            "sigmas": sigmas_by_name(self.sigmas),
            "validation": self.validation,
        }

    @classmethod
    def from_json(cls, payload, source: str = "sweep task file") -> "TaskResult":
        payload = check_format(payload, cls.KIND, source)

        def get(key):
            return _get(payload, key, cls.KIND, source)

        sigmas = sigmas_from_names(get("sigmas"), source)
        if not all(math.isfinite(v) and v > 0 for v in sigmas):
            raise OdobenchError(f"{source}: holds σ's that are not finite numbers > 0")
        return cls(
            name=get("name"),
            cell=tuple(get("cell")),
            tuned_on=get("tuned_on"),
            seed=get("seed"),
            budget=get("budget"),
            tuning=get("tuning"),
            sigmas=sigmas,
            validation=get("validation"),
        )
