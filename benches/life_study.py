#!/usr/bin/env python3
"""The selection study of docs/life.md: scenes/evolution.toml with its predator and without,
over several seeds, each a headless run of hours of simulated time. For each run: the
population (census), the generations reached, the life counts and the trait means of the
last generations against the founders'; then the drift of each trait with predators minus
without, per seed, and its mean and spread. Writes benches/results/life-study.json and
prints a markdown table.

    python3 benches/life_study.py [--shoal target/release/shoal] [--hours 3] [--seeds 1 2 3]
"""

import argparse
import concurrent.futures as cf
import json
import os
import statistics
import subprocess
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TRAITS = ["f0", "f1", "r", "persistence", "length_scale", "box_forward", "schools", "p1", "swim_gain"]


def scenes(tmp):
    with open(os.path.join(ROOT, "scenes/evolution.toml")) as f:
        text = f.read()
    # The same scene without its predator: its species table and population dropped.
    start = text.index('[[species]]\nname = "pike"')
    end = text.index("[life]")
    without = os.path.join(tmp, "evolution-no-predators.toml")
    with open(without, "w") as f:
        f.write(text[:start] + text[end:])
    return {"predators": os.path.join(ROOT, "scenes/evolution.toml"), "none": without}


def run(shoal, scene, seed, seconds, tmp, tag):
    summary = os.path.join(tmp, f"{tag}-{seed}.json")
    t0 = time.time()
    subprocess.run(
        [shoal, "run", scene, "--seed", str(seed), "--duration", str(seconds), "--quiet", "--summary-json", summary],
        check=True,
    )
    wall = time.time() - t0
    out = subprocess.run([shoal, "lineage", summary, "--json", "--species", "minnow"], check=True, capture_output=True)
    lin = json.loads(out.stdout)
    with open(summary) as f:
        s = json.load(f)
    return {"condition": tag, "seed": seed, "wall_s": wall, "sim_s": seconds, "lineage": lin, "events": s["events"]}


def late_means(gens, trait):
    """The mean of `trait` over the fishes of the last third of the generations (weighted by
    count), minus the founders' mean."""
    top = gens[-1]["generation"]
    late = [g for g in gens if g["generation"] >= max(1, top - top // 3)] or gens[-1:]
    n = sum(g["count"] for g in late)
    m = sum(g["means"][trait] * g["count"] for g in late) / n
    return m - gens[0]["means"][trait], n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--shoal", default=os.path.join(ROOT, "target/release/shoal"))
    ap.add_argument("--hours", type=float, default=3.0)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(ROOT, "benches/results/life-study.json"))
    a = ap.parse_args()
    seconds = a.hours * 3600
    with tempfile.TemporaryDirectory() as tmp:
        sc = scenes(tmp)
        with cf.ThreadPoolExecutor(a.jobs) as ex:
            futs = [ex.submit(run, a.shoal, sc[tag], seed, seconds, tmp, tag) for seed in a.seeds for tag in sc]
            runs = [f.result() for f in futs]
    with open(a.out, "w") as f:
        json.dump({"hours": a.hours, "seeds": a.seeds, "runs": runs}, f, indent=1)

    print(f"| condition | seed | generations | fishes lived | alive at end (min–max over the run) | spawnings | eggs laid / fertilized / hatched / grown | eaten | starved | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in runs:
        lin, c = r["lineage"], r["lineage"]["counts"]
        alive = [x["alive"] for x in lin["census"]]
        gens = lin["generations"]
        print(
            f"| {r['condition']} | {r['seed']} | {gens[-1]['generation']} | {sum(g['count'] for g in gens)} | "
            f"{alive[-1]} ({min(alive)}–{max(alive)}) | {c['spawnings']} | {c['eggs_laid']} / {c['eggs_fertilized']} / "
            f"{c['hatched']} / {c['grown']} | {c['eaten']} | {c['starved']} | {r['wall_s']:.0f} |"
        )
    print()
    print("| trait | drift with predators (per seed) | drift without | difference, mean ± sd over seeds |")
    print("|---|---|---|---|")
    for t in TRAITS:
        diffs, wp, wo = [], [], []
        for seed in a.seeds:
            p = next(r for r in runs if r["seed"] == seed and r["condition"] == "predators")
            n = next(r for r in runs if r["seed"] == seed and r["condition"] == "none")
            dp, _ = late_means(p["lineage"]["generations"], t)
            dn, _ = late_means(n["lineage"]["generations"], t)
            wp.append(dp)
            wo.append(dn)
            diffs.append(dp - dn)
        sd = statistics.stdev(diffs) if len(diffs) > 1 else 0.0
        print(
            f"| {t} | {', '.join(f'{x:+.4f}' for x in wp)} | {', '.join(f'{x:+.4f}' for x in wo)} | "
            f"{statistics.mean(diffs):+.4f} ± {sd:.4f} |"
        )


if __name__ == "__main__":
    main()
