"""The error budget: what each error source of a world costs the tuned odometry.

For a sensor configuration and a world, every source the world has switched on is scored
twice: alone over the paper's sensor models (``World.only``) and as the one missing from the
whole world (``World.without``); beside them the whole world and the paper's (the class
noise alone). Each entry is a DSE tuning (PSO at the given budget) validated on DSA's
held-out noise, for every seed. All entries of one seed share their noise: each source draws
from its own random streams (``sim.sensors.fleet``), so an entry differs from another in its
sources alone, and their ratios are paired.

A tuning moves with its seed as much as with a source (PSO lands on σ's that differ by
decades between seeds of one entry), so every entry is also validated with the σ's the whole
world's tuning of the same seed found: with the σ's and the noise the same, what differs is
the source alone ("fixed σ's": what a source costs a filter tuned for the whole world).

A task is one (entry, seed): its result is kept in DIR/tasks/<entry>.seed-<k>.json, and its
validation with the whole world's σ's in DIR/fixed/<entry>.seed-<k>.json, written
atomically, so a run that stops resumes where it was; a file of another configuration,
world or budget is another task's and is refused.
"""

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np

from odobench.errors import OdobenchError
from odobench.estimator.ukf import compile_kernel
from odobench.optimize.report.errorbudget import budget_figure, write_budget_markdown
from odobench.optimize.tuning.evaluation import Evaluator
from odobench.optimize.tuning.metrics import pose_errors
from odobench.optimize.tuning.results import sigmas_from_names
from odobench.optimize.tuning.seeds import median_interval, paired_ratio
from odobench.optimize.tuning.sweep import connect
from odobench.optimize.tuning.tune import TuneSettings, tune
from odobench.progress import progress as progress_bar
from odobench.sim.datasets import Dataset, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.files import write_json_atomic
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.world import World, load_world

FORMAT_VERSION = 1
METRICS = (
    "e_rp",
    "e_rtheta_deg_per_m",
    "end_pos_mean_m",
    "end_pos_median_m",
    "end_pos_p95_m",
    "end_yaw_mean_deg",
    "end_yaw_median_deg",
    "end_yaw_p95_deg",
)
TUNED_ON, VALIDATED_ON = Dataset.DSE, Dataset.DSA


@dataclass(frozen=True)
class Entry:
    """One world of the budget: ``label`` (``all``, ``paper``, ``only:SOURCE``,
    ``without:SOURCE``), the source it is about (None for the two ends) and the world."""

    label: str
    source: str | None
    world: World

    @property
    def slug(self) -> str:
        return self.label.replace(":", "-")


def entries(world: World) -> list[Entry]:
    """The whole world, the paper's, and each source alone and left out."""
    out = [Entry("all", None, world), Entry("paper", None, load_world("paper"))]
    for source in world.sources_on():
        out.append(Entry(f"only:{source}", source, world.only(source)))
        out.append(Entry(f"without:{source}", source, world.without(source)))
    return out


@dataclass(frozen=True)
class BudgetTask:
    """One entry on one seed, with the tuning budget; what a task file must match."""

    sensors: str
    entry: Entry
    seed: int
    particles: int
    iterations: int
    reps: int
    optimizer: str = "pso"

    @property
    def name(self) -> str:
        return f"{self.entry.slug}.seed-{self.seed}"

    def identity(self) -> dict:
        return {
            "sensors": self.sensors,
            "entry": self.entry.label,
            "world_hash": self.entry.world.content_hash,
            "seed": self.seed,
            "budget": {
                "particles": self.particles,
                "iterations": self.iterations,
                "reps": self.reps,
                "optimizer": self.optimizer,
            },
        }


