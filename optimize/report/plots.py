"""Figures of a tuning run: convergence, error bands with the 95th-quantile line (Fig. 5),
trajectory bundles before and after tuning with their maximum-error distributions (Fig. 16).
matplotlib is imported inside the functions (Agg backend).

No curve leaves a figure unseen: the axes are sized to the bulk of the data (one run-away
filter would otherwise shrink every other curve to a line), and a curve that goes beyond them
is drawn up to the edge, marked there (▲ above an error band's top, × where a track leaves
its frame) and counted in the legend; so are lost or diverged tracks (■ at their last pose).
"""

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from odobench.optimize.tuning.metrics import Evaluation
from odobench.sim.figures import pyplot
from odobench.sim.files import save_figure
from odobench.sim.record import Drive


def convergence_figure(history: list[float], before: float, path: Path, title: str) -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.semilogy(np.arange(1, len(history) + 1), history, "o-", label="best particle")
    ax.axhline(before, color="tab:red", ls="--", label="Table 1")
    ax.set_xlabel("iteration")
    ax.set_ylabel("e_r,p = S_P95 / L_max² (m/m)")
    ax.set_title(title)
    ax.legend()
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


def clip_band(ax, grid: np.ndarray, curves: np.ndarray, top: float) -> None:
    """Error curves (n, G), NaN where not reached, drawn up to ``top``; each one that exceeds
    it is held at the top edge and marked where it first gets there."""
    ax.plot(grid, np.minimum(curves, top).T, color="grey", lw=0.4, alpha=0.35)
    over = np.nan_to_num(curves, nan=-np.inf) > top
    leaving = np.flatnonzero(over.any(axis=1))
    if leaving.size:
        first = over[leaving].argmax(axis=1)
        ax.plot(
            grid[first],
            np.full(leaving.size, top),
            "^",
            color="tab:purple",
            ms=6,
            clip_on=False,
            label=f"{leaving.size} of {len(curves)} curves above the top "
            f"(max {np.nanmax(curves):.3g})",
        )


def shade_quantiles(ax, grid: np.ndarray, curves: np.ndarray, top: float) -> None:
    """Shade the band between the 50th and 95th percentiles of the curves (n, G) reached at
    each distance (NaN where not), clipped at ``top``, and draw the median."""
    counts = np.sum(np.isfinite(curves), axis=0)
    keep = counts > 0
    if not keep.any():
        return
    with np.errstate(all="ignore"):
        p50, p95 = np.nanpercentile(curves[:, keep], (50, 95), axis=0)
    ax.fill_between(
        grid[keep],
        np.minimum(p50, top),
        np.minimum(p95, top),
        color="tab:blue",
        alpha=0.25,
        lw=0,
        label="50–95 % of the curves",
    )
    ax.plot(grid[keep], np.minimum(p50, top), color="tab:blue", lw=1.2, label="median")


def error_band_figure(grid, before: Evaluation, after: Evaluation, path: Path, title: str) -> Path:
    """Fig. 5: every case × repetition error curve, the 50–95 % band of them shaded, and the
    criterion's 95th-quantile line, before/after."""
    plt = pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for col, (ev, label) in enumerate(((before, "Table 1"), (after, "tuned"))):
        for row, (err, line, unit) in enumerate(
            (
                (ev.pos_err[0], ev.criteria.pos_line[0], "position error (m)"),
                (ev.yaw_err_deg[0], ev.criteria.yaw_line[0], "orientation error (°)"),
            )
        ):
            ax = axes[row, col]
            curves = np.where(ev.reached, err, np.nan)
            top = max(np.nanpercentile(curves, 99.5) * 1.1, line.max() * 1.05)
            clip_band(ax, grid, curves, top)
            shade_quantiles(ax, grid, curves, top)
            ax.plot(grid, line, color="tab:red", lw=2, label="95th-quantile line")
            crit = ev.criteria.e_rp[0] if row == 0 else ev.criteria.e_rtheta_deg_per_m[0]
            ax.set_title(
                f"{label}: {'e_r,p' if row == 0 else 'e_r,θ'} = {crit:.4g}"
                f"{' m/m' if row == 0 else ' °/m'}"
            )
            ax.set_ylabel(unit)
            ax.set_ylim(0, top)
            ax.legend(loc="upper left", fontsize=8)
            ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("travelled distance L (m)")
    fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


