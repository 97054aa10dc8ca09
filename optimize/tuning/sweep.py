"""The sensitivity analysis (paper VII.A.2): every sensor-class combination tuned and
validated, one Dask task per cell and tuning dataset, resumable.

A task ``W5-S2-G4.DSE`` tunes on DSE and validates the tuned σ's on DSA and DSE; the task
``W5-S2-G4.none`` validates Table 1. Seeds come from the cell (and the sweep seed), so a
result does not depend on which worker ran it or when. Each finished task is written
atomically to ``DIR/tasks/<task>.json`` as soon as it returns; running the same sweep again
skips those. ``DIR/sweep.json`` records the sweep's settings: a directory holding another
sweep's results is refused. ``DIR/results.csv`` is rebuilt from the task files.

A task file counts only if it is the task's own: readable JSON of this ``format_version``
(``results.TaskResult``) whose name, cell, tuning dataset, seed, optimizer and budget are the
task's, with finite, non-negative criteria for both validation datasets and finite σ's > 0.
Anything else (truncated, copied from another cell, NaN, another format_version) is reported,
moved aside as ``*.bad``, and computed again. One run at a time writes a directory: its lock
(``sim.files``, an OS file lock released when the process ends) is held.

Dask: the LocalCluster listens on 127.0.0.1 only, its dashboard too. A remote scheduler
(``--scheduler``) is trusted fully: Dask sends tasks and results to it as pickles, which can
run code, so give only the address of a cluster you control (preferably over ``tls://``).
"""

import hashlib
import importlib.util
import json
import math
import os
import re
import sys
from collections.abc import Callable, Iterable
from contextlib import contextmanager
from dataclasses import asdict, dataclass, replace
from pathlib import Path

from odobench.errors import OdobenchError
from odobench.estimator.ukf import compile_kernel
from odobench.optimize.tuning.metrics import SCALARS
from odobench.optimize.tuning.results import (
    FORMAT_VERSION,
    VALIDATION_REPS,
    SweepTask,
    TaskResult,
)
from odobench.optimize.tuning.sweep_rows import (
    COLUMNS,
    SweepRow,
    cell_seed,
    task_name,
    write_rows,
)
from odobench.optimize.tuning.sweep_task import run_task
from odobench.optimize.tuning.tune import TuneSettings
from odobench.optimize.tuning.tunings import OPTIMIZED, Tuning
from odobench.progress import progress as progress_bar
from odobench.sim.datasets import VALIDATED_ON
from odobench.sim.files import lock_directory, write_json_atomic
from odobench.sim.sensors.config import GYRO_CLASSES, STEERING_CLASSES, WHEEL_PPR
from odobench.sim.world import DEFAULT_WORLD, load_world

__all__ = ["COLUMNS", "cell_seed", "task_name", "write_rows"]  # the sweep's names, kept here too


def parse_classes(text: str | None, kind: str, valid: Iterable[int]) -> list[int]:
    """'1,5' or '1-5' or '1-3,5' -> sorted class numbers; None -> all."""
    valid = sorted(valid)
    if text is None:
        return valid
    out: set[int] = set()
    for part in str(text).split(","):
        m = re.fullmatch(r"\s*(\d{1,3})\s*(?:-\s*(\d{1,3})\s*)?", part)
        if not m:
            raise OdobenchError(f"--{kind}: malformed class list {text!r} (e.g. 1,5 or 1-5)")
        lo, hi = int(m.group(1)), int(m.group(2) or m.group(1))
        if lo > hi:
            raise OdobenchError(f"--{kind}: empty range {part.strip()!r}")
        if lo < valid[0] or hi > valid[-1]:
            raise OdobenchError(
                f"--{kind}: classes {part.strip()!r} do not exist (valid: {valid[0]}..{valid[-1]})"
            )
        out.update(range(lo, hi + 1))
    bad = sorted(out - set(valid))
    if bad:
        raise OdobenchError(
            f"--{kind}: classes {bad} do not exist (valid: {valid[0]}..{valid[-1]})"
        )
    return sorted(out)


