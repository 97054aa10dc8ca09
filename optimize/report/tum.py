"""Trajectories in the TUM format (``t x y z qx qy qz qw`` per line), as read by evo; comment
lines start with '#'.

One naming scheme everywhere (``tum_path``): ``<case>.reference.tum`` for the reference and
``<case>.rep<k>.<label>.tum`` for repetition k's estimate, k two digits or more. Labels
(``sigmas_label``): ``table1`` for Table 1's σ's, ``tuned`` for a tune result's.

TUM has no per-pose flags: where a filter diverged or lost its track (its poses are blanked
from there on), the file ends at the last pose it had and says so in a comment line at its
top, ``# lost from t = 12.34 s: 380 of 1200 poses not written (diverged or lost)``;
``export_tum`` also counts them.
"""

import warnings
from pathlib import Path

import numpy as np

from odobench.errors import OdobenchError

TABLE1_LABEL = "table1"
TUNED_LABEL = "tuned"
REFERENCE_LABEL = "reference"
HEADER = "t x y z qx qy qz qw"
LOST = "lost from t = "


def sigmas_label(spec: str) -> str:
    """The label of the σ's ``--sigmas spec`` names: ``table1`` or ``tuned`` (a result.json)."""
    return TABLE1_LABEL if str(spec).lower() == TABLE1_LABEL else TUNED_LABEL


def tum_path(directory: str | Path, case: str, label: str, rep: int | None = None) -> Path:
    """``<case>.reference.tum`` (rep None) or ``<case>.rep<k>.<label>.tum``."""
    if rep is None:
        return Path(directory) / f"{case}.{REFERENCE_LABEL}.tum"
    return Path(directory) / f"{case}.rep{rep:02d}.{label}.tum"


def lost_from(t, x, y, yaw) -> int | None:
    """Index of the first pose that is not finite (a diverged or lost filter), None if none."""
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(yaw)
    return None if ok.all() else int(np.argmin(ok))


def write_tum(path: str | Path, t, x, y, yaw) -> Path:
    """Write a planar trajectory: t (s), x, y (m), yaw (rad) -> z = 0, quaternion about z.
    Poses from the first non-finite one on are not written; a comment line says from when."""
    t, x, y, yaw = (np.asarray(a, dtype=float) for a in (t, x, y, yaw))
    if not (t.shape == x.shape == y.shape == yaw.shape and t.ndim == 1):
        raise OdobenchError("TUM export: t, x, y, yaw must be 1-D arrays of one length")
    cut = lost_from(t, x, y, yaw)
    n = len(t) if cut is None else cut
    header = HEADER
    if cut is not None:
        header += (
            f"\n{LOST}{t[cut]:.6g} s: {len(t) - cut} of {len(t)} poses not written "
            "(diverged or lost)"
        )
    z = np.zeros(n)
    rows = np.stack(
        [t[:n], x[:n], y[:n], z, z, z, np.sin(yaw[:n] / 2), np.cos(yaw[:n] / 2)], axis=1
    )
    path = Path(path)
    np.savetxt(path, rows, fmt="%.17g", header=header)
    return path


def read_tum(path: str | Path):
    """(t, x, y, yaw) from a TUM file (yaw from the quaternion, assumed about z)."""
    with warnings.catch_warnings():  # a file whose filter was lost at once has no rows
        warnings.simplefilter("ignore", UserWarning)
        data = np.loadtxt(path, ndmin=2)
    if data.size and data.shape[1] != 8:
        raise OdobenchError(f"TUM file '{path}': expected 8 columns, got {data.shape[1]}")
    t, x, y, _, _, _, qz, qw = data.reshape(-1, 8).T
    yaw = 2 * np.arctan2(qz, qw)
    return t, x, y, np.unwrap(yaw)


def read_lost(path: str | Path) -> float | None:
    """The time from which a TUM file's filter was lost (its comment line), None if never."""
    with open(path, encoding="utf-8") as f:
        for line in f:
            if not line.startswith("#"):
                break
            if line[1:].strip().startswith(LOST):
                return float(line[1:].strip()[len(LOST) :].split()[0])
    return None
