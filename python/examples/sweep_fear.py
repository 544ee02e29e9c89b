"""A sweep: how the prey school of ``scenes/predator.toml`` holds together against the fear
threshold f₀ (above it a prey takes evasive action, §4.2) and the school's size, three seeds
each, for two values of the second threshold f₁, every run in a process of its own.

    python python/examples/sweep_fear.py [--backend local|ray] [--duration 60]
        [--plot docs/figures/sweep-fear.png] [--csv rows.csv]

Prints the table of runs (mean over seeds) and plots polarization and prey eaten against f₀.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import time
from pathlib import Path

import shoal

ROOT = Path(__file__).resolve().parents[2]
# f₀ must stay below f₁ (school while the nearest predator's fear is under f₁, flee above):
# the prey's own f₁ = 0.5, and 0.9 (school much longer under threat).
F1 = [0.5, 0.9]
F0 = [0.1, 0.2, 0.3, 0.4, 0.45]
# A prey sees 12 BL = 2.4 m (within the scene's 6 m visibility), where a predator's fear
# D₀/d (D₀ = 1 m) is already 1/2.4: every f₀ below that is crossed the moment a predator is
# seen, so all such thresholds act alike.
EDGE_FEAR = 1.0 / (12 * 0.2)
SIZES = [6, 12, 24]
METRICS = ["school.polarization_mean", "school.nn_distance_bl_mean", "events.prey_eaten", "health.nonfinite_resets"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(ROOT / "scenes" / "predator.toml"))
    ap.add_argument("--backend", choices=["local", "ray"], default="local")
    ap.add_argument("--ray-address", default=None, help="a Ray cluster to join (default: start one here)")
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--plot", default=None)
    ap.add_argument("--csv", default=None)
    a = ap.parse_args()

    grid = {"species.prey.mind.f1": F1, "species.prey.mind.f0": F0, "population.prey.count": SIZES}
    t = time.perf_counter()
    rows = shoal.sweep(
        a.scene,
        grid=grid,
        seeds=range(a.seeds),
        duration=a.duration,
        metrics=METRICS,
        backend=a.backend,
        workers=a.workers,
        ray_address=a.ray_address,
        progress=False,
    )
    wall = time.perf_counter() - t
    print(f"{len(rows)} runs of {a.duration:g} s on {a.backend} in {wall:.1f} s\n")
    print("| f1 | f0 | prey | polarization | nearest (BL) | prey eaten | non-finite resets |")
    print("|---|---|---|---|---|---|---|")
    table = {}
    for f1 in F1:
        for f0 in F0:
            for n in SIZES:
                rs = [
                    r
                    for r in rows
                    if (r["species.prey.mind.f1"], r["species.prey.mind.f0"], r["population.prey.count"]) == (f1, f0, n)
                ]
                m = {k: statistics.mean(r[k] for r in rs) for k in METRICS}
                sd = statistics.pstdev(r["school.polarization_mean"] for r in rs)
                table[(f1, f0, n)] = (m, sd)
                print(
                    f"| {f1} | {f0} | {n} | {m['school.polarization_mean']:.3f} ± {sd:.3f} | "
                    f"{m['school.nn_distance_bl_mean']:.2f} | {m['events.prey_eaten']:.1f} | "
                    f"{m['health.nonfinite_resets']:.0f} |"
                )
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    if a.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), dpi=120, sharey=True)
        for ax, f1 in zip(axes, F1):
            for n in SIZES:
                pol = [table[(f1, f0, n)][0]["school.polarization_mean"] for f0 in F0]
                err = [table[(f1, f0, n)][1] for f0 in F0]
                ax.errorbar(F0, pol, yerr=err, marker="o", capsize=3, label=f"{n} prey")
            ax.axvline(EDGE_FEAR, color="grey", ls=":", lw=1)
            ax.text(EDGE_FEAR, 0.05, " fear at the edge\n of a prey's sight", fontsize=7, color="grey", ha="right")
            ax.set_title(f"f₁ = {f1}", fontsize=9)
            ax.set_xlabel("fear threshold f₀")
            ax.set_ylim(0, 1)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        axes[0].set_ylabel("school polarization (second half)")
        fig.suptitle(
            f"One predator and a school: {len(rows)} runs of {a.duration:g} s, mean ± s.d. over {a.seeds} seeds",
            fontsize=10,
        )
        fig.tight_layout()
        Path(a.plot).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(a.plot)
        print(f"\nplotted {a.plot}")


if __name__ == "__main__":
    main()