@dataclass(frozen=True)
class SweepSpec:
    """The grid, the tuning datasets, the tuning budget and the validation repetitions: every
    budget validates on ``validation_reps``, so two budgets of a cell meet the same held-out
    noise. The budget is a single tuning's (``TuneSettings``): a quarter of it (10 iterations
    × 4 repetitions) tunes measurably worse on the seed band's cells
    (results/analysis-budget/)."""

    wheel: tuple[int, ...]
    steer: tuple[int, ...]
    gyro: tuple[int, ...]
    tune_on: tuple[Tuning, ...] = (Tuning.DSE,)  # the tunings that run an optimizer
    particles: int = 16
    iterations: int = 20
    reps: int = 8
    seed: int = 0
    optimizer: str = "pso"  # optimizers.OPTIMIZERS
    world: str = DEFAULT_WORLD  # a world's name or file (sim.world.load_world)
    validation_reps: int = VALIDATION_REPS

    def __post_init__(self):
        for kind, values, table in (
            ("wheel", self.wheel, WHEEL_PPR),
            ("steer", self.steer, STEERING_CLASSES),
            ("gyro", self.gyro, GYRO_CLASSES),
        ):
            if not values:
                raise OdobenchError(f"sweep: the {kind} class list is empty")
            if any(v not in table for v in values):
                raise OdobenchError(f"sweep: {kind} classes must be in {sorted(table)}")
        if not self.tune_on or any(d not in OPTIMIZED for d in self.tune_on):
            raise OdobenchError(f"sweep: tune_on must be DSE and/or DSA, got {self.tune_on}")
        if len(set(self.tune_on)) != len(self.tune_on):
            raise OdobenchError(f"sweep: tune_on names a dataset twice: {list(self.tune_on)}")
        TuneSettings(
            particles=self.particles,
            iterations=self.iterations,
            reps=self.reps,
            seed=self.seed,
            optimizer=self.optimizer,
        )
        TuneSettings(reps=self.validation_reps)  # the same bounds: refuses a bad count

    @property
    def cells(self) -> list[tuple[int, int, int]]:
        return [(w, s, g) for w in self.wheel for s in self.steer for g in self.gyro]

    def tasks(self) -> list[SweepTask]:
        return [
            SweepTask(
                name=task_name(cell, tuned_on),
                cell=tuple(cell),
                tuned_on=tuned_on,
                seed=cell_seed(self.seed, cell),
                particles=self.particles,
                iterations=self.iterations,
                reps=self.reps,
                optimizer=self.optimizer,
                world=self.world,
                world_hash=self.world_hash,
                validation_reps=self.validation_reps,
            )
            for cell in self.cells
            for tuned_on in (Tuning.NONE.value, *(Tuning(t).value for t in self.tune_on))
        ]

    @property
    def world_hash(self) -> str:
        return load_world(self.world).content_hash

    def identity(self) -> dict:
        """What must match for a directory's results to belong to this sweep (the world by
        its content: a file's path may differ between machines)."""
        keep = {
            k: v for k, v in asdict(self).items() if k not in ("wheel", "steer", "gyro", "world")
        }
        keep["world_hash"] = self.world_hash
        return json.loads(json.dumps(keep))  # as it reads back from sweep.json


