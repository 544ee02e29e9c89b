"""Learning to swim, as Grzeszczuk & Terzopoulos (SIGGRAPH 1995) learned the locomotion of
these bodies: CMA-ES searches the periodic muscle gaits of one fish for the fastest.

A gait is a frequency f and, for each of the twelve muscles, an amplitude a_i and a phase
φ_i: contraction_i(t) = a_i · (1 + sin(2π f t + φ_i)) / 2. Nothing else moves the fish:
its muscles bend the body and the water pushes back (the world runs the bodies alone). A
gait's speed is the distance its centre of mass covers over the last `--measure` seconds
of a `--settle` + `--measure` second trial, in body lengths per second, whatever the
direction. Every candidate of a generation swims at once, one fish each in one world.

    python python/examples/learn_swim.py [--generations 400] [--out gait.json]
        [--plot curve.png] [--record learned.shoal]
    python python/examples/learn_swim.py --play gait.json --record learned.shoal
    shoal view --replay learned.shoal

It first measures the best of 50 random gaits (uniform over the same ranges), then learns,
printing each generation's best and mean speed, and saves the best gait found (JSON).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import shoal

F_MIN, F_MAX = 0.5, 3.0  # gait frequency range, Hz (set by --fmin, --fmax)
PARAMS = 1 + 2 * shoal.MUSCLES  # frequency, 12 amplitudes, 12 phases
SPECIES = "prey"  # the built-in prey: 0.2 m


def decode(x: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """A gait from a point of the unit cube [0, 1]^25."""
    x = np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0)
    f = F_MIN + (F_MAX - F_MIN) * x[0]
    amp = x[1 : 1 + shoal.MUSCLES]
    phase = 2 * math.pi * x[1 + shoal.MUSCLES :]
    return f, amp, phase


def world_for(count: int, threads: int) -> tuple[shoal.World, list[int]]:
    """A world of `count` fishes at rest heading +x, the bodies alone (no contacts, so the
    fishes of one generation swim through each other without meeting)."""
    scene = (
        'name = "learn-swim"\ndt = 0.016666666666666666\nseed = 0\n'
        "[world]\nsize = [12.0, 8.0, 5.0]\nvisibility = 8.0\n"
        f'[[population]]\nspecies = "{SPECIES}"\ncount = 0\n'
    )
    w = shoal.World.from_scene(scene, threads=threads)
    w.set_physics_only(True)
    w.autonomous = False
    ids = [w.add_fish(SPECIES, [2.0, 4.0, 2.5], [1.0, 0.0, 0.0]) for _ in range(count)]
    return w, ids


def contractions(gaits: list[tuple[float, np.ndarray, np.ndarray]], t: float) -> np.ndarray:
    return np.array([a * 0.5 * (1.0 + np.sin(2 * math.pi * f * t + p)) for f, a, p in gaits])


def speeds(points: np.ndarray, settle: float, measure: float, threads: int) -> np.ndarray:
    """Speed (BL/s) of the gait of each row of `points` (k, 25)."""
    gaits = [decode(x) for x in points]
    w, ids = world_for(len(gaits), threads)
    bl = float(w.body_length[ids[0]])
    n_settle = round(settle / w.dt)
    n_total = n_settle + round(measure / w.dt)
    start = None
    for k in range(n_total):
        if k == n_settle:
            start = w.com[ids].copy()
        w.set_muscles_many(ids, contractions(gaits, w.time))
        w.step()
    moved = np.linalg.norm(w.com[ids] - start, axis=1)
    v = moved / measure / bl
    return np.where(np.isfinite(v), v, 0.0)


def swim_mc_speed(settle: float, measure: float) -> float:
    """The hand-tuned swim-MC at full speed (§2.3), measured as the gaits are."""
    w, ids = world_for(1, 1)
    w.command(ids[0], swim=1.0)
    w.step(round(settle / w.dt))
    start = w.com[ids[0]].copy()
    w.step(round(measure / w.dt))
    return float(np.linalg.norm(w.com[ids[0]] - start) / measure / w.body_length[ids[0]])


def play(gait: dict, record: str, duration: float) -> float:
    """Swims one fish with `gait` for `duration` s, recording it; returns its speed."""
    w, ids = world_for(1, 1)
    g = (gait["frequency_hz"], np.asarray(gait["amplitude"]), np.asarray(gait["phase_rad"]))
    w.record(record)
    start = w.com[ids[0]].copy()
    for _ in range(round(duration / w.dt)):
        w.set_muscles(ids[0], contractions([g], w.time)[0])
        w.step()
    w.stop_recording()
    return float(np.linalg.norm(w.com[ids[0]] - start) / duration / w.body_length[ids[0]])


def gait_json(x: np.ndarray, speed: float) -> dict:
    f, a, p = decode(x)
    return {
        "species": SPECIES,
        "frequency_hz": f,
        "amplitude": a.tolist(),
        "phase_rad": p.tolist(),
        "speed_bl_s": speed,
        "contraction": "a_i * (1 + sin(2*pi*f*t + phase_i)) / 2, muscle order of shoal.MUSCLES",
    }


def learn(
    generations: int,
    popsize: int,
    seed: int,
    settle: float,
    measure: float,
    threads: int,
    budget: float = float("inf"),
    t0: float | None = None,
) -> tuple[np.ndarray, float, list[dict]]:
    """CMA-ES over the unit cube of gaits, from its centre with σ = 0.3: the best gait
    found, its speed (BL/s) and the curve (each generation's best and mean speed)."""
    import cma

    t0 = time.perf_counter() if t0 is None else t0
    es = cma.CMAEvolutionStrategy([0.5] * PARAMS, 0.3, {"bounds": [0, 1], "popsize": popsize, "seed": seed, "verbose": -9})
    curve: list[dict] = []
    best_x, best_v = np.full(PARAMS, 0.5), -1.0
    for g in range(1, generations + 1):
        xs = es.ask()
        v = speeds(np.array(xs), settle, measure, threads)
        es.tell(xs, (-v).tolist())
        i = int(np.argmax(v))
        if v[i] > best_v:
            best_x, best_v = np.array(xs[i]), float(v[i])
        wall = time.perf_counter() - t0
        curve.append({"generation": g, "best": float(v[i]), "mean": float(v.mean()), "wall_s": wall})
        print(f"generation {g:3d}: best {v[i]:.3f}  mean {v.mean():.3f} BL/s   ({wall:.0f} s)", flush=True)
        if wall > budget:
            print(f"stopping: the {budget:g} s budget is spent", flush=True)
            break
    return best_x, best_v, curve


def main() -> int:
    global F_MIN, F_MAX
    ap = argparse.ArgumentParser(description="Learn a periodic muscle gait with CMA-ES.")
    ap.add_argument("--generations", type=int, default=400)
    ap.add_argument("--popsize", type=int, default=16)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--settle", type=float, default=5.0, help="seconds before measuring")
    ap.add_argument("--measure", type=float, default=15.0, help="seconds measured")
    ap.add_argument("--random", type=int, default=50, help="random gaits for the baseline")
    ap.add_argument("--fmin", type=float, default=F_MIN, help="lowest gait frequency searched, Hz")
    ap.add_argument("--fmax", type=float, default=F_MAX, help="highest gait frequency searched, Hz")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--budget", type=float, default=600.0, help="stop learning after this many wall seconds")
    ap.add_argument("--out", default="gait.json", help="where to save the best gait")
    ap.add_argument("--curve", default=None, help="write the learning curve (JSON) here")
    ap.add_argument("--plot", default=None, help="plot the learning curve (PNG) here")
    ap.add_argument("--record", default=None, help="record the learned gait swimming (.shoal)")
    ap.add_argument("--play", default=None, help="play a saved gait instead of learning")
    ap.add_argument("--duration", type=float, default=20.0, help="seconds played or recorded")
    a = ap.parse_args()
    if not 0 < a.fmin < a.fmax:
        ap.error(f"--fmin and --fmax must satisfy 0 < fmin < fmax (got {a.fmin}, {a.fmax})")
    F_MIN, F_MAX = a.fmin, a.fmax

    if a.play:
        gait = json.loads(Path(a.play).read_text())
        out = a.record or "gait.shoal"
        v = play(gait, out, a.duration)
        print(f"played {a.play}: {v:.3f} BL/s over {a.duration:g} s, recorded to {out} (shoal view --replay {out})")
        return 0

    t0 = time.perf_counter()
    rng = np.random.default_rng(a.seed)
    random_v = speeds(rng.uniform(0, 1, (a.random, PARAMS)), a.settle, a.measure, a.threads)
    best_random = float(random_v.max())
    print(f"best of {a.random} random gaits: {best_random:.3f} BL/s (median {np.median(random_v):.3f})", flush=True)
    tuned = swim_mc_speed(a.settle, a.measure)
    print(f"the hand-tuned swim-MC at full speed: {tuned:.3f} BL/s", flush=True)

    best_x, best_v, curve = learn(a.generations, a.popsize, a.seed, a.settle, a.measure, a.threads, a.budget, t0)
    wall = time.perf_counter() - t0
    gait = gait_json(best_x, best_v)
    gait["best_random_bl_s"] = best_random
    gait["median_random_bl_s"] = float(np.median(random_v))
    gait["swim_mc_bl_s"] = tuned
    gait["wall_s"] = wall
    Path(a.out).write_text(json.dumps(gait, indent=2))
    ratio = best_v / best_random if best_random > 0 else float("inf")
    print(
        f"learned {best_v:.3f} BL/s = {ratio:.1f}x the best random gait, {best_v / np.median(random_v):.1f}x the median, "
        f"{best_v / tuned:.2f}x the swim-MC, in {wall:.0f} s; saved {a.out}"
    )
    if a.curve:
        Path(a.curve).write_text(json.dumps({"best_random": best_random, "swim_mc": tuned, "curve": curve}, indent=2))
    if a.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 3.6), dpi=120)
        gens = [c["generation"] for c in curve]
        ax.plot(gens, [c["best"] for c in curve], label="best of generation")
        ax.plot(gens, [c["mean"] for c in curve], label="mean of generation")
        ax.axhline(best_random, color="grey", ls="--", label=f"best of {a.random} random gaits")
        ax.axhline(float(np.median(random_v)), color="grey", ls=":", label=f"median of {a.random} random gaits")
        ax.axhline(tuned, color="black", ls="-.", lw=1, label="hand-tuned swim-MC, full speed")
        ax.set_xlabel("generation")
        ax.set_ylabel("speed (body lengths / s)")
        ax.set_title(f"Learning to swim: CMA-ES, {a.popsize} gaits a generation, {wall:.0f} s")
        ax.legend(loc="lower right", fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(a.plot)
        print(f"plotted {a.plot}")
    if a.record:
        v = play(gait, a.record, a.duration)
        print(f"recorded the learned gait ({v:.3f} BL/s over {a.duration:g} s) to {a.record}: shoal view --replay {a.record}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
