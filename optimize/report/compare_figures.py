"""The figures of ``odobench compare``, ``budget`` and ``optimizers``: per-seed points with
the median and its 90 % interval over seeds; the tuning criterion's convergence per seed."""

from pathlib import Path

import numpy as np

from odobench.sim.datasets import VALIDATED_ON
from odobench.sim.figures import pyplot
from odobench.sim.files import save_figure

CANDIDATES = (("table1", "tab:grey"), ("DSE-tuned", "tab:green"), ("DSA-tuned", "tab:pink"))


def _seed_points(ax, x: float, entry: dict, colour: str, label=None) -> None:
    """entry: {median, lo, hi, per_seed}: the seeds as dots, the median as a bar with the
    interval as its error bar."""
    values = np.asarray(entry["per_seed"], float)
    jitter = np.linspace(-0.06, 0.06, len(values)) if len(values) > 1 else np.zeros(1)
    ax.scatter(x + jitter, values, s=14, color=colour, alpha=0.6, zorder=3)
    ax.errorbar(
        x,
        entry["median"],
        yerr=[[entry["median"] - entry["lo"]], [entry["hi"] - entry["median"]]],
        fmt="_",
        markersize=18,
        capsize=5,
        color=colour,
        ecolor="black",
        zorder=4,
        label=label,
    )


def comparison_figure(validation: dict, path: Path, title: str) -> Path:
    """e_r,p and e_r,θ per validation dataset and candidate (log scale): each seed a dot, the
    median a bar with its 90 % interval; ``validation[on][candidate][metric]`` is
    {median, lo, hi, per_seed}."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, unit in ((axes[0], "e_rp", "m/m"), (axes[1], "e_rtheta_deg_per_m", "°/m")):
        for i, on in enumerate(VALIDATED_ON):
            for j, (tuned, colour) in enumerate(CANDIDATES):
                _seed_points(
                    ax,
                    i + (j - 1) * 0.27,
                    validation[on][tuned][key],
                    colour,
                    tuned if i == 0 else None,
                )
        ax.set_xticks([0, 1], ["validated on DSA", "validated on DSE"])
        ax.set_yscale("log")
        ax.set_ylabel(f"{key} ({unit})")
        ax.legend(title="median, 90 % interval")
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


def budget_figure(budgets: dict, path: Path, title: str) -> Path:
    """Validated e_r,p per budget (``BudgetStudyResult.summary()``), on DSA and DSE."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 4))
    names = list(budgets)
    for i, name in enumerate(names):
        for j, (on, colour) in enumerate((("DSA", "tab:pink"), ("DSE", "tab:green"))):
            entry = budgets[name]["validation"][on]["e_rp"]
            _seed_points(
                ax, i + (j - 0.5) * 0.3, entry, colour, f"validated on {on}" if i == 0 else None
            )
    ax.set_xticks(
        range(len(names)),
        [f"{n}\n{b['iterations']} it × {b['reps']} reps" for n, b in budgets.items()],
    )
    ax.set_yscale("log")
    ax.set_ylabel("e_rp (m/m)")
    ax.legend()
    ax.grid(alpha=0.3, axis="y")
    fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


def convergence_figure(curves: list[list[dict]], path: Path, title: str, marks=()) -> Path:
    """The best tuning criterion after each iteration, against iteration and against
    filter-steps: one thin line per seed (``curves[k]``: a tune result's trajectory), their
    median in black; ``marks``: iterations to mark (the budgets)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    n = min(len(c) for c in curves)
    costs = np.array([[t["best_cost"] for t in c[:n]] for c in curves])
    steps = np.array([[t["filter_steps"] for t in c[:n]] for c in curves])
    it = np.arange(1, n + 1)
    for k in range(len(curves)):
        axes[0].plot(it, costs[k], color="tab:blue", alpha=0.4, lw=1)
        axes[1].plot(steps[k], costs[k], color="tab:blue", alpha=0.4, lw=1)
    axes[0].plot(it, np.median(costs, axis=0), color="black", lw=2, label="median over seeds")
    axes[1].plot(
        np.median(steps, axis=0), np.median(costs, axis=0), color="black", lw=2, label="median"
    )
    for m in marks:
        axes[0].axvline(m, color="grey", ls=":", lw=1)
    axes[0].set_xlabel("PSO iteration")
    axes[1].set_xlabel("filter-steps")
    for ax in axes:
        ax.set_ylabel("best tuning criterion e_rp (m/m)")
        ax.set_yscale("log")
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


OPTIMIZER_COLOURS = {"pso": "tab:blue", "cmaes": "tab:orange", "random": "tab:grey"}


def optimizer_figure(report: dict, path: Path, title: str, close: float) -> Path:
    """Per sensor configuration (a panel each): the best tuning criterion so far relative to
    the best any optimizer found on that seed, against filter-steps: the median over seeds per
    optimizer with its per-seed lines thin; ``close``: the "within" line (e.g. 0.05)."""
    plt = pyplot()
    cfgs = list(report["sensors"])
    fig, axes = plt.subplots(1, len(cfgs), figsize=(5 * len(cfgs), 4), squeeze=False)
    for ax, cfg in zip(axes[0], cfgs, strict=True):
        runs = report["sensors"][cfg]["per_seed"]
        best = [min(o["tuning_criterion"] for o in r["optimizers"].values()) for r in runs]
        for name in report["optimizers"]:
            colour = OPTIMIZER_COLOURS.get(name, "black")
            curves = [r["optimizers"][name]["trajectory"] for r in runs]
            n = min(len(c) for c in curves)
            rel = np.array(
                [[t["best_cost"] / b for t in c[:n]] for c, b in zip(curves, best, strict=True)]
            )
            steps = np.array([[t["filter_steps"] for t in c[:n]] for c in curves])
            for k in range(len(curves)):
                ax.plot(steps[k], rel[k], color=colour, alpha=0.25, lw=1)
            ax.plot(
                np.median(steps, axis=0),
                np.median(rel, axis=0),
                color=colour,
                lw=2,
                label=f"{name} (median of {len(curves)} seeds)",
            )
        ax.axhline(1.0 + close, color="black", ls=":", lw=1, label=f"within {close:.0%} of best")
        ax.set_xlabel("filter-steps")
        ax.set_ylabel("best criterion / best found on the seed")
        ax.set_yscale("log")
        ax.set_title(cfg)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path