def task_problem(payload, task: SweepTask) -> str | None:
    """What is wrong with a task file's ``payload`` for ``task``, or None if it is its own."""
    if not isinstance(payload, dict):
        return "is not a JSON object"
    if payload.get("format_version") != FORMAT_VERSION:
        return (
            f"has format_version {payload.get('format_version')!r} (this odobench reads "
            f"{FORMAT_VERSION})"
        )
    try:
        result = TaskResult.from_json(payload, "it")
    except (OdobenchError, TypeError, ValueError) as e:
        return str(e).removeprefix("it: ")
    for key in ("name", "cell", "tuned_on", "seed", "optimizer"):
        if getattr(result, key) != getattr(task, key):
            return f"has {key} {payload.get(key)!r}, the task {getattr(task, key)!r}"
    found_world = (result.world or {}).get("hash")
    if found_world != task.world_hash:
        return f"ran in world {result.world!r}, the task's has hash {task.world_hash}"
    if result.budget != task.budget:
        return f"was run with budget {result.budget}, the sweep's is {task.budget}"
    validation = result.validation
    for on in VALIDATED_ON:
        row = validation.get(on) if isinstance(validation, dict) else None
        if not isinstance(row, dict):
            return f"has no validation on {on}"
        for key in SCALARS:
            if key not in row or not (_finite(row[key]) and row[key] >= 0):
                return f"has {key} = {row.get(key)!r} on {on} (a finite number >= 0 expected)"
    return None


def _finite(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def task_key(task: SweepTask) -> str:
    """The task's Dask key: its name and a digest of everything that defines it."""
    return f"odobench-{task.name}-{hashlib.sha1(repr(task).encode()).hexdigest()[:12]}"


class SweepDir:
    """The sweep directory: manifest, per-task results, the table."""

    def __init__(self, path: Path, spec: SweepSpec):
        self.path, self.spec = Path(path), spec
        if self.path.exists() and not self.path.is_dir():
            raise OdobenchError(f"sweep directory '{self.path}' exists and is not a directory")
        manifest = self.path / "sweep.json"
        if manifest.exists():
            try:
                found = json.loads(manifest.read_text())["identity"]
                found = stored_identity(found)
            except (json.JSONDecodeError, KeyError, TypeError):
                raise OdobenchError(
                    f"sweep directory '{self.path}': unreadable sweep.json"
                ) from None
            if found != spec.identity():
                raise OdobenchError(
                    f"sweep directory '{self.path}' holds another sweep's results "
                    f"({found} ≠ {spec.identity()}); choose another directory"
                )
        elif self.path.exists() and any(self.path.iterdir()):
            raise OdobenchError(f"sweep directory '{self.path}' is not empty and holds no sweep")

    def start(self) -> None:
        (self.path / "tasks").mkdir(parents=True, exist_ok=True)
        manifest = self.path / "sweep.json"
        if not manifest.exists():
            write_json_atomic(manifest, {"identity": self.spec.identity()})

    def task_path(self, name: str) -> Path:
        return self.path / "tasks" / f"{name}.json"

    def load(self, task: SweepTask) -> TaskResult | None:
        """The task's result if its file is there and is the task's own (see the module);
        a bad file is reported on stderr, moved aside and None returned, so it is redone."""
        path = self.task_path(task.name)
        if not path.is_file():
            return None
        try:
            payload = json.loads(path.read_text(encoding="utf-8"))
            problem = task_problem(payload, task)
        except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as e:
            problem = f"unreadable ({e})"
        if problem is None:
            return TaskResult.from_json(payload, str(path))
        bad = path.with_name(f"{path.name}.bad")
        os.replace(path, bad)
        print(
            f"sweep: task file '{path}' {problem}; moved to '{bad.name}', recomputing",
            file=sys.stderr,
        )
        return None

    def done(self, task: SweepTask) -> bool:
        return self.load(task) is not None

    def save(self, result: TaskResult) -> None:
        write_json_atomic(self.task_path(result.name), result.to_json())

    def rows(self) -> list[SweepRow]:
        """One row per valid task × validation dataset (DSA, DSE); the cell comes from the
        task, not the file (which was checked to agree)."""
        return rows_of(
            (task, result) for task in self.spec.tasks() if (result := self.load(task)) is not None
        )

    @contextmanager
    def lock(self):
        """Hold the directory's lock for a run: a second sweep (or any other odobench run) on
        the same directory is refused."""
        self.path.mkdir(parents=True, exist_ok=True)
        fd = lock_directory(self.path, "sweep directory")
        try:
            yield
        finally:
            os.close(fd)

    def write_table(self) -> Path:
        path = self.path / "results.csv"
        write_rows(path, self.rows())
        return path


def rows_of(results: Iterable[tuple[SweepTask, TaskResult]]) -> list[SweepRow]:
    """One row per task result × validation dataset (DSA, DSE), the cell the task's."""
    return [
        SweepRow.of(task.cell, task.tuned_on, on, result.validation[on])
        for task, result in results
        for on in VALIDATED_ON
    ]


def stored_results(path: Path, spec: SweepSpec) -> dict[str, TaskResult]:
    """The task files under path/tasks/ that are ``spec``'s tasks (name, cell, tuning, seed,
    optimizer and budget), read as they are and never moved: the results of a sweep that
    predates worlds (its sweep.json names none), which ``SweepDir`` cannot check against this
    code's world. Task name -> result."""
    found = {}
    for task in spec.tasks():
        file = Path(path) / "tasks" / f"{task.name}.json"
        try:
            result = TaskResult.from_json(json.loads(file.read_text(encoding="utf-8")), str(file))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError, OdobenchError):
            continue
        keys = ("name", "cell", "tuned_on", "seed", "optimizer")
        if all(getattr(result, k) == getattr(task, k) for k in keys) and (
            result.budget == task.budget
        ):
            found[task.name] = result
    return found


