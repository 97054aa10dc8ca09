"""Tuning and validation: PSO over the 7 log10 σ's against e_r,p on a dataset (paper VI).

``TuneSettings.optimizer`` picks PSO (the paper's, the default), CMA-ES or random search
(``optimizers``) at the same budget: particles × iterations cost evaluations.

Bounds: log10 σ ∈ [−5, 0] for all seven (σ from 10⁻⁵ to 1 in their SI units), which holds
Table 1 (10^−2.4 … 10^−0.7) and what tuning finds for every sensor class. The swarm's first
particle starts at Table 1, the others uniformly in the box (CMA-ES: its mean starts at
Table 1, its first point; random search: these are its first batch), so the result is never
worse than Table 1 on the tuning noise. Tuning noise and validation noise come from different
seed streams (``evaluation.noise_seed``).

Repetitions: the paper repeats until the error band stops growing. ``choose_reps`` doubles n
from 4 until the 95th-quantile position line of Table 1 moves by less than 5 % of its peak
(repetition k is the same draw whatever n, so n and 2n are nested).
"""

import json
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from odobench.errors import OdobenchError
from odobench.estimator.noise import TABLE1, TUNED, noise_diagonals
from odobench.optimize.tuning.evaluation import Evaluator, noise_seed
from odobench.optimize.tuning.metrics import Evaluation
from odobench.optimize.tuning.optimizers import OPTIMIZERS, make_optimizer
from odobench.optimize.tuning.pso import Bounds
from odobench.optimize.tuning.results import FORMAT_VERSION, TuneResult, sigmas_by_name
from odobench.progress import progress as progress_bar
from odobench.sim.record import Drive
from odobench.sim.sensors.config import SensorConfig
from odobench.versions import versions

# Budget limits: far beyond any useful tuning, small enough to refuse a typo before hours of work
MAX_PARTICLES = 4096
MAX_ITERATIONS = 10_000
MAX_REPS = 1000
SIGMA_RANGE = (1e-9, 1e3)  # a σ outside this (in its SI unit) is a unit or file error
DEFAULT_BOUNDS = Bounds(np.full(len(TUNED), -5.0), np.full(len(TUNED), 0.0))
REPS_START, REPS_MAX, REPS_TOL = 4, 64, 0.05


@dataclass(frozen=True)
class TuneSettings:
    particles: int = 16
    iterations: int = 20
    reps: int | str = 8  # or "auto"
    seed: int = 0
    bounds: Bounds = DEFAULT_BOUNDS
    w: float = 0.7
    c1: float = 1.5
    c2: float = 1.5
    optimizer: str = "pso"  # a key of optimizers.OPTIMIZERS; w, c1, c2 are PSO's

    def __post_init__(self):
        if self.reps != "auto" and not _count(self.reps, MAX_REPS):
            raise OdobenchError(
                f"reps must be an integer in 1..{MAX_REPS} or 'auto', got {self.reps!r}"
            )
        if not _count(self.iterations, MAX_ITERATIONS):
            raise OdobenchError(
                f"iterations must be an integer in 1..{MAX_ITERATIONS}, got {self.iterations!r}"
            )
        if not _count(self.particles, MAX_PARTICLES):
            raise OdobenchError(
                f"particles must be an integer in 1..{MAX_PARTICLES}, got {self.particles!r}"
            )
        if not isinstance(self.optimizer, str) or self.optimizer not in OPTIMIZERS:
            raise OdobenchError(
                f"optimizer must be one of {', '.join(OPTIMIZERS)}, got {self.optimizer!r}"
            )
        self.make_optimizer()  # validates the particles and swarm options for it
        noise_seed(self.seed, "tune")  # validates the seed
        if len(self.bounds.lower) != len(TUNED):
            raise OdobenchError(
                f"bounds: need {len(TUNED)} dimensions, got {len(self.bounds.lower)}"
            )

    def make_optimizer(self):
        """The optimizer these settings name, with their particles (and PSO's options)."""
        return make_optimizer(self.optimizer, self.particles, w=self.w, c1=self.c1, c2=self.c2)


