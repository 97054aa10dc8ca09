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
from odobench.optimize.tuning.seeds import median_interval, paired_ratio
from odobench.optimize.tuning.tunings import OPTIMIZED, Tuning
from odobench.sim.datasets import TUNED_ON, VALIDATED_ON

FORMAT_VERSION = 1  # of every type below but the comparison (COMPARISON_FORMAT_VERSION)


def check_format(payload, kind: str, source: str, version: int = FORMAT_VERSION) -> dict:
    """``payload`` as a dict of format_version ``version``, or an error naming ``source``."""
    if not isinstance(payload, dict):
        raise OdobenchError(f"{source}: not a {kind} (not a JSON object)")
    found = payload.get("format_version")
    if found != version:
        raise OdobenchError(
            f"{source}: a {kind} of format_version {found!r}; this odobench reads "
            f"format_version {version} (rerun the command that wrote it)"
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
    # after each PSO iteration: iteration, best_cost (the tuning criterion), filter_steps and
    # wall_s spent so far, and the global best σ's (what a run of that many iterations finds)
    trajectory: tuple[dict, ...] = ()
    # which optimizer ran (optimizers.OPTIMIZERS); results written before it was recorded
    # were all PSO's; pso_options are the settings' w, c1, c2 whichever ran
    optimizer: str = "pso"
    # the world it was tuned in (``World.record()`` without the world itself: name, hash);
    # None in results written before worlds were recorded
    world: dict | None = None
    format_version: int = field(default=FORMAT_VERSION)

    KIND = "tune result"

    def sigmas_at(self, iteration: int) -> np.ndarray:
        """The best σ's after ``iteration`` (1-based) PSO iterations, (7,) in TUNED order."""
        if not 1 <= iteration <= len(self.trajectory):
            raise OdobenchError(
                f"{self.KIND}: no snapshot at iteration {iteration} "
                f"(it holds 1..{len(self.trajectory)})"
            )
        return sigmas_from_names(self.trajectory[iteration - 1]["sigmas"], self.KIND)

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
            "optimizer": self.optimizer,
            "world": self.world,
            "test_cases": self.test_cases,
            "versions": dict(self.versions),
            "trajectory": [dict(t) for t in self.trajectory],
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
            trajectory=tuple(payload.get("trajectory", ())),  # absent in older results
            optimizer=payload.get("optimizer", "pso"),  # absent in older results: PSO's
            world=payload.get("world"),
        )


@dataclass(frozen=True)
class ValidationResult:
    """One set of σ's scored on held-out noise: what ``odobench validate --json`` prints and
    writes to validate.json (the criteria and the χ² expectations of the mean NIS and NEES,
    side by side, and what was validated: ``about``)."""

    criteria: dict  # Criteria.row()
    expected: dict  # {"nis_expected": …, "nees_expected": …}
    # sensors, dataset, sigmas (table1 or the result.json), seed, reps, reps_trace (the
    # choice of --reps auto, else empty), test_cases; absent from older outputs
    about: dict = field(default_factory=dict)
    format_version: int = FORMAT_VERSION

    KIND = "validation result"
    ABOUT = ("sensors", "world", "dataset", "sigmas", "seed", "reps", "reps_trace", "test_cases")

    def to_json(self) -> dict:
        return {
            "format_version": self.format_version,
            **self.about,
            **self.criteria,
            **self.expected,
        }

    @classmethod
    def from_json(cls, payload, source: str = "validation result") -> "ValidationResult":
        payload = check_format(payload, cls.KIND, source)
        expected = {k: v for k, v in payload.items() if k.endswith("_expected")}
        about = {k: payload[k] for k in cls.ABOUT if k in payload}
        rest = {
            k: v
            for k, v in payload.items()
            if k not in expected and k not in about and k != "format_version"
        }
        return cls(criteria=rest, expected=expected, about=about)