def predates_worlds(path: Path) -> bool:
    """Whether the sweep directory's sweep.json records no world (written before sweeps
    ran in a chosen world)."""
    try:
        identity = json.loads((Path(path) / "sweep.json").read_text(encoding="utf-8"))["identity"]
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError):
        return False
    return isinstance(identity, dict) and "world_hash" not in identity


def run_sweep(
    spec: SweepSpec,
    directory: Path,
    *,
    client=None,
    progress: bool = False,
    task_fn: Callable[[SweepTask], TaskResult] | None = None,
) -> dict:
    """Run the missing tasks of ``spec`` (on ``client`` if given, else serially here).

    Returns {"ran": n, "skipped": n, "failed": {task: error}}; raises nothing for a failed
    task: its result is simply absent, and the next run retries it.
    """
    task_fn = task_fn or run_task
    sweep = SweepDir(directory, spec)
    with sweep.lock():
        return _run_tasks(sweep, spec, client, progress, task_fn)


def spread_order(
    cells: list[tuple[int, ...]], done: Iterable[tuple[int, ...]] = ()
) -> list[tuple[int, ...]]:
    """The cells in an order whose every prefix samples each factor's classes evenly: each
    next cell is the one whose classes (and pairs of classes) are the least used so far, ties
    in the given order; the cells ``done`` count as used from the start (a resumed sweep
    fills in around what it has). A sweep cut short (or a report read during a run) then
    holds cells across the whole grid, not the first wheel class's alone."""
    single: dict[tuple[int, int], int] = {}
    pair: dict[tuple[int, int, int, int], int] = {}

    def count(cell) -> None:
        for f, c in enumerate(cell):
            single[f, c] = single.get((f, c), 0) + 1
            for h in range(f + 1, len(cell)):
                pair[f, c, h, cell[h]] = pair.get((f, c, h, cell[h]), 0) + 1

    def use(cell) -> tuple[int, int, int, int]:
        s = [single.get((f, c), 0) for f, c in enumerate(cell)]
        p = [
            pair.get((f, cell[f], h, cell[h]), 0)
            for f in range(len(cell))
            for h in range(f + 1, len(cell))
        ]
        return max(s), sum(s), max(p, default=0), sum(p)

    for cell in done:
        count(cell)
    left, order = list(cells), []
    while left:
        best = min(left, key=use)  # min keeps the first of equals
        left.remove(best)
        order.append(best)
        count(best)
    return order


# a task's cost against its cell's others: a DSA tuning the most (DSA holds 2.65× DSE's
# samples), the untuned row (two validations alone) the least
TASK_WEIGHT = {Tuning.DSA: 2, Tuning.DSE: 1, Tuning.NONE: 0}


