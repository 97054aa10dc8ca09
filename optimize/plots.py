"""Figures of a tuning run: convergence, error bands with the 95th-quantile line (Fig. 5),
trajectory bundles before and after tuning with their maximum-error distributions (Fig. 16).
matplotlib is imported inside the functions (Agg backend)."""

from pathlib import Path

import numpy as np

from optimize.evaluation import Evaluation, Evaluator
from sim.figures import pyplot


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
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def error_band_figure(grid, before: Evaluation, after: Evaluation, path: Path, title: str) -> Path:
    """Fig. 5: every case × repetition error curve and the 95th-quantile line, before/after."""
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
            ax.plot(grid, curves.T, color="grey", lw=0.4, alpha=0.35)
            ax.plot(grid, line, color="tab:red", lw=2, label="95th-quantile line")
            crit = ev.criteria.e_rp[0] if row == 0 else ev.criteria.e_rtheta_deg_per_m[0]
            ax.set_title(
                f"{label}: {'e_r,p' if row == 0 else 'e_r,θ'} = {crit:.4g}"
                f"{' m/m' if row == 0 else ' °/m'}"
            )
            ax.set_ylabel(unit)
            ax.set_ylim(0, max(np.nanpercentile(curves, 99.5) * 1.1, line.max() * 1.05))
            ax.legend(loc="upper left")
            ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("travelled distance L (m)")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def bundle_figure(
    evaluator: Evaluator,
    before: Evaluation,
    after: Evaluation,
    cases: list[int],
    path: Path,
    title: str,
) -> Path:
    """Fig. 16: for each chosen case, the estimated trajectories of all repetitions before and
    after tuning over the reference, and the distribution of their maximum position errors."""
    plt = pyplot()
    fig, axes = plt.subplots(len(cases), 2, figsize=(12, 4.6 * len(cases)), squeeze=False)
    reps = evaluator.reps
    for row, c in enumerate(cases):
        drive = evaluator.cases[c]
        rows = slice(c * reps, (c + 1) * reps)
        ax, hist = axes[row]
        ax.plot(drive.x, drive.y, "k", lw=2, label="reference", zorder=5)
        maxima = []
        for ev, colour, label in ((before, "tab:red", "Table 1"), (after, "tab:green", "tuned")):
            p = ev.poses[0, rows]  # (reps, G+1, 3)
            reached = np.append(evaluator.reached[c * reps], True)
            for k in range(reps):
                ax.plot(
                    p[k, reached, 0],
                    p[k, reached, 1],
                    color=colour,
                    lw=0.6,
                    alpha=0.5,
                    label=label if k == 0 else None,
                )
            maxima.append(
                (
                    np.nanmax(
                        np.where(evaluator.reached[rows], ev.pos_err[0, rows], np.nan), axis=1
                    ),
                    colour,
                    label,
                )
            )
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(f"{drive.name}: {reps} repetitions")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.legend(loc="best", fontsize=8)
        bins = np.linspace(0, max(m.max() for m, _, _ in maxima) * 1.05, 25)
        for m, colour, label in maxima:
            hist.hist(
                m, bins=bins, color=colour, alpha=0.6, label=f"{label}: mean {m.mean():.3f} m"
            )
        hist.set_xlabel("maximum position error over the maneuver (m)")
        hist.set_ylabel("repetitions")
        hist.legend()
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
