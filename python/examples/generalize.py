"""The generalization study: each behavior on scenarios nobody tuned (``shoal.scenarios``),
drawn from wide ranges with a fixed master seed, each run headless in a process of its own.

    python python/examples/generalize.py [--count 40] [--behaviors school,predation,...]
        [--master-seed 1994] [--workers 2] [--think-every K] [--table FILE.md] [--json FILE]

Prints, for each behavior, the scenarios passed of those drawn and a row per scenario (what
was drawn, the figures, pass or fail).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context

from shoal.scenarios import BEHAVIORS, generate


def with_think_every(s, k: int):
    """The scenario `s` with its world's ``think_every`` set to `k`."""
    import dataclasses
    import tomllib

    import tomli_w

    doc = tomllib.loads(s.toml)
    doc["world"]["think_every"] = k
    return dataclasses.replace(s, toml=tomli_w.dumps(doc))


def run_one(toml: str, duration: float) -> dict:
    from shoal import run

    return run(toml, duration=duration)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=40)
    ap.add_argument("--behaviors", default=",".join(BEHAVIORS))
    ap.add_argument("--master-seed", type=int, default=1994)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument(
        "--think-every",
        type=int,
        default=None,
        help="set every scenario's world.think_every (perceive and think once every K steps)",
    )
    ap.add_argument("--table", default=None, help="write the Markdown table here")
    ap.add_argument("--json", default=None, help="write every scenario's figures here")
    a = ap.parse_args()

    behaviors = [b.strip() for b in a.behaviors.split(",") if b.strip()]
    scenarios = [s for b in behaviors for s in generate(b, a.count, a.master_seed)]
    if a.think_every is not None:
        scenarios = [with_think_every(s, a.think_every) for s in scenarios]
    from shoal import check

    for s in scenarios:
        problems = check(s.toml)
        if problems:
            print(f"{s.name} is invalid: {problems[0]['message']}", file=sys.stderr)
            return 2
    t0 = time.perf_counter()
    results: dict[str, dict] = {}
    with ProcessPoolExecutor(max_workers=a.workers, mp_context=get_context("spawn")) as pool:
        futures = {pool.submit(run_one, s.toml, s.duration): s for s in scenarios}
        for done, fut in enumerate(as_completed(futures), 1):
            s = futures[fut]
            results[s.name] = fut.result()
            print(f"{done}/{len(scenarios)} {s.name}: {'pass' if s.check(results[s.name]) else 'fail'}", file=sys.stderr, flush=True)
    wall = time.perf_counter() - t0

    lines = [
        f"Master seed {a.master_seed}, {a.count} scenarios a behavior"
        + (f", think_every = {a.think_every}" if a.think_every is not None else "")
        + f", {wall:.0f} s on {a.workers} workers.",
        "",
        "| behavior | criterion | passed |",
        "|---|---|---|",
    ]
    for b in behaviors:
        mine = [s for s in scenarios if s.behavior == b]
        passed = sum(s.check(results[s.name]) for s in mine)
        lines.append(f"| {b} | {mine[0].criterion}; 0 non-finite resets, 0 rock penetrations | {passed} of {len(mine)} |")
    for b in behaviors:
        lines += ["", f"### {b}", "", "| scenario | body m | fish | current BL/s | rocks | figures | pass |", "|---|---|---|---|---|---|---|"]
        for s in (s for s in scenarios if s.behavior == b):
            r = results[s.name]
            sc, ev, h = r["school"], r["events"], r["health"]
            figs = {
                "school": f"polarization {sc['polarization_mean']:.2f}, nearest {sc['nn_distance_bl_mean']:.2f} BL",
                "predation": f"{ev['prey_eaten']} eaten",
                "courtship": f"{ev['matings']} matings",
                "hook": f"{ev['hooked']} hooked",
            }[b]
            if h["nonfinite_resets"] or h["obstacle_penetrations"]:
                figs += f"; {h['nonfinite_resets']} resets, {h['obstacle_penetrations']} penetrations"
            p = s.params
            lines.append(
                f"| {s.name} | {p['body_length']:.3f} | {p['fish']} | {p['current_bl_s']:.2f} | {p['rocks']} | {figs} | "
                f"{'yes' if s.check(r) else 'no'} |"
            )
    text = "\n".join(lines)
    print(text)
    if a.table:
        with open(a.table, "w") as f:
            f.write(text + "\n")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({s.name: {"params": s.params, "summary": results[s.name], "pass": s.check(results[s.name])} for s in scenarios}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