def _validated(config, world: World, sigmas: np.ndarray, seed: int, reps: int, cache) -> dict:
    """The METRICS (and the consistency figures) of σ's (7,) on DSA's held-out noise."""
    cases = load_dataset(VALIDATED_ON, cache=cache, world=world).cases
    r_xy = default_vehicle().geometry.r_xy
    evaluator = Evaluator(cases, config, reps=reps, seed=seed, purpose="validate", r_xy=r_xy)
    scored = evaluator.evaluate_sigmas(sigmas[None])
    row = scored.criteria.row()
    _, yaw = pose_errors(scored.poses[0][:, -1], evaluator.truth[:, -1])
    row["end_yaw_median_deg"] = float(np.median(yaw))
    return {k: row[k] for k in METRICS} | {
        k: row[k] for k in ("nis_mean", "nees_mean", "lost_share") if k in row
    }


def _single_threaded(job):
    """Run ``job()`` on one numba thread: the parallelism comes from the workers."""
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        return job()
    finally:
        numba.set_num_threads(threads)


def run_budget_task(task: BudgetTask, cache=None) -> dict:
    """Tune on DSE in the entry's world, validate on DSA: the task file's payload."""
    config = SensorConfig.parse(task.sensors)
    world = task.entry.world
    settings = TuneSettings(
        particles=task.particles,
        iterations=task.iterations,
        reps=task.reps,
        seed=task.seed,
        optimizer=task.optimizer,
    )

    def job():
        tuned = tune(
            load_dataset(TUNED_ON, cache=cache, world=world).cases,
            config,
            settings,
            r_xy=default_vehicle().geometry.r_xy,
            dataset=str(TUNED_ON),
        )
        sigmas = tuned.record.sigmas
        return tuned, _validated(config, world, sigmas, task.seed, task.reps, cache)

    tuned, row = _single_threaded(job)
    return {
        "format_version": FORMAT_VERSION,
        **task.identity(),
        "world": {**world.label(), "sources": world.sources_on()},
        "sigmas": tuned.record.to_json()["sigmas"],
        "validation": row,
    }


def run_fixed_task(task: BudgetTask, sigmas_payload: dict, cache=None) -> dict:
    """Validate on DSA in the entry's world with the σ's of ``sigmas_payload`` (the whole
    world's task file of the same seed): the fixed-σ file's payload."""
    config = SensorConfig.parse(task.sensors)
    sigmas = sigmas_from_names(sigmas_payload["sigmas"], "error budget")
    row = _single_threaded(
        lambda: _validated(config, task.entry.world, sigmas, task.seed, task.reps, cache)
    )
    return {
        "format_version": FORMAT_VERSION,
        **task.identity(),
        "sigmas_of": f"all.seed-{task.seed}",
        "sigmas": sigmas_payload["sigmas"],
        "validation": row,
    }


def task_key(task: BudgetTask, kind: str = "tasks") -> str:
    """The task's Dask key: its name, its kind and a digest of what defines it."""
    digest = hashlib.sha1(json.dumps(task.identity(), sort_keys=True).encode()).hexdigest()
    return f"odobench-budget-{kind}-{task.name}-{digest[:12]}"


def task_problem(payload, task: BudgetTask) -> str | None:
    """What makes a task file's payload not ``task``'s, or None."""
    if not isinstance(payload, dict) or payload.get("format_version") != FORMAT_VERSION:
        return "is not an error-budget task file of this format"
    found = {k: payload.get(k) for k in task.identity()}
    if found != json.loads(json.dumps(task.identity())):
        return f"belongs to another task ({found})"
    row = payload.get("validation")
    if not isinstance(row, dict) or not all(
        isinstance(row.get(k), (int, float)) and math.isfinite(row[k]) for k in METRICS
    ):
        return "has no finite validation"
    return None


