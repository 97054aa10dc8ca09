"""Figures of the datasets: state coverage (Fig. 17), the DSE path (Fig. 13), a DSA gallery.

matplotlib is imported inside the functions (headless Agg backend), so importing ``sim``
never needs it.
"""

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from odobench.sim.coverage import state_samples
from odobench.sim.feasible import FeasibleSet
from odobench.sim.files import save_figure
from odobench.sim.record import Drive


def pyplot():
    """matplotlib.pyplot on the headless Agg backend (imported on first use)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _vehicle_outline(ax, x, y, yaw, length=4.5, width=1.8, **style):
    corners = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1], [1, 1]]) * [length / 2, width / 2]
    c, s = np.cos(yaw), np.sin(yaw)
    pts = corners @ np.array([[c, s], [-s, c]]) + [x, y]
    ax.plot(pts[:, 0], pts[:, 1], **style)


def state_coverage_figure(
    dsa: Sequence[Drive], dse: Sequence[Drive], feasible: FeasibleSet, path: Path
) -> Path:
    """Fig. 17: (v, β, ω) of both datasets over the feasible boundary surfaces."""
    plt = pyplot()
    fig = plt.figure(figsize=(8, 6.5))
    ax = fig.add_subplot(projection="3d")
    vv, bb, ww = feasible.boundary(31, 25)
    for k in range(2):
        ax.plot_surface(
            vv[k] * 3.6, np.degrees(bb[k]), ww[k], color="grey", alpha=0.15, linewidth=0
        )
    for drives, colour, label in ((dsa, "tab:pink", "DSA"), (dse, "tab:green", "DSE")):
        s = state_samples(drives)[::20]
        ax.scatter(
            s[:, 0] * 3.6, np.degrees(s[:, 2]), s[:, 1], s=2, c=colour, label=label, alpha=0.6
        )
    ax.set_xlabel("v (km/h)")
    ax.set_ylabel("β (°)")
    ax.set_zlabel("ω (rad/s)")
    ax.set_title("Vehicle states of DSA and DSE within the feasible set (grey)")
    ax.legend(loc="upper left")
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


def dse_path_figure(dse_source: Drive, segments: Sequence[Drive], path: Path) -> Path:
    """Fig. 13: the generated efficient maneuver, coloured by test-case segment."""
    plt = pyplot()
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 5.5), width_ratios=[1.2, 1])
    cmap = plt.get_cmap("tab10")
    for k, seg in enumerate(segments):
        ax.plot(seg.x, seg.y, color=cmap(k % 10), lw=1.5, label=seg.name)
        ax.plot(seg.x[0], seg.y[0], "o", color=cmap(k % 10), ms=4)
    _vehicle_outline(ax, dse_source.x[0], dse_source.y[0], dse_source.yaw[0], color="k", lw=1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(
        f"DSE: {dse_source.distance:.0f} m, {dse_source.duration:.0f} s, {len(segments)} segments"
    )
    ax.legend(fontsize=7, ncol=2)
    ax2.plot(dse_source.t, dse_source.v * 3.6, label="v (km/h)")
    ax2.plot(dse_source.t, np.degrees(dse_source.beta) / 10, label="β (10°)")
    ax2.plot(dse_source.t, dse_source.omega * 10, label="ω (0.1 rad/s)")
    ax2.set_xlabel("t (s)")
    ax2.set_title("stationary states, 5 s each, 3 s transitions")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


def dsa_gallery_figure(maneuvers, drives: Sequence[Drive], path: Path) -> Path:
    """The DSA scenarios: every variant's path, start (circle) and final pose (outline)."""
    plt = pyplot()
    scenarios = list(dict.fromkeys(m.scenario for m in maneuvers))
    cols = 4
    rows = -(-len(scenarios) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.8 * rows))
    cmap = plt.get_cmap("tab10")
    for ax, scenario in zip(axes.flat, scenarios, strict=False):
        k = 0
        for m, d in zip(maneuvers, drives, strict=True):
            if m.scenario != scenario:
                continue
            ax.plot(d.x, d.y, color=cmap(k), lw=1.2, label=m.name)
            _vehicle_outline(ax, d.x[-1], d.y[-1], d.yaw[-1], color=cmap(k), lw=0.8)
            k += 1
        _vehicle_outline(ax, 0.0, 0.0, 0.0, color="k", lw=0.8, ls="--")
        ax.set_aspect("equal")
        lo, hi = ax.get_ylim()
        if hi - lo < 8:  # keep flat paths (turns on the spot) readable
            mid = (hi + lo) / 2
            ax.set_ylim(mid - 4, mid + 4)
        ax.set_title(scenario, fontsize=9)
        ax.legend(fontsize=6)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(scenarios) :]:
        ax.axis("off")
    fig.suptitle("DSA: 35 parking maneuvers from 8 scenarios (dashed: start pose)")
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def tyre_curves_figure(lateral, longitudinal, load: float, path: Path) -> Path:
    """The tyre rig's curves (``sim.tyre_rig.RigCurve``): F_y against α, F_x against κ, with
    the linear stiffness and the friction limit the parameters promise."""
    plt = pyplot()
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    a.plot(np.degrees(lateral.measured_slip), lateral.force / 1e3, "o-", ms=3)
    a.set(xlabel="slip angle α (°)", ylabel="lateral force F_y (kN)", title="F_y against α")
    b.plot(longitudinal.measured_slip * 100, longitudinal.force / 1e3, "o-", ms=3)
    b.set(xlabel="slip ratio κ (%)", ylabel="longitudinal force F_x (kN)", title="F_x against κ")
    for ax in (a, b):
        ax.axhline(0, color="0.7", lw=0.8)
        ax.axvline(0, color="0.7", lw=0.8)
        ax.grid(alpha=0.3)
    fig.suptitle(f"tyre rig at F_z = {load / 1e3:.2f} kN, 1 m/s")
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path
