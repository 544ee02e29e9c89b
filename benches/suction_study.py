#!/usr/bin/env python3
"""Predation with the suction scaled: scenes/predator.toml (one predator, six schooling prey,
five rocks) for 180 s on seeds 1-8, with the predator's suction on prey scaled 0, 0.5 and 1
(`species.mouth.suction`, docs/scenes.md). For each run: the prey eaten, the non-finite
resets and rock penetrations. Prints a markdown table and writes the
rows as JSON (docs/physics.md, "Suction", gives the figures).

    python3 benches/suction_study.py [--shoal target/release/shoal] [--seeds 1 ... 8]
        [--scales 0 0.5 1] [--duration 180] [--jobs 2] [--out F.json]
"""

import argparse
import concurrent.futures as cf
import json
import os
import subprocess
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def scene(tmp, scale):
    """The predator scene with its predator's suction on prey scaled by `scale`."""
    with open(os.path.join(ROOT, "scenes/predator.toml")) as f:
        text = f.read()
    species = f'\n[[species]]\nname = "predator"\ninherits = "predator"\n\n[species.mouth]\nsuction = {scale}\n'
    at = text.index("[[population]]")
    path = os.path.join(tmp, f"predator-suction-{scale}.toml")
    with open(path, "w") as f:
        f.write(text[:at] + species.lstrip("\n") + "\n" + text[at:])
    return path


def run(shoal, path, scale, seed, duration, tmp):
    summary = os.path.join(tmp, f"s{scale}-{seed}.json")
    subprocess.run(
        [shoal, "run", path, "--seed", str(seed), "--duration", str(duration), "--summary-json", summary, "--quiet"],
        check=True,
    )
    with open(summary) as f:
        s = json.load(f)
    health = s["health"]
    return {
        "scale": scale,
        "seed": seed,
        "eaten": s["events"]["prey_eaten"],
        "nonfinite_resets": health["nonfinite_resets"],
        "obstacle_penetrations": health["obstacle_penetrations"],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--shoal", default=os.path.join(ROOT, "target/release/shoal"))
    ap.add_argument("--seeds", type=int, nargs="+", default=list(range(1, 9)))
    ap.add_argument("--scales", type=float, nargs="+", default=[0.0, 0.5, 1.0])
    ap.add_argument("--duration", type=float, default=180.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        paths = {k: scene(tmp, k) for k in a.scales}
        with cf.ProcessPoolExecutor(a.jobs) as pool:
            jobs = [pool.submit(run, a.shoal, paths[k], k, s, a.duration, tmp) for k in a.scales for s in a.seeds]
            rows = [j.result() for j in jobs]
    print("| suction | " + " | ".join(f"seed {s}" for s in a.seeds) + " | seeds with >= 3 eaten |")
    print("|---|" + "---:|" * (len(a.seeds) + 1))
    for k in a.scales:
        rs = [r for r in rows if r["scale"] == k]
        cells = [str(r["eaten"]) for r in rs]
        fed = sum(r["eaten"] >= 3 for r in rs)
        print(f"| {k:g} | " + " | ".join(cells) + f" | {fed} of {len(rs)} |")
    bad = [r for r in rows if r["nonfinite_resets"] or r["obstacle_penetrations"]]
    print(f"\nruns with non-finite resets or rock penetrations: {len(bad)}")
    if a.out:
        with open(a.out, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
