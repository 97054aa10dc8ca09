"""Trajectories in the TUM format (``t x y z qx qy qz qw`` per line), as read by evo."""

from pathlib import Path

import numpy as np

from odobench.errors import OdobenchError


def write_tum(path: str | Path, t, x, y, yaw) -> Path:
    """Write a planar trajectory: t (s), x, y (m), yaw (rad) -> z = 0, quaternion about z."""
    t, x, y, yaw = (np.asarray(a, dtype=float) for a in (t, x, y, yaw))
    if not (t.shape == x.shape == y.shape == yaw.shape and t.ndim == 1):
        raise OdobenchError("TUM export: t, x, y, yaw must be 1-D arrays of one length")
    keep = np.isfinite(x) & np.isfinite(y) & np.isfinite(yaw)  # a diverged filter's tail
    rows = np.stack(
        [
            t,
            x,
            y,
            np.zeros_like(t),
            np.zeros_like(t),
            np.zeros_like(t),
            np.sin(yaw / 2),
            np.cos(yaw / 2),
        ],
        axis=1,
    )[keep]
    path = Path(path)
    np.savetxt(path, rows, fmt="%.17g", header="t x y z qx qy qz qw")
    return path


def read_tum(path: str | Path):
    """(t, x, y, yaw) from a TUM file (yaw from the quaternion, assumed about z)."""
    data = np.loadtxt(path, ndmin=2)
    if data.shape[1] != 8:
        raise OdobenchError(f"TUM file '{path}': expected 8 columns, got {data.shape[1]}")
    t, x, y, _, _, _, qz, qw = data.T
    yaw = 2 * np.arctan2(qz, qw)
    return t, x, y, np.unwrap(yaw)