class BudgetDir:
    """DIR/tasks/*.json (the tunings) and DIR/fixed/*.json (the whole world's σ's) of one
    error budget."""

    KINDS = ("tasks", "fixed")

    def __init__(self, path: Path):
        self.path = Path(path)

    def task_path(self, task: BudgetTask, kind: str = "tasks") -> Path:
        return self.path / kind / f"{task.name}.json"

    def load(self, task: BudgetTask, kind: str = "tasks") -> dict | None:
        """The task's kept result, or None (a file of another task is an error: it is not
        overwritten silently)."""
        path = self.task_path(task, kind)
        if not path.exists():
            return None
        try:
            payload = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
            raise OdobenchError(
                f"error budget: '{path}' is unreadable ({e}); move it aside"
            ) from None
        problem = task_problem(payload, task)
        if problem:
            raise OdobenchError(f"error budget: '{path}' {problem}; use another --out")
        return payload

    def save(self, task: BudgetTask, payload: dict, kind: str = "tasks") -> None:
        path = self.task_path(task, kind)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_json_atomic(path, payload)


def run_error_budget(
    tasks: list[BudgetTask], out: Path, *, client=None, cache=None, progress: bool = False
) -> tuple[dict[str, dict], dict[str, dict]]:
    """Every task's payloads by name, (tuned, fixed σ's): kept ones loaded, the others run
    (on the Dask ``client``, else here) and kept as they finish. The fixed-σ validations run
    once the whole world's tuning of their seed is there (its own is its tuned one)."""
    folder = BudgetDir(out)
    tuned = {t.name: p for t in tasks if (p := folder.load(t)) is not None}
    fixed = {t.name: p for t in tasks if (p := folder.load(t, "fixed")) is not None}
    whole = {t.seed: t for t in tasks if t.entry.label == "all"}
    if set(whole) != {t.seed for t in tasks}:
        raise OdobenchError("error budget: every seed needs its whole-world entry ('all')")
    bar = progress_bar(total=2 * len(tasks), desc="error budget", unit="task", enabled=progress)
    bar.update(len(tuned) + len(fixed))

    def run(jobs: list[tuple[BudgetTask, str, tuple]]) -> None:
        if client is not None and jobs:
            from distributed import as_completed  # dask: an optional heavy dependency

            compile_kernel()  # local workers load the compiled kernel instead of compiling it
            futures = {
                client.submit(fn, t, *args, key=task_key(t, kind)): (t, kind)
                for t, kind, (fn, *args) in jobs
            }
            finished = ((*futures[f], f.result()) for f in as_completed(futures))
        else:
            finished = ((t, kind, fn(t, *args)) for t, kind, (fn, *args) in jobs)
        for task, kind, payload in finished:
            folder.save(task, payload, kind)
            (tuned if kind == "tasks" else fixed)[task.name] = payload
            bar.update(1)

    run([(t, "tasks", (run_budget_task, cache)) for t in tasks if t.name not in tuned])
    for t in tasks:  # the whole world's own: its tuned validation is the fixed one
        if t.entry.label == "all" and t.name not in fixed:
            fixed[t.name] = {**tuned[t.name], "sigmas_of": t.name}
            folder.save(t, fixed[t.name], "fixed")
            bar.update(1)
    run(
        [
            (t, "fixed", (run_fixed_task, tuned[whole[t.seed].name], cache))
            for t in tasks
            if t.name not in fixed
        ]
    )
    bar.close()
    return tuned, fixed


def summarize(tasks: list[BudgetTask], tuned: dict[str, dict], fixed: dict[str, dict]) -> dict:
    """Per entry: each metric's median with its interval over seeds and each seed's value,
    retuned (``metrics``) and with the whole world's σ's (``fixed``), and the paired ratios of
    e_rp and the end errors to the whole world (``without``) or to the paper's (``only``)."""
    by_entry: dict[str, list[BudgetTask]] = {}
    for t in tasks:
        by_entry.setdefault(t.entry.label, []).append(t)

    def values(payloads: dict, label: str, metric: str) -> np.ndarray:
        ts = sorted(by_entry[label], key=lambda t: t.seed)
        return np.array([payloads[t.name]["validation"][metric] for t in ts])

    def view(payloads: dict, label: str) -> dict:
        out = {
            "metrics": {m: median_interval(values(payloads, label, m)).to_json() for m in METRICS},
            "per_seed": {m: values(payloads, label, m).tolist() for m in METRICS},
        }
        if label not in ("all", "paper"):
            reference = "paper" if label.startswith("only:") else "all"
            out["ratios"] = {
                m: paired_ratio(
                    values(payloads, label, m), values(payloads, reference, m)
                ).to_json()
                for m in ("e_rp", "end_pos_mean_m", "end_yaw_mean_deg")
            }
        return out

    out = {}
    for label, ts in by_entry.items():
        entry = ts[0].entry
        row = {
            "source": entry.source,
            "world": entry.world.label(),
            "seeds": sorted(t.seed for t in ts),
            **view(tuned, label),
            "fixed": view(fixed, label),
        }
        if label not in ("all", "paper"):
            row["paired_to"] = "paper" if label.startswith("only:") else "all"
        out[label] = row
    return out