# compare.json changed form (seeds, intervals, pairing) at 2; the other types are at 1
COMPARISON_FORMAT_VERSION = 2
COMPARISON_METRICS = (
    "e_rp",
    "e_rtheta_deg_per_m",
    "end_pos_mean_m",
    "end_pos_median_m",
    "end_pos_p95_m",
    "end_yaw_mean_deg",
    "lost_share",
)
CANDIDATES = tuple(t.candidate for t in (Tuning.NONE, *OPTIMIZED))  # table1, DSE-tuned, DSA-tuned
WITHIN = 0.2  # "DSE-tuned within 20 % of DSA-tuned": e_rp ratio ≤ 1.2


@dataclass(frozen=True)
class SeedComparison:
    """One seed of ``odobench compare``: ``validation[on][candidate]`` a criteria row (all
    three candidates on that seed's validation noise of ``on``); ``tuning[dataset]``:
    wall_s, filter_steps, reps."""

    seed: int
    validation: dict
    tuning: dict

    def to_json(self) -> dict:
        return {"seed": self.seed, "validation": self.validation, "tuning": self.tuning}

    @classmethod
    def from_json(cls, payload, source: str) -> "SeedComparison":
        if not isinstance(payload, dict):
            raise OdobenchError(f"{source}: a seed's comparison must be an object")
        keys = ("seed", "validation", "tuning")
        return cls(**{k: _get(payload, k, "seed comparison", source) for k in keys})


def over_seeds(values) -> dict:
    """median, lo, hi over seeds and the per-seed values."""
    return {**median_interval(values).to_json(), "per_seed": [float(v) for v in values]}


@dataclass(frozen=True)
class ComparisonResult:
    """Tuned on DSE vs on DSA over seeds, both and Table 1 validated on both: DIR/compare.json.

    ``runs[cfg]``: one ``SeedComparison`` per seed. The JSON adds, per cfg, the median and
    90 % bootstrap interval over seeds of each ``COMPARISON_METRICS`` per validation set and
    candidate, the paired ratio e_rp(DSE-tuned) / e_rp(DSA-tuned) per validation set (same
    validation noise per seed) and the tuning cost per dataset; ``from_json`` reads the runs
    back and recomputes them."""

    budget: dict  # particles, iterations, reps (as given)
    runs: dict  # cfg -> tuple[SeedComparison, ...]
    chi2_expectations: dict
    format_version: int = COMPARISON_FORMAT_VERSION

    KIND = "comparison"

    def summary(self, cfg: str) -> dict:
        runs = self.runs[cfg]
        validation = {
            on: {
                c: {
                    m: over_seeds([r.validation[on][c][m] for r in runs])
                    for m in COMPARISON_METRICS
                }
                for c in CANDIDATES
            }
            for on in VALIDATED_ON
        }
        paired = {
            on: paired_ratio(
                [r.validation[on]["DSE-tuned"]["e_rp"] for r in runs],
                [r.validation[on]["DSA-tuned"]["e_rp"] for r in runs],
                WITHIN,
            ).to_json()
            for on in VALIDATED_ON
        }
        tuning = {}
        for d in TUNED_ON:
            tuning[d] = {}
            for key in ("filter_steps", "wall_s"):
                values = [r.tuning[d][key] for r in runs]
                tuning[d][key] = float(np.median(values))
                tuning[d][f"{key}_per_seed"] = values
            tuning[d]["reps_per_seed"] = [r.tuning[d]["reps"] for r in runs]
        effort = {
            key: paired_ratio(
                [r.tuning["DSE"][key] for r in runs], [r.tuning["DSA"][key] for r in runs]
            ).ratio.to_json()
            for key in ("filter_steps", "wall_s")
        }
        return {
            "validation": validation,
            "paired": paired,
            "tuning": tuning,
            "effort_ratio_DSE_to_DSA": effort,
            "per_seed": [r.to_json() for r in runs],
        }

    def to_json(self) -> dict:
        seeds = {len(v) for v in self.runs.values()}
        return {
            "format_version": self.format_version,
            "seeds": seeds.pop() if len(seeds) == 1 else sorted(seeds),
            "budget": dict(self.budget),
            "chi2_expectations": dict(self.chi2_expectations),
            "sensors": {cfg: self.summary(cfg) for cfg in self.runs},
        }

    @classmethod
    def from_json(cls, payload, source: str = "comparison") -> "ComparisonResult":
        payload = check_format(payload, cls.KIND, source, COMPARISON_FORMAT_VERSION)
        sensors = _get(payload, "sensors", cls.KIND, source)
        if not isinstance(sensors, dict):
            raise OdobenchError(f'{source}: "sensors" must be an object')
        runs = {
            cfg: tuple(
                SeedComparison.from_json(r, source)
                for r in _get(entry, "per_seed", cls.KIND, source)
            )
            for cfg, entry in sensors.items()
        }
        return cls(
            budget=_get(payload, "budget", cls.KIND, source),
            runs=runs,
            chi2_expectations=_get(payload, "chi2_expectations", cls.KIND, source),
        )


