"""The figure of ``odobench compare``: tuned on DSE vs on DSA, validated on both."""

from pathlib import Path

from odobench.sim.figures import pyplot
from odobench.sim.files import save_figure

CANDIDATES = (("table1", "tab:grey"), ("DSE-tuned", "tab:green"), ("DSA-tuned", "tab:pink"))


def comparison_figure(validation: dict, path: Path, title: str) -> Path:
    """Bars of e_r,p and e_r,θ per validation dataset and candidate (log scale);
    ``validation[on][candidate]`` is a criteria row."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, unit in ((axes[0], "e_rp", "m/m"), (axes[1], "e_rtheta_deg_per_m", "°/m")):
        for i, on in enumerate(("DSA", "DSE")):
            for j, (tuned, colour) in enumerate(CANDIDATES):
                ax.bar(
                    i + (j - 1) * 0.27,
                    validation[on][tuned][key],
                    0.25,
                    color=colour,
                    label=tuned if i == 0 else None,
                )
        ax.set_xticks([0, 1], ["validated on DSA", "validated on DSE"])
        ax.set_yscale("log")
        ax.set_ylabel(f"{key} ({unit})")
        ax.legend()
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path
