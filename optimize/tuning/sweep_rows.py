"""A sweep's table as typed rows: one ``SweepRow`` per task and validation dataset, read
from and written to ``results.csv`` (its columns: the cell, the tuning, the validation and
the criteria of ``metrics.SCALARS``).

Kept apart from ``sweep`` (which runs tasks) so that the reports read a table without
loading the filter.
"""

import csv
from collections.abc import Iterable
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from odobench.errors import OdobenchError
from odobench.optimize.tuning.metrics import SCALARS
from odobench.optimize.tuning.tunings import Tuning
from odobench.sim.datasets import Dataset
from odobench.sim.files import atomic_target

Cell = tuple[int, int, int]  # (wheel, steer, gyro) classes
FACTORS = ("wheel", "steer", "gyro")  # a cell's class axes, in its order
COLUMNS = ("wheel", "steer", "gyro", "tuned_on", "validated_on", *SCALARS)


def cell_name(cell: Cell) -> str:
    """'W<wheel>-S<steer>-G<gyro>'."""
    return f"W{cell[0]}-S{cell[1]}-G{cell[2]}"


def task_name(cell: Cell, tuned_on: Tuning | str) -> str:
    """A sweep task's name: 'W<wheel>-S<steer>-G<gyro>.<tuning>'."""
    return f"{cell_name(cell)}.{Tuning(tuned_on).value}"


def cell_seed(seed: int, cell: Cell) -> int:
    """The cell's experiment seed, from the sweep seed and the cell alone."""
    ss = np.random.SeedSequence(int(seed), spawn_key=tuple(int(c) for c in cell))
    return int(ss.generate_state(1, np.uint32)[0] % (2**31))


@dataclass(frozen=True)
class SweepRow:
    """One validation of one cell's σ's: the cell's classes, how its σ's were chosen, the
    dataset validated on and the criteria (``metrics.SCALARS``: e_rp in m/m,
    e_rtheta_deg_per_m in °/m, end errors in m and °, shares in 0…1, the mean NIS and NEES
    per step)."""

    wheel: int
    steer: int
    gyro: int
    tuned_on: Tuning
    validated_on: Dataset
    e_rp: float
    e_rtheta_deg_per_m: float
    end_pos_mean_m: float
    end_pos_p95_m: float
    end_yaw_mean_deg: float
    end_yaw_p95_deg: float
    diverged_share: float
    lost_share: float
    nis_mean: float
    nees_mean: float

    @property
    def cell(self) -> Cell:
        return (self.wheel, self.steer, self.gyro)

    @property
    def key(self) -> tuple[int, int, int, Tuning, Dataset]:
        """(wheel, steer, gyro, tuned_on, validated_on): what identifies a row in a table."""
        return (self.wheel, self.steer, self.gyro, self.tuned_on, self.validated_on)

    def value(self, criterion: str) -> float:
        """The criterion named ``criterion`` (one of ``metrics.SCALARS``)."""
        if criterion not in SCALARS:
            raise OdobenchError(f"sweep row: no criterion {criterion!r} (one of {SCALARS})")
        return getattr(self, criterion)

    def factor(self, name: str) -> int:
        """The class of the sensor ``name`` (one of ``FACTORS``)."""
        return self.cell[FACTORS.index(name)]

    def columns(self) -> dict:
        """The row as results.csv's columns (the enums as their values)."""
        return {
            f.name: getattr(self, f.name).value
            if f.name in ("tuned_on", "validated_on")
            else getattr(self, f.name)
            for f in fields(self)
        }

    @classmethod
    def of(cls, cell: Cell, tuned_on: Tuning | str, validated_on: Dataset | str, criteria):
        """A row from a task's cell, tuning, validation dataset and criteria row (a dict with
        at least ``metrics.SCALARS``; further keys are left out)."""
        w, s, g = (int(c) for c in cell)
        return cls(
            w,
            s,
            g,
            Tuning(tuned_on),
            Dataset(validated_on),
            **{k: float(criteria[k]) for k in SCALARS},
        )


def write_rows(path: Path, rows: Iterable[SweepRow], *, seed: Iterable[int] | None = None) -> None:
    """``rows`` as a CSV of ``COLUMNS``, written atomically; with ``seed`` (one int per row)
    a first column "seed"."""
    rows = list(rows)
    seeds = None if seed is None else list(seed)
    if seeds is not None and len(seeds) != len(rows):
        raise OdobenchError("sweep rows: one seed per row expected")
    with atomic_target(path) as tmp, tmp.open("w", newline="") as f:
        head = ("seed", *COLUMNS) if seeds is not None else COLUMNS
        writer = csv.DictWriter(f, fieldnames=head)
        writer.writeheader()
        for i, row in enumerate(rows):
            writer.writerow(row.columns() if seeds is None else {"seed": seeds[i], **row.columns()})


def read_rows(path: Path) -> list[SweepRow]:
    """results.csv's rows (see ``write_rows``; a "seed" column is skipped, ``read_seeded``
    keeps it)."""
    return [row for _, row in read_seeded(path)]


def read_seeded(path: Path) -> list[tuple[int | None, SweepRow]]:
    """(seed or None, row) per line of a CSV that ``write_rows`` wrote."""
    try:
        with Path(path).open(encoding="utf-8", newline="") as f:
            lines = list(csv.DictReader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise OdobenchError(f"'{path}': unreadable table ({e})") from None
    out = []
    for n, line in enumerate(lines, start=2):
        try:
            row = SweepRow.of(
                (line["wheel"], line["steer"], line["gyro"]),
                line["tuned_on"],
                line["validated_on"],
                {k: line[k] for k in SCALARS},
            )
        except (KeyError, TypeError, ValueError) as e:
            raise OdobenchError(f"'{path}' line {n}: not a sweep row ({e})") from None
        seed = line.get("seed")
        out.append((None if seed is None else int(seed), row))
    return out