BUDGETS = ("iters/2", "default", "iters*2", "reps/2", "reps*2")


@dataclass(frozen=True)
class BudgetStudyResult:
    """``odobench budget``: DIR/budget.json. Per seed (``runs``, a list of dicts): ``budgets``
    {name: {particles, iterations, reps, filter_steps, wall_s, validation {on: criteria
    row}}} for ``BUDGETS`` (the iteration budgets are snapshots of one run at twice the
    default iterations; all validated on the seed's same validation noise) and
    ``convergence`` {run: [{iteration, best_cost, filter_steps, wall_s}]}. The JSON adds per
    budget the median and interval over seeds of the validated e_rp, filter-steps and wall
    time, and the paired ratio of e_rp to the default budget's."""

    sensors: str
    budget: dict  # the default budget: particles, iterations, reps
    runs: tuple[dict, ...]
    format_version: int = COMPARISON_FORMAT_VERSION

    KIND = "budget study"

    def summary(self) -> dict:
        out = {}
        for name in BUDGETS:
            per = [r["budgets"][name] for r in self.runs]
            ref = [r["budgets"]["default"] for r in self.runs]
            out[name] = {
                "particles": per[0]["particles"],
                "iterations": per[0]["iterations"],
                "reps": per[0]["reps"],
                "validation": {
                    on: {"e_rp": over_seeds([b["validation"][on]["e_rp"] for b in per])}
                    for on in VALIDATED_ON
                },
                "paired_to_default": {
                    on: paired_ratio(
                        [b["validation"][on]["e_rp"] for b in per],
                        [b["validation"][on]["e_rp"] for b in ref],
                        WITHIN,
                    ).to_json()
                    for on in VALIDATED_ON
                },
                "filter_steps": over_seeds([b["filter_steps"] for b in per]),
                "wall_s": over_seeds([b["wall_s"] for b in per]),
            }
        return out

    def to_json(self) -> dict:
        return {
            "format_version": self.format_version,
            "sensors": self.sensors,
            "seeds": len(self.runs),
            "budget": dict(self.budget),
            "budgets": self.summary(),
            "per_seed": [dict(r) for r in self.runs],
        }

    @classmethod
    def from_json(cls, payload, source: str = "budget study") -> "BudgetStudyResult":
        payload = check_format(payload, cls.KIND, source, COMPARISON_FORMAT_VERSION)
        return cls(
            sensors=_get(payload, "sensors", cls.KIND, source),
            budget=_get(payload, "budget", cls.KIND, source),
            runs=tuple(_get(payload, "per_seed", cls.KIND, source)),
        )


CLOSE_TO_BEST = 0.05  # "within 5 % of the best found"