def _count(value, most: int) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and 1 <= value <= most


def choose_reps(
    cases: Sequence[Drive], config: SensorConfig, *, seed: int, r_xy
) -> tuple[int, list]:
    """The smallest doubling n whose quantile line stays within 5 % when n doubles."""
    trace, n = [], REPS_START
    line = (
        Evaluator(cases, config, reps=n, seed=seed, purpose="tune", r_xy=r_xy)
        .evaluate_sigmas(TABLE1.tuned(), nees=False)
        .criteria.pos_line[0]
    )
    while n < REPS_MAX:
        wider = (
            Evaluator(cases, config, reps=2 * n, seed=seed, purpose="tune", r_xy=r_xy)
            .evaluate_sigmas(TABLE1.tuned(), nees=False)
            .criteria.pos_line[0]
        )
        change = float(np.abs(wider - line).max() / max(wider.max(), 1e-12))
        trace.append({"reps": n, "next": 2 * n, "line_change": round(change, 4)})
        if change < REPS_TOL:
            return n, trace
        n, line = 2 * n, wider
    return n, trace


sigmas_dict = sigmas_by_name  # its old name


@dataclass
class TuneOutcome:
    """record: what was found (``TuneResult``); before, after: Table 1 and the tuned σ's
    evaluated on the tuning noise; evaluator: that noise."""

    record: TuneResult
    before: Evaluation
    after: Evaluation
    evaluator: Evaluator

    @property
    def result(self) -> dict:
        """The record as JSON (result.json), for callers that still read it by key."""
        return self.record.to_json()


def tune(
    cases: Sequence[Drive],
    config: SensorConfig,
    settings: TuneSettings,
    *,
    r_xy,
    dataset: str,
    progress: bool = False,
) -> TuneOutcome:
    """The settings' optimizer (PSO by default) over log10 σ's; returns the result record
    and before/after evaluations."""
    start = time.perf_counter()
    reps, reps_trace = settings.reps, []
    if reps == "auto":
        reps, reps_trace = choose_reps(cases, config, seed=settings.seed, r_xy=r_xy)
    evaluator = Evaluator(cases, config, reps=reps, seed=settings.seed, purpose="tune", r_xy=r_xy)
    steps = 0

    def cost(x: np.ndarray) -> np.ndarray:
        nonlocal steps
        ev = evaluator.evaluate_sigmas(10.0**x, nees=False)
        steps += ev.filter_steps
        return ev.criteria.e_rp

    rng = np.random.default_rng(np.random.SeedSequence(noise_seed(settings.seed, "tune")))
    lo, hi = settings.bounds.lower, settings.bounds.upper
    init = rng.uniform(lo, hi, (settings.particles, len(TUNED)))
    table1 = np.log10(TABLE1.tuned())
    if settings.bounds.contains(table1):
        init[0] = table1
    bar = progress_bar(
        total=settings.iterations, desc=f"tuning on {dataset}", unit="iter", enabled=progress
    )

    progress_at = []  # (filter-steps, wall s) after each iteration

    def report(iteration: int, best: float) -> None:
        progress_at.append((steps, time.perf_counter() - start))
        bar.update(1)
        bar.set_postfix(e_rp=f"{best:.4f}")

    try:
        found = settings.make_optimizer().minimize(
            cost,
            settings.bounds,
            iterations=settings.iterations,
            seed=settings.seed,
            callback=report,
            init_pos=init,
        )
    finally:
        bar.close()
    tuned_sigmas = 10.0**found.best_x
    trajectory = tuple(
        {
            "iteration": i + 1,
            "best_cost": found.history[i],
            "filter_steps": int(progress_at[i][0]),
            "wall_s": round(progress_at[i][1], 3),
            "sigmas": sigmas_by_name(10.0 ** found.best_x_history[i]),
        }
        for i in range(len(found.history))
    )
    before = evaluator.evaluate_sigmas(TABLE1.tuned())
    after = evaluator.evaluate_sigmas(tuned_sigmas)
    q, r = noise_diagonals(tuned_sigmas[None])
    record = TuneResult(
        sensors=config.name,
        dataset=dataset,
        sigmas=tuned_sigmas,
        log10_sigmas=found.best_x,
        q_diag=q[0],
        r_diag=r[0],
        cost_history=tuple(found.history),
        criterion_before=before.criteria.row(),
        criterion_after=after.criteria.row(),
        wall_s=round(time.perf_counter() - start, 2),
        filter_steps=steps,
        evaluations=found.evaluations,
        particles=settings.particles,
        iterations=settings.iterations,
        reps=reps,
        reps_trace=tuple(reps_trace),
        seed=settings.seed,
        noise_seed=noise_seed(settings.seed, "tune"),
        bounds_log10=(tuple(lo.tolist()), tuple(hi.tolist())),
        pso_options={"w": settings.w, "c1": settings.c1, "c2": settings.c2},
        optimizer=settings.optimizer,
        test_cases=len(cases),
        versions=versions(),
        trajectory=trajectory,
        world={"name": evaluator.world.name, "hash": evaluator.world.content_hash},
    )
    return TuneOutcome(record, before, after, evaluator)


