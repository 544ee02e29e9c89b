"""Speed side by side: two `shoal` binaries (before and after a change) benched in turn, in
one run on one machine, with the scale curve and the calibration of the second.

    python3 benches/compare.py --before OLD/shoal --after target/release/shoal --out benches/results/speed-DATE

Each configuration runs `--runs` times alternating before/after (pairing keeps the
comparison fair when the machine's speed drifts) and keeps each binary's best run. Writes
OUT.json (every run's report) and prints a Markdown table.
"""

import argparse
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from machine import cpu_name  # noqa: E402

CONFIGS = [
    ("bodies, 1 thread", ["--physics-only", "--fish", "1000", "--steps", "1000", "--threads", "1"]),
    ("bodies, 2 threads", ["--physics-only", "--fish", "1000", "--steps", "1000", "--threads", "2"]),
    ("full model 10,000, 1 thread", ["--fish", "10000", "--steps", "150", "--threads", "1"]),
    ("full model 10,000, 2 threads", ["--fish", "10000", "--steps", "150", "--threads", "2"]),
]
AFTER_ONLY = [
    ("full model 10,000, 2 threads, think_every 1", ["--fish", "10000", "--steps", "150", "--threads", "2", "--think-every", "1"]),
    ("full model 10,000, 2 threads, think_every 2", ["--fish", "10000", "--steps", "150", "--threads", "2", "--think-every", "2"]),
    ("full model 10,000, 2 threads, think_every 4", ["--fish", "10000", "--steps", "150", "--threads", "2", "--think-every", "4"]),
]


def bench(binary, args):
    out = subprocess.run([binary, "bench", "--json", *args], check=True, capture_output=True, text=True).stdout
    return json.loads(out)



def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", required=True)
    ap.add_argument("--after", required=True)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--out", required=True, help="path stem for OUT.json")
    ap.add_argument("--no-scale", action="store_true", help="skip the scale curve")
    a = ap.parse_args()
    runs = {}
    rows = []
    for name, args in CONFIGS:
        print(f"{name} …", file=sys.stderr)
        b, f = [], []
        for _ in range(a.runs):
            b.append(bench(a.before, args))
            f.append(bench(a.after, args))
        runs[name] = {"before": b, "after": f}
        best_b = max(r["realtime_fish"] for r in b)
        best_a = max(r["realtime_fish"] for r in f)
        rows.append((name, best_b, best_a))
    for name, args in AFTER_ONLY:
        print(f"{name} …", file=sys.stderr)
        f = [bench(a.after, args) for _ in range(a.runs)]
        runs[name] = {"after": f}
        rows.append((name, None, max(r["realtime_fish"] for r in f)))
    scale = None
    if not a.no_scale:
        print("scale curve …", file=sys.stderr)
        out = subprocess.run([a.after, "bench", "--scale", "--threads", "2", "--json"], check=True,
                             capture_output=True, text=True).stdout
        scale = json.loads(out)
    cal = {}
    for k in ("before", "after"):
        cal[k] = subprocess.run([getattr(a, k), "calibrate", "--json"], check=True, capture_output=True,
                                text=True).stdout
    result = {
        "date": time.strftime("%Y-%m-%d"),
        "cpu": cpu_name(),
        "cores": os.cpu_count(),
        "before": a.before,
        "after": a.after,
        "runs": runs,
        "scale": scale,
        "calibration_identical": cal["before"] == cal["after"],
    }
    with open(a.out + ".json", "w") as fh:
        json.dump(result, fh, indent=1)
    print(f"{result['date']}, {result['cpu']}, {result['cores']} cores; best of {a.runs}, alternating\n")
    print("| configuration | before: real-time fishes | after | × |")
    print("|---|---:|---:|---:|")
    for name, b, f in rows:
        ratio = f"{f / b:.2f}" if b else ""
        print(f"| {name} | {b:.0f} | {f:.0f} | {ratio} |" if b else f"| {name} | | {f:.0f} | |")
    print(f"\ncalibration identical: {result['calibration_identical']}")
    if scale:
        print("\n| fishes | real-time fishes | µs per fish-step | × the 1,000's | peak MiB | bytes per fish | marginal bytes per fish |")
        print("|---:|---:|---:|---:|---:|---:|---:|")
        for r in scale:
            print(f"| {r['fish']} | {r['realtime_fish']:.0f} | {r['us_per_fish_step']:.2f} | {r['cost_vs_smallest']:.2f} | "
                  f"{r['peak_rss_bytes'] / 2**20:.1f} | {r['rss_bytes_per_fish']:.0f} | {r['marginal_bytes_per_fish']:.0f} |")


if __name__ == "__main__":
    main()