def longest_last_cells(todo: list[SweepTask], workers: int) -> list[SweepTask]:
    """``todo`` (its cells in the order to run) with each cell's tasks longest first, and the
    tasks of the last 2 · ``workers`` cells longest first among them all: the longest-first
    rule of scheduling for the run's end, where a long tuning started last would leave the
    other workers idle (the ``sweep`` and ``analysis`` benchmark parts measure the workers'
    busy share); before it the cells stay whole, so a run cut short holds whole cells across
    the grid."""
    cells = list(dict.fromkeys(tuple(t.cell) for t in todo))
    tail = set(cells[-2 * workers :])

    def weight(t: SweepTask) -> int:
        return -TASK_WEIGHT[Tuning(t.tuned_on)]

    head = [t for t in todo if tuple(t.cell) not in tail]
    rank = {cell: i for i, cell in enumerate(cells)}
    head.sort(key=lambda t: (rank[tuple(t.cell)], weight(t)))
    return head + sorted((t for t in todo if tuple(t.cell) in tail), key=weight)


def _run_tasks(sweep: SweepDir, spec: SweepSpec, client, progress: bool, task_fn) -> dict:
    sweep.start()
    tasks = spec.tasks()
    finished = {t.name for t in tasks if sweep.done(t)}
    todo = [t for t in tasks if t.name not in finished]
    skipped = len(tasks) - len(todo)
    # cells begun first (their other tasks), then the untouched ones spread around the rest
    waiting = {tuple(t.cell) for t in todo}
    begun = {tuple(t.cell) for t in tasks if t.name in finished} & waiting
    fresh = [c for c in spec.cells if c in waiting and c not in begun]
    used = [c for c in spec.cells if c not in waiting or c in begun]
    order = [c for c in spec.cells if c in begun] + spread_order(fresh, done=used)
    rank = {cell: i for i, cell in enumerate(order)}
    todo.sort(key=lambda t: rank[tuple(t.cell)])  # a cell's tasks stay together
    workers = len(client.nthreads()) if client is not None else 1
    todo = longest_last_cells(todo, workers)
    failed: dict[str, str] = {}
    bar = progress_bar(total=len(todo), desc="sweep tasks", unit="task", enabled=progress)
    if client is None:
        for task in todo:
            try:
                sweep.save(task_fn(task))
            except Exception as e:  # a failed task leaves no result; the next run retries it
                failed[task.name] = f"{type(e).__name__}: {e}"
            bar.update(1)
    else:
        # dask and distributed load only where tasks go to a cluster (heavy dependencies)
        from distributed import as_completed

        # a LocalCluster's workers share this machine's kernel cache: compile it here before
        # they start (they would wait on the compile's lock otherwise, their first tasks
        # delayed); a scheduler's workers (client.cluster None) share their nodes' caches
        if getattr(client, "cluster", None) is not None:
            compile_kernel()
        # a key names the whole task (a cell of another sweep seed or budget is another task:
        # one key for both would hand the second the first's result)
        futures = {
            client.submit(task_fn, t, key=task_key(t), pure=False, retries=2): t.name for t in todo
        }
        for future in as_completed(futures):
            name = futures[future]
            try:
                sweep.save(future.result())
            except Exception as e:
                failed[name] = f"{type(e).__name__}: {e}"
            bar.update(1)
    bar.close()
    sweep.write_table()
    return {"ran": len(todo) - len(failed), "skipped": skipped, "failed": failed}


# Dask's monitors, at their shipped intervals, wake a LocalCluster's loops every 20 ms (the
# tick), sample each worker's stack every 10 ms (profile), poll its memory every 100 ms and the
# system every 500 ms: on a machine of few cores a noticeable share of one core goes to them
# during a sweep (BENCHMARKS.md, "Dask's own threads", has the measurements). These longer
# intervals change no result.
QUIET_MONITORS = {
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.profile.interval": "100ms",
    "distributed.worker.memory.monitor-interval": "1s",
}