def steps_to_reach(trajectory, target: float, key: str = "filter_steps") -> int | None:
    """``key`` (filter_steps or iteration) at the first iteration whose best criterion is
    ≤ target (None: never)."""
    for t in trajectory:
        if t["best_cost"] <= target:
            return int(t[key])
    return None


def _reach_summary(reach: list) -> dict:
    reached = [v for v in reach if v is not None]
    stats = (
        {k: v for k, v in over_seeds(reached).items() if k != "per_seed"}
        if reached
        else {"median": None, "lo": None, "hi": None}
    )
    return {"reached_share": len(reached) / len(reach), "per_seed": reach, **stats}


@dataclass(frozen=True)
class OptimizerStudyResult:
    """``odobench optimizers``: DIR/optimizers.json. ``runs[cfg]``: per seed a dict
    {seed, optimizers {name: {filter_steps, wall_s, tuning_criterion, validation {on: criteria
    row}, trajectory [{iteration, best_cost, filter_steps, wall_s}]}}}, every optimizer of a
    seed on the same tuning and validation noise. The JSON adds per cfg and optimizer the
    median and interval over seeds of the tuning criterion and the validated e_rp, their
    paired ratios to ``reference``'s (PSO), and the filter-steps and cost evaluations to come
    within ``CLOSE_TO_BEST`` of the best criterion any optimizer found on that seed (over the
    seeds that got there, with their share). Every optimizer gets the same evaluations
    (particles × iterations); the filter-steps differ a little, as filters that are lost or
    diverge stop early."""

    budget: dict  # particles, iterations, reps, seed
    optimizers: tuple[str, ...]
    runs: dict  # cfg -> tuple[dict, ...]
    reference: str = "pso"
    format_version: int = COMPARISON_FORMAT_VERSION

    KIND = "optimizer study"

    def summary(self, cfg: str) -> dict:
        runs = self.runs[cfg]
        best = [min(r["optimizers"][n]["tuning_criterion"] for n in self.optimizers) for r in runs]
        out = {}
        for name in self.optimizers:
            per = [r["optimizers"][name] for r in runs]
            ref = [r["optimizers"][self.reference] for r in runs]
            targets = [(1.0 + CLOSE_TO_BEST) * b for b in best]
            steps = [steps_to_reach(o["trajectory"], t) for o, t in zip(per, targets, strict=True)]
            iters = [
                steps_to_reach(o["trajectory"], t, "iteration")
                for o, t in zip(per, targets, strict=True)
            ]
            particles = self.budget["particles"]
            evaluations = [None if i is None else i * particles for i in iters]
            out[name] = {
                "tuning_criterion": over_seeds([o["tuning_criterion"] for o in per]),
                "tuning_criterion_to_best": over_seeds(
                    [o["tuning_criterion"] / b for o, b in zip(per, best, strict=True)]
                ),
                "paired_to_reference": {
                    "tuning": paired_ratio(
                        [o["tuning_criterion"] for o in per],
                        [o["tuning_criterion"] for o in ref],
                        WITHIN,
                    ).to_json(),
                    **{
                        on: paired_ratio(
                            [o["validation"][on]["e_rp"] for o in per],
                            [o["validation"][on]["e_rp"] for o in ref],
                            WITHIN,
                        ).to_json()
                        for on in VALIDATED_ON
                    },
                },
                "validation": {
                    on: {"e_rp": over_seeds([o["validation"][on]["e_rp"] for o in per])}
                    for on in VALIDATED_ON
                },
                "steps_to_within_5pct_of_best": _reach_summary(steps),
                "evaluations_to_within_5pct_of_best": _reach_summary(evaluations),
                "filter_steps": over_seeds([o["filter_steps"] for o in per]),
                "wall_s": over_seeds([o["wall_s"] for o in per]),
            }
        return out

    def to_json(self) -> dict:
        seeds = {len(v) for v in self.runs.values()}
        return {
            "format_version": self.format_version,
            "seeds": seeds.pop() if len(seeds) == 1 else sorted(seeds),
            "budget": dict(self.budget),
            "optimizers": list(self.optimizers),
            "reference": self.reference,
            "sensors": {
                cfg: {"optimizers": self.summary(cfg), "per_seed": [dict(r) for r in runs]}
                for cfg, runs in self.runs.items()
            },
        }

    @classmethod
    def from_json(cls, payload, source: str = "optimizer study") -> "OptimizerStudyResult":
        payload = check_format(payload, cls.KIND, source, COMPARISON_FORMAT_VERSION)
        sensors = _get(payload, "sensors", cls.KIND, source)
        if not isinstance(sensors, dict):
            raise OdobenchError(f'{source}: "sensors" must be an object')
        names = tuple(_get(payload, "optimizers", cls.KIND, source))
        reference = _get(payload, "reference", cls.KIND, source)
        if reference not in names:
            raise OdobenchError(f"{source}: the reference {reference!r} is not among {names}")
        runs = {
            cfg: tuple(_get(entry, "per_seed", cls.KIND, source)) for cfg, entry in sensors.items()
        }
        for cfg, seeds in runs.items():
            for run in seeds:
                got = run.get("optimizers") if isinstance(run, dict) else None
                if not isinstance(got, dict) or set(got) != set(names):
                    raise OdobenchError(
                        f"{source}: {cfg}: every seed must hold the optimizers {list(names)}"
                    )
        return cls(
            budget=_get(payload, "budget", cls.KIND, source),
            optimizers=names,
            runs=runs,
            reference=reference,
        )


