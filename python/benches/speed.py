"""Speed of the Python package, side by side in one run (``make bench-python``):

1. Stepping a 1,000-fish world (the full model: perception, minds, schooling) from Python,
   ``World.step(600)``, against the command line stepping the same scene,
   ``shoal bench --scene S --steps 600`` (both after a 60-step warm-up), on 1 and 2 threads.
2. The cost of one ``World.step(1)`` call on a one-fish world beyond the step itself.
3. The swimming environments against Gymnasium's MuJoCo ``Swimmer-v5``, in simulated seconds
   per wall-clock second with random actions: one environment, and vectorized.

Rounds alternate the two sides of each comparison, so a change in the machine's speed during
the run touches both; the medians are reported. Prints a Markdown report and writes JSON
(``--json FILE``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import shoal

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "target" / "release" / "shoal"

THOUSAND = """name = "thousand"
description = "1,000 prey in a large tank"
dt = 0.016666666666666666
seed = 1

[world]
size = [40.0, 30.0, 10.0]
visibility = 8.0

[[population]]
species = "prey"
count = 1000
"""


def median(xs):
    return statistics.median(xs)


def cli_vs_python(rounds: int) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory() as d:
        scene = Path(d) / "thousand.toml"
        scene.write_text(THOUSAND)
        for threads in (1, 2):
            cli, py = [], []
            for _ in range(rounds):
                out = subprocess.run(
                    [CLI, "bench", "--scene", scene, "--steps", "600", "--threads", str(threads), "--json"],
                    check=True,
                    capture_output=True,
                    text=True,
                ).stdout
                cli.append(json.loads(out)["seconds"])
                w = shoal.World.from_scene(scene, threads=threads)
                w.step(60)
                t = time.perf_counter()
                w.step(600)
                py.append(time.perf_counter() - t)
            c, p = median(cli), median(py)
            rows.append(
                {
                    "threads": threads,
                    "cli_s": c,
                    "python_s": p,
                    "overhead_pct": 100 * (p / c - 1),
                    "cli_rounds": cli,
                    "python_rounds": py,
                }
            )
    return rows


def one_fish_world() -> tuple[shoal.World, int]:
    w = shoal.World.from_scene('name = "one"\n[[population]]\nspecies = "prey"\ncount = 0\n')
    w.set_physics_only(True)
    fid = w.add_fish("prey", [5.0, 4.0, 2.5])
    w.command(fid, swim=1.0)
    return w, fid


def step_overhead(rounds: int, n: int = 20000) -> dict:
    calls, bulk = [], []
    for _ in range(rounds):
        w, _ = one_fish_world()
        t = time.perf_counter()
        for _ in range(n):
            w.step()
        calls.append(time.perf_counter() - t)
        w, _ = one_fish_world()
        t = time.perf_counter()
        w.step(n)
        bulk.append(time.perf_counter() - t)
    c, b = median(calls), median(bulk)
    return {"calls": n, "step1_us": 1e6 * c / n, "bulk_us_per_step": 1e6 * b / n, "overhead_us": 1e6 * (c - b) / n}


def time_single(make, steps: int, rounds: int, seed: int = 0) -> list[float]:
    """Simulated seconds per wall second of a single environment under random actions."""
    out = []
    for r in range(rounds):
        env = make()
        env.reset(seed=seed + r)
        acts = np.random.default_rng(r).uniform(-1, 1, (steps,) + env.action_space.shape).astype(np.float32)
        dt = env.unwrapped.dt
        t = time.perf_counter()
        for a in acts:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        out.append(steps * dt / (time.perf_counter() - t))
        env.close()
    return out


def time_vector(make, n: int, steps: int, rounds: int) -> list[float]:
    out = []
    for r in range(rounds):
        env = make(n)
        env.reset(seed=r)
        acts = np.random.default_rng(r).uniform(-1, 1, (steps,) + env.action_space.shape).astype(np.float32)
        dt = env.unwrapped.dt if hasattr(env.unwrapped, "dt") else env.get_attr("dt")[0]
        t = time.perf_counter()
        for a in acts:
            env.step(a)
        out.append(n * steps * dt / (time.perf_counter() - t))
        env.close()
    return out


def envs_vs_swimmer(rounds: int) -> dict:
    import gymnasium as gym

    from shoal.envs import SwimVectorEnv

    single = {
        "shoal/Swim-v0": median(time_single(lambda: gym.make("shoal/Swim-v0"), 2000, rounds)),
        "Swimmer-v5": median(time_single(lambda: gym.make("Swimmer-v5"), 2000, rounds)),
    }
    vector = []
    for n in (16, 64, 256):
        steps = max(20, 6400 // n)
        row = {"num_envs": n}
        row["Swimmer-v5 sync"] = median(
            time_vector(lambda k: gym.make_vec("Swimmer-v5", num_envs=k, vectorization_mode="sync"), n, steps, rounds)
        )
        if n == 16:
            row["Swimmer-v5 async"] = median(
                time_vector(lambda k: gym.make_vec("Swimmer-v5", num_envs=k, vectorization_mode="async"), n, steps, rounds)
            )
        for threads in (1, 2):
            row[f"shoal vector {threads}T"] = median(
                time_vector(lambda k: SwimVectorEnv(num_envs=k, threads=threads), n, steps, rounds)
            )
        vector.append(row)
    return {"single": single, "vector": vector}


def machine() -> dict:
    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import gymnasium

    info = {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "gymnasium": gymnasium.__version__,
        "shoal": shoal.__version__,
        "date": time.strftime("%Y-%m-%d"),
    }
    try:
        import mujoco

        info["mujoco"] = mujoco.__version__
    except ImportError:
        pass
    return info


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--json", default=None, help="write the figures here")
    ap.add_argument("--no-mujoco", action="store_true", help="skip the Swimmer-v5 comparison")
    a = ap.parse_args()
    if not CLI.exists():
        print(f"{CLI} is missing: run `make build` first", file=sys.stderr)
        return 2
    res = {"machine": machine()}
    res["cli_vs_python"] = cli_vs_python(a.rounds)
    res["step_overhead"] = step_overhead(a.rounds)
    if not a.no_mujoco:
        res["envs"] = envs_vs_swimmer(a.rounds)

    m = res["machine"]
    print(f"## Python speed ({m['date']}, {m['cpu']}, {m['cores']} cores, Python {m['python']})\n")
    print("1,000-fish world, 600 steps (full model), median of", a.rounds, "alternating rounds:\n")
    print("| threads | `shoal bench --scene` s | `World.step(600)` s | Python overhead |")
    print("|---|---|---|---|")
    for r in res["cli_vs_python"]:
        print(f"| {r['threads']} | {r['cli_s']:.3f} | {r['python_s']:.3f} | {r['overhead_pct']:+.1f}% |")
    s = res["step_overhead"]
    print(
        f"\n`World.step(1)` on one fish: {s['step1_us']:.1f} µs a call against {s['bulk_us_per_step']:.1f} µs "
        f"a step inside `step({s['calls']})`: {s['overhead_us']:.1f} µs of overhead a call.\n"
    )
    if "envs" in res:
        e = res["envs"]
        sw = e["single"]["Swimmer-v5"]
        print("Simulated seconds per wall-clock second, random actions:\n")
        print("| environment | sim-s / s | × Swimmer-v5 |")
        print("|---|---|---|")
        for k, v in e["single"].items():
            print(f"| {k} (single) | {v:.0f} | {v / sw:.2f} |")
        for row in e["vector"]:
            base = row["Swimmer-v5 sync"]
            for k, v in row.items():
                if k != "num_envs":
                    print(f"| {k}, {row['num_envs']} envs | {v:.0f} | {v / base:.2f} |")
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
