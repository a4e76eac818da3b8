"""The paper's claim from Python: run the paper-claim sweep, load its runs, print the
stretch of each planner with its 95% confidence interval, and save a plot.

    pip install "./crates/wsan_py[pandas,plot]"
    python examples/paper_claim.py --out out/paper-claim

It needs pandas and matplotlib (the extras ``pandas`` and ``plot``) and says so before it
runs anything if either is missing.

The sweep (configs/sweeps/paper-claim.toml) draws 9 obstacles and a fire per seed on the
paper's 20 x 20 grid and runs the paper's planner and optimal A* on each; stretch is the
path length over the optimal one.
"""

import argparse
import importlib.util
import json
import sys
from pathlib import Path

import wsan

ROOT = Path(__file__).resolve().parents[1]


def needs(*modules: str) -> None:
    """Stops with what to install if a module this example uses is missing, before any work."""
    missing = [m for m in modules if importlib.util.find_spec(m) is None]
    if missing:
        sys.exit(
            f"{Path(__file__).name} needs {', '.join(missing)}: "
            'pip install "./crates/wsan_py[pandas,plot]" (from the repository root)'
        )


def main() -> None:
    needs("pandas", "matplotlib")
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/paper-claim"), help="batch folder")
    parser.add_argument("--jobs", type=int, default=None, help="worker threads")
    args = parser.parse_args()

    wsan.batch(ROOT / "configs/sweeps/paper-claim.toml", args.out, jobs=args.jobs)
    runs = wsan.load_runs(args.out)

    # The batch's own statistics (Student's t intervals of the mean), per planner.
    summary = json.loads((args.out / "summary.json").read_text())
    print(f"{'planner':8} {'runs':>5} {'success':>8} {'stretch':>8}   95% CI")
    rows = []
    for point in summary["points"]:
        planner = point["point"]["actors.0.planner"]
        s = point["metrics"]["stretch"]
        lo, hi = s["ci95"]
        rows.append((planner, s["mean"], lo, hi))
        print(f"{planner:8} {point['runs']:5} {point['success_rate']:8.3f} {s['mean']:8.4f}   [{lo:.4f}, {hi:.4f}]")
        # The table and the summary agree.
        mine = runs.loc[runs["actors.0.planner"] == planner, "stretch"].dropna()
        assert len(mine) == s["count"] and abs(mine.mean() - s["mean"]) < 1e-6

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.5))
    names = [r[0] for r in rows]
    means = [r[1] for r in rows]
    errors = [[r[1] - r[2] for r in rows], [r[3] - r[1] for r in rows]]
    ax.bar(names, means, yerr=errors, capsize=6, color=["#d95f02", "#1b9e77"])
    ax.set_ylim(1.0, max(r[3] for r in rows) * 1.02)
    ax.set_ylabel("stretch (path / optimal length)")
    ax.set_title(f"Paper's claim: {len(runs)} runs, 95% CI")
    fig.tight_layout()
    picture = args.out / "stretch.png"
    fig.savefig(picture, dpi=120)
    print(f"plot: {picture}")


if __name__ == "__main__":
    main()