def resolve_reps(reps: int | str, cases, config, *, seed: int, r_xy) -> tuple[int, list]:
    """(count, trace): ``reps`` itself, or for "auto" the count ``choose_reps`` chooses on these
    test cases with this seed, and its trace."""
    if reps != "auto":
        return reps, []
    return choose_reps(cases, config, seed=seed, r_xy=r_xy)


def load_sigmas(spec: str, option: str = "--sigmas") -> tuple[np.ndarray, str]:
    """``table1`` or a tune result.json -> (7 σ's, label); errors name ``option``."""
    if spec.lower() == "table1":
        return TABLE1.tuned(), "table1"
    path = Path(spec)
    if not path.is_file():
        raise OdobenchError(f"{option}: '{spec}' is neither 'table1' nor a file")
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError, OSError) as e:
        raise OdobenchError(f"{option}: '{spec}' is not a tune result.json ({e})") from None
    if isinstance(record, dict) and record.get("format_version", FORMAT_VERSION) != FORMAT_VERSION:
        raise OdobenchError(
            f"{option}: '{spec}' is a tune result of format_version "
            f"{record['format_version']!r}; this odobench reads format_version {FORMAT_VERSION}"
        )
    sigmas = record.get("sigmas") if isinstance(record, dict) else None
    if not isinstance(sigmas, dict):
        raise OdobenchError(
            f"{option}: '{spec}' is not a tune result.json: it needs an object \"sigmas\" "
            f"with {', '.join(TUNED)}"
        )
    missing = [name for name in TUNED if name not in sigmas]
    if missing:
        raise OdobenchError(f"{option}: '{spec}': \"sigmas\" lacks {', '.join(missing)}")
    values = [sigmas[name] for name in TUNED]
    lo, hi = SIGMA_RANGE
    for name, value in zip(TUNED, values, strict=True):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise OdobenchError(f"{option}: '{spec}': {name} = {value!r} is not a number")
        # a huge integer holds no float: compare it as an integer
        inside = lo <= value <= hi if isinstance(value, int) else math.isfinite(value)
        if not (inside and lo <= value <= hi):
            shown = f"{value!r:.40}" + ("…" if len(repr(value)) > 40 else "")
            raise OdobenchError(
                f"{option}: '{spec}': {name} = {shown} must be finite and in [{lo:g}, {hi:g}]"
            )
    return np.array(values, dtype=float), str(path)


def validate(
    cases: Sequence[Drive], config: SensorConfig, sigmas: np.ndarray, *, reps: int, seed: int, r_xy
) -> Evaluation:
    """Score σ's on held-out noise (the validation seed stream)."""
    return Evaluator(
        cases, config, reps=reps, seed=seed, purpose="validate", r_xy=r_xy
    ).evaluate_sigmas(sigmas)