def bundle_frame(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The box (lower (2,), upper (2,)) m a bundle figure shows: the reference path and a
    margin of a third of its extent, at least 1 m."""
    lo, hi = np.array([x.min(), y.min()]), np.array([x.max(), y.max()])
    margin = max(1.0, float((hi - lo).max()) / 3)
    return lo - margin, hi + margin


def clip_tracks(ax, tracks: np.ndarray, frame, colour: str, label: str) -> str:
    """Tracks (reps, n, 2) m, NaN after a divergence, drawn within ``frame``: the part after a
    track first leaves it is dropped and the exit marked (×), a lost or diverged track's last
    pose is marked (■). Returns the legend's note on them ('' when every track stays)."""
    lo, hi = frame
    left = diverged = 0
    for k, xy in enumerate(tracks):
        finite = np.isfinite(xy).all(axis=1)
        n = int(finite.argmin()) if not finite.all() else len(xy)
        outside = ((xy[:n] < lo) | (xy[:n] > hi)).any(axis=1)
        end = int(outside.argmax()) if outside.any() else n
        ax.plot(*xy[:end].T, color=colour, lw=0.6, alpha=0.5, label=label if k == 0 else None)
        if end < n:
            left += 1
            ax.plot(*np.clip(xy[end], lo, hi), "x", color=colour, ms=7, mew=2, clip_on=False)
        elif n < len(xy):
            diverged += 1
            if n:
                ax.plot(*xy[n - 1], "s", color=colour, ms=6)
    notes = []
    if left:
        notes.append(f"{left} of {len(tracks)} leave the frame (×)")
    if diverged:
        notes.append(f"{diverged} of {len(tracks)} lost or diverged (■)")
    return f"{label}: {', '.join(notes)}" if notes else ""


def clip_values(values: np.ndarray, top: float) -> tuple[np.ndarray, int]:
    """Values held at ``top`` (into a histogram's last bin), and how many were."""
    return np.minimum(values, top), int((values > top).sum())


def bundle_figure(
    drives: Sequence[Drive],
    reps: int,
    reached: np.ndarray,
    before: Evaluation,
    after: Evaluation,
    cases: list[int],
    path: Path,
    title: str,
) -> Path:
    """Fig. 16: for each chosen case, the estimated trajectories of all repetitions before and
    after tuning over the reference, and the distribution of their maximum position errors.
    drives: the test cases, each scored over ``reps`` repetitions (series c · reps + r);
    reached: (cases · reps, G) whether each series reached each grid distance."""
    plt = pyplot()
    fig, axes = plt.subplots(len(cases), 2, figsize=(12, 4.6 * len(cases)), squeeze=False)
    for row, c in enumerate(cases):
        drive = drives[c]
        rows = slice(c * reps, (c + 1) * reps)
        ax, hist = axes[row]
        ax.plot(drive.x, drive.y, "k", lw=2, label="reference", zorder=5)
        frame = bundle_frame(drive.x, drive.y)
        maxima, notes = [], []
        for ev, colour, label in ((before, "tab:red", "Table 1"), (after, "tab:green", "tuned")):
            on_grid = np.append(reached[c * reps], True)  # the grid's and the end's poses
            tracks = ev.poses[0, rows][:, on_grid, :2]  # (reps, n, 2)
            notes.append(clip_tracks(ax, tracks, frame, colour, label))
            maxima.append(
                (
                    np.nanmax(np.where(reached[rows], ev.pos_err[0, rows], np.nan), axis=1),
                    colour,
                    label,
                )
            )
        ax.set_xlim(frame[0][0], frame[1][0])
        ax.set_ylim(frame[0][1], frame[1][1])
        ax.set_aspect("equal", adjustable="box")
        ax.set_title(f"{drive.name}: {reps} repetitions")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.legend(loc="best", fontsize=8, title="; ".join(n for n in notes if n) or None)
        # bins over the bulk: a run-away repetition goes into the last bin and is counted
        everything = np.concatenate([m for m, _, _ in maxima])
        top = max(min(everything.max(), 3 * np.percentile(everything, 90)) * 1.05, 1e-6)
        bins = np.linspace(0, top, 25)
        for m, colour, label in maxima:
            shown, over = clip_values(m, top)
            note = f", {over} ≥ {top:.3g} m in the last bin" if over else ""
            hist.hist(
                shown,
                bins=bins,
                color=colour,
                alpha=0.6,
                label=f"{label}: mean {m.mean():.3f} m{note}",
            )
        hist.set_xlabel("maximum position error over the maneuver (m)")
        hist.set_ylabel("repetitions")
        hist.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path
