"""Is a cheaper tuning budget as good? Two ``odobench sensitivity`` runs of the same cells and
seeds — a baseline budget and a candidate — compared row by row on their tuned e_r,p.

    python scripts/compare_budgets.py BASELINE_DIR CANDIDATE_DIR --out DIR [--revalidate]

Each run directory holds seed_variation.csv (the seed band's cells at both seeds). For every
tuned row (cell × seed × tuning on DSE or DSA × validation on DSA or DSE), the candidate's
e_r,p over the baseline's, both validated on the cell's held-out noise stream (the same noise
where both runs draw it with the same code), so the ratio is paired by cell and seed. The
yardstick is the baseline's own seed band (``report.sensitivity``'s: the 90th percentile of
how far the second seed moves a single e_r,p): the candidate is as good where at least
``WITHIN`` of its ratios lie inside that band and their median is not above 1 beyond its
interval. Writes DIR/comparison.json (every ratio, the band, the verdict),
DIR/ratios.png and DIR/report.md.

``--revalidate``: the baseline's tuned σ's (its task files, ``seed-*/tasks/``) validated again
with this code first, into DIR/baseline-revalidated/: where the two runs were made by code
that draws some noise otherwise, both sides then meet the same validation noise, and the
JSON also gives how far the new draw alone moved the baseline's rows.
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np

WITHIN = 0.90  # the share of rows inside the seed band the candidate must reach


def _rows(directory: Path) -> dict:
    from odobench.optimize.tuning.sweep_rows import read_seeded

    return {(seed, *row.key): row for seed, row in read_seeded(directory / "seed_variation.csv")}


def _budget(directory: Path) -> dict:
    from odobench.optimize.tuning.sweep import stored_identity

    found = json.loads((directory / "seed-0" / "sweep.json").read_text())["identity"]
    identity = stored_identity(found)
    return {k: identity.get(k) for k in ("particles", "iterations", "reps", "validation_reps")}


def revalidate(baseline: Path, into: Path) -> None:
    """Validate every task file of ``baseline``'s seed-*/tasks/ with this code, as its sweep
    task did (the cell's seed, its validation repetitions, its world), into
    into/seed_variation.csv; into/seed-0/sweep.json is the baseline's."""
    import shutil

    from odobench.optimize.tuning.results import TaskResult
    from odobench.optimize.tuning.sweep_rows import SweepRow, write_rows
    from odobench.optimize.tuning.sweep_task import _cases
    from odobench.optimize.tuning.tune import validate
    from odobench.sim.datasets import VALIDATED_ON
    from odobench.sim.drive import default_vehicle
    from odobench.sim.sensors.config import SensorConfig

    r_xy = default_vehicle().geometry.r_xy
    rows, seeds = [], []
    for folder in sorted(baseline.glob("seed-*")):
        for path in sorted((folder / "tasks").glob("*.json")):
            task = TaskResult.from_json(json.loads(path.read_text()), str(path))
            config = SensorConfig.from_classes(*task.cell)
            for on in VALIDATED_ON:
                cases = _cases(on, task.world["name"])
                reps = task.budget["validation_reps"]
                found = validate(cases, config, task.sigmas, reps=reps, seed=task.seed, r_xy=r_xy)
                rows.append(SweepRow.of(task.cell, task.tuned_on, on, found.criteria.row()))
                seeds.append(int(folder.name.removeprefix("seed-")))
    (into / "seed-0").mkdir(parents=True, exist_ok=True)
    shutil.copy(baseline / "seed-0" / "sweep.json", into / "seed-0" / "sweep.json")
    write_rows(into / "seed_variation.csv", rows, seed=seeds)


def redraw_movement(stored: Path, redrawn: Path) -> dict:
    """How far validating the same σ's on the redrawn noise moved each row's e_r,p: the
    median and the 90th percentile of |log ratio| as a factor, against the seed band."""
    a, b = _rows(stored), _rows(redrawn)
    ratios = [b[k].value("e_rp") / a[k].value("e_rp") for k in sorted(a) if k in b]
    spread = np.abs(np.log10(ratios))
    return {
        "rows": len(ratios),
        "median_factor": float(10 ** np.median(spread)),
        "p90_factor": float(10 ** np.percentile(spread, 90)),
    }


def compare(baseline: Path, candidate: Path) -> dict:
    from odobench.optimize.report.sensitivity import seed_band
    from odobench.optimize.tuning.seeds import median_interval
    from odobench.optimize.tuning.tunings import OPTIMIZED

    base, cand = _rows(baseline), _rows(candidate)
    seeds = sorted({k[0] for k in base})
    if len(seeds) != 2:
        raise SystemExit(f"{baseline}: seed_variation.csv needs two seeds, has {seeds}")
    by_seed = [[r for k, r in base.items() if k[0] == s] for s in seeds]
    band = seed_band(*by_seed).single
    pairs = []
    for key in sorted(k for k in base if k[4] in OPTIMIZED):
        if key not in cand:
            raise SystemExit(f"{candidate}: no row for {key}")
        seed, w, s, g, tuned, on = key
        ratio = cand[key].value("e_rp") / base[key].value("e_rp")
        pairs.append(
            {
                "cell": f"W{w}-S{s}-G{g}",
                "seed": seed,
                "tuned_on": str(tuned),
                "validated_on": str(on),
                "baseline_e_rp": base[key].value("e_rp"),
                "candidate_e_rp": cand[key].value("e_rp"),
                "ratio": ratio,
                "within_band": bool(1 / band <= ratio <= band),
            }
        )
    ratios = [p["ratio"] for p in pairs]
    median = median_interval(ratios)
    within = float(np.mean([p["within_band"] for p in pairs]))
    as_good = within >= WITHIN and median.lo <= 1.0
    return {
        "baseline": {"directory": str(baseline), "budget": _budget(baseline)},
        "candidate": {"directory": str(candidate), "budget": _budget(candidate)},
        "seed_band": band,
        "rows": len(pairs),
        "within_band_share": within,
        "median_ratio": median.to_json(),
        "by_tuning": {
            f"{t} on {on}": median_interval(
                [p["ratio"] for p in pairs if p["tuned_on"] == t and p["validated_on"] == on]
            ).to_json()
            for t in ("DSE", "DSA")
            for on in ("DSA", "DSE")
        },
        "as_good": as_good,
        "rule": f"≥ {WITHIN:.0%} of the rows inside the baseline's seed band and the median "
        "ratio's interval reaching 1 or below",
        "pairs": pairs,
    }


def figure(result: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.2))
    colours = {"DSE": "tab:blue", "DSA": "tab:orange"}
    markers = {"DSA": "o", "DSE": "s"}
    for p in result["pairs"]:
        gyro = int(p["cell"].split("G")[1]) + (0.12 if p["seed"] else -0.12)
        ax.scatter(
            gyro,
            p["ratio"],
            color=colours[p["tuned_on"]],
            marker=markers[p["validated_on"]],
            s=28,
            alpha=0.8,
        )
    band = result["seed_band"]
    ax.axhspan(1 / band, band, color="0.9", zorder=0, label=f"baseline's seed band ×{band:.2f}")
    ax.axhline(1.0, color="0.4", lw=0.8)
    ax.set_yscale("log")
    ax.set_xlabel("gyro class (W3-S3; left: seed 0, right: seed 1)")
    b, c = result["baseline"]["budget"], result["candidate"]["budget"]
    ax.set_ylabel("e_r,p: candidate / baseline")
    ax.set_title(
        f"{c['iterations']} iterations × {c['reps']} reps against "
        f"{b['iterations']} × {b['reps']} (16 particles), paired per row"
    )
    for t, col in colours.items():
        ax.scatter([], [], color=col, label=f"tuned on {t}")
    for on, m in markers.items():
        ax.scatter([], [], color="0.3", marker=m, label=f"validated on {on}")
    ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def report(result: dict) -> str:
    b, c = result["baseline"]["budget"], result["candidate"]["budget"]
    m = result["median_ratio"]
    lines = [
        "# Candidate budget against baseline, paired per row",
        "",
        f"Baseline {b['particles']} × {b['iterations']} iterations × {b['reps']} repetitions, "
        f"candidate {c['particles']} × {c['iterations']} × {c['reps']}; validated on "
        f"{b['validation_reps']} and {c['validation_reps']} repetitions of each cell's held-out "
        "noise stream.",
        "",
        f"- rows: {result['rows']} (cells × seeds × tunings × validations)",
        f"- the baseline's seed band: ×{result['seed_band']:.2f}",
        f"- inside it: {result['within_band_share']:.0%} of the rows",
        f"- median ratio: {m['median']:.3f} [{m['lo']:.3f}, {m['hi']:.3f}]",
        f"- verdict ({result['rule']}): **{'as good' if result['as_good'] else 'not as good'}**",
        "",
        "| tuning | validated on | median ratio [90 % interval] |",
        "| --- | --- | --- |",
    ]
    for name, v in result["by_tuning"].items():
        tuned, on = name.split(" on ")
        lines.append(f"| {tuned} | {on} | {v['median']:.3f} [{v['lo']:.3f}, {v['hi']:.3f}] |")
    lines += ["", "![ratios](ratios.png)", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("baseline", type=Path)
    p.add_argument("candidate", type=Path)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument(
        "--revalidate", action="store_true", help="validate the baseline's σ's with this code"
    )
    args = p.parse_args(argv)
    baseline = args.baseline
    if args.revalidate:
        baseline = args.out / "baseline-revalidated"
        revalidate(args.baseline, baseline)
    result = compare(baseline, args.candidate)
    if args.revalidate:
        result["redraw_of_the_baseline"] = redraw_movement(args.baseline, baseline)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "comparison.json").write_text(json.dumps(result, indent=2) + "\n")
    figure(result, args.out / "ratios.png")
    (args.out / "report.md").write_text(report(result))
    print(json.dumps({k: v for k, v in result.items() if k != "pairs"}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
