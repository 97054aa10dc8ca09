"""The figure of ``odobench realdrive``: the end errors of several logged drives (Fig. 22)."""

from pathlib import Path

from odobench.sim.figures import pyplot
from odobench.sim.files import save_figure


def end_error_boxplot(rows: list[dict], path: Path) -> Path:
    """Box plots of the end position and orientation errors; ``rows``: the drives' JSON rows
    (those without marks are left out)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(8, 4))
    for ax, key, unit in (
        (axes[0], "end_pos_error_m", "end position error (m)"),
        (axes[1], "end_yaw_error_deg", "end orientation error (°)"),
    ):
        ax.boxplot([r[key] for r in rows if key in r])
        ax.set_ylabel(unit)
        ax.set_xticks([1], [f"{len(rows)} drives"])
        ax.grid(alpha=0.3)
    fig.suptitle("End errors of the logged drives (Fig. 22)")
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path