@dataclass(frozen=True)
class ErrorBudgetSpec:
    """The error budget of ``config`` in ``world``: ``sources`` None for all it switches on, an
    empty tuple for none (the whole world and the paper's alone: a prediction of the vehicle),
    else those; each entry tuned with ``settings`` (reps a count) on every seed; tasks on the
    Dask scheduler at ``scheduler`` or a local cluster of ``workers``; outputs under ``out``
    (claimed by the caller); ``command``: the command line the report names."""

    config: SensorConfig
    world: World
    settings: TuneSettings
    seeds: tuple[int, ...]
    out: Path
    sources: tuple[str, ...] | None = None
    scheduler: str | None = None
    workers: int | None = None
    cache: Path | None = None
    command: str = "odobench errorbudget"

    def __post_init__(self):
        if not self.world.sources_on():
            raise OdobenchError(
                f"world '{self.world.name}' switches no error source on: nothing to budget"
            )
        unknown = sorted(set(self.sources or ()) - set(self.world.sources_on()))
        if unknown:
            raise OdobenchError(
                f"--sources: {', '.join(unknown)} not switched on in world '{self.world.name}' "
                f"(it has {', '.join(self.world.sources_on()) or 'none'})"
            )

    def entries(self) -> list[Entry]:
        chosen = entries(self.world)
        if self.sources is None:
            return chosen
        return [e for e in chosen if e.source is None or e.source in self.sources]

    def tasks(self) -> list[BudgetTask]:
        s = self.settings
        return [
            BudgetTask(self.config.name, e, seed, s.particles, s.iterations, s.reps, s.optimizer)
            for e in self.entries()
            for seed in self.seeds
        ]


@dataclass(frozen=True)
class ErrorBudget:
    """What the run wrote: the report (errorbudget.json's content) and its figure and page."""

    report: dict
    figure: Path
    markdown: Path


def run(spec: ErrorBudgetSpec) -> ErrorBudget:
    tasks = spec.tasks()
    with connect(spec.scheduler, spec.workers) as client:
        tuned, fixed = run_error_budget(
            tasks, spec.out, client=client, cache=spec.cache, progress=True
        )
    s = spec.settings
    report = {
        "format_version": FORMAT_VERSION,
        "sensors": spec.config.name,
        "world": spec.world.label(),
        "tuned_on": str(TUNED_ON),
        "validated_on": str(VALIDATED_ON),
        "budget": {
            "particles": s.particles,
            "iterations": s.iterations,
            "reps": s.reps,
            "optimizer": s.optimizer,
            "seeds": list(spec.seeds),
        },
        "command": spec.command,
        "entries": summarize(tasks, tuned, fixed),
    }
    write_json_atomic(spec.out / "errorbudget.json", report)
    return ErrorBudget(report, *render(spec.out, report))


def render(out: Path, report: dict) -> tuple[Path, Path]:
    """DIR/errorbudget.png and errorbudget.md from errorbudget.json's ``report``."""
    figure = budget_figure(
        report["entries"],
        out / "errorbudget.png",
        f"{report['sensors']} in the {report['world']['name']} world: DSE-tuned, validated on "
        f"{report['validated_on']}, {len(report['budget']['seeds'])} seeds",
    )
    return figure, write_budget_markdown(out, report, figure)