# held-out noise repetitions per test case a sweep validates on, whatever its tuning's budget:
# every budget of a cell is validated on the same noise
VALIDATION_REPS = 8


def _with_validation_reps(budget):
    """A task file's budget; one written before validation had repetitions of its own was
    validated with its tuning's."""
    if isinstance(budget, dict) and "validation_reps" not in budget and "reps" in budget:
        return {**budget, "validation_reps": budget["reps"]}
    return budget


@dataclass(frozen=True)
class SweepTask:
    """One sweep task: tune the cell [wheel, steer, gyro] on ``tuned_on`` (or not: "none")
    with the budget, validate on DSA and DSE with ``validation_reps`` repetitions."""

    name: str
    cell: tuple[int, int, int]
    tuned_on: str  # none | DSE | DSA
    seed: int
    particles: int
    iterations: int
    reps: int
    optimizer: str = "pso"  # optimizers.OPTIMIZERS
    world: str = "realistic"  # a world's name or file (sim.world.load_world)
    world_hash: str = ""  # its content hash: a task file of another world is another task's
    validation_reps: int = VALIDATION_REPS

    @property
    def budget(self) -> dict:
        return {
            "particles": self.particles,
            "iterations": self.iterations,
            "reps": self.reps,
            "validation_reps": self.validation_reps,
        }


@dataclass(frozen=True, eq=False)
class TaskResult:
    """A sweep task's result: DIR/tasks/<name>.json. ``tuning`` (None for "none"): wall_s,
    filter_steps, criterion_after, cost_history; ``validation[on]``: a criteria row;
    ``optimizer``: the task's (files written before it was recorded were all PSO's)."""

    name: str
    cell: tuple[int, int, int]
    tuned_on: str
    seed: int
    budget: dict
    tuning: dict | None
    sigmas: np.ndarray  # (7,) in TUNED order
    validation: dict
    optimizer: str = "pso"
    # the world it ran in: name and content hash (None in files written before worlds)
    world: dict | None = None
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
            "optimizer": self.optimizer,
            "world": self.world,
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
            budget=_with_validation_reps(get("budget")),
            tuning=get("tuning"),
            sigmas=sigmas,
            validation=get("validation"),
            optimizer=payload.get("optimizer", "pso"),  # absent in older files: PSO's
            world=payload.get("world"),
        )