def quiet_monitors() -> dict:
    """The ``QUIET_MONITORS`` still at Dask's shipped value here: a value the user set in their
    Dask configuration is theirs and stays."""
    import dask  # a heavy dependency, loaded only where a cluster is configured

    shipped = dask.config.merge(*dask.config.defaults)
    return {
        key: value
        for key, value in QUIET_MONITORS.items()
        if dask.config.get(key, None) == dask.config.get(key, None, config=shipped)
    }


SCHEDULER_ADDRESS = re.compile(r"(tcp|tls|ucx|inproc)://[^\s/:]+(:\d{1,5})?")
MAX_WORKERS = 256


def check_workers(workers: int | None) -> int:
    """--workers: None (one per core) or 1 … MAX_WORKERS."""
    if workers is None:
        return os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= MAX_WORKERS:
        raise OdobenchError(f"--workers must be an integer in 1..{MAX_WORKERS}, got {workers!r}")
    return workers


def check_scheduler(address: str) -> str:
    """--scheduler: PROTOCOL://HOST[:PORT] (tcp, tls, ucx, inproc)."""
    if not SCHEDULER_ADDRESS.fullmatch(address.strip()):
        raise OdobenchError(
            f"--scheduler must look like tcp://HOST:PORT (or tls://…), got {address!r}"
        )
    return address.strip()


def connect(
    scheduler: str | None,
    workers: int | None = None,
    *,
    processes: bool = True,
    timeout: str = "5s",
):
    """A Dask client: the scheduler at ``scheduler`` (fails after ``timeout`` if unreachable), or
    a LocalCluster on 127.0.0.1 with one single-threaded worker per core (or ``workers``), its
    monitors at ``quiet_monitors`` (the scheduler and the workers read them as they start)."""
    # dask and distributed load only where a cluster starts (heavy dependencies)
    import dask
    from distributed import Client, LocalCluster

    n = check_workers(workers)
    address = scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS")
    if address:
        address = check_scheduler(address)
        try:
            return Client(address, timeout=timeout)
        except (OSError, TimeoutError, ValueError) as e:
            raise OdobenchError(f"scheduler {address!r} is not reachable ({e})") from None
    # worker processes talk over TCP on loopback only; threads (processes=False) in-process
    where = {"host": "127.0.0.1"} if processes else {}
    with dask.config.set(quiet_monitors()):
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=processes,
            dashboard_address="127.0.0.1:0",
            **where,
        )
    return Client(cluster)


def dashboard_installed() -> bool:
    """Whether bokeh, which Dask's dashboard needs, is importable here."""
    return importlib.util.find_spec("bokeh") is not None


def dashboard_link(client) -> str | None:
    """The Dask dashboard's address, or None where the scheduler serves none (its dashboard
    needs bokeh, on the scheduler's machine)."""
    if not dashboard_installed():  # the link would only lead to "Dask needs bokeh"
        return None
    try:
        link = client.dashboard_link
    except (KeyError, AttributeError, OSError):  # a remote scheduler without a dashboard
        return None
    return link or None


def stored_identity(found: dict) -> dict:
    """A sweep.json's identity in today's terms: older sweeps were all PSO's and validated with
    their tuning's repetitions."""
    found = {"optimizer": "pso", **found}
    if "validation_reps" not in found and "reps" in found:
        found["validation_reps"] = found["reps"]
    return found


BUDGET_FIELDS = ("particles", "iterations", "reps", "validation_reps", "optimizer")


def with_stored_budget(spec: SweepSpec, directory: Path) -> SweepSpec:
    """``spec`` with the budget its directory's sweep.json records (``spec`` itself where
    there is none, or it is unreadable): a report renders what a directory holds, whatever
    budget the command's defaults name today."""
    try:
        found = json.loads((Path(directory) / "sweep.json").read_text(encoding="utf-8"))
        stored = stored_identity(found["identity"])
        return replace(spec, **{k: stored[k] for k in BUDGET_FIELDS if k in stored})
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError):
        return spec
