"""`make bench-peers`: Shoal against its peers, all measured in one run on one machine.

- Mesa's BoidFlockers (`mesa_boids.py`) at 1,000 agents: agent-steps per second against
  Shoal's full model (perception, minds, behavior, motor, forces, integration, contacts) at
  1,000 fishes on the reef, on one thread (Mesa uses one core) and on two.
- A MuJoCo N-link swimmer in MuJoCo's fluid model (`mujoco_swimmer.py`) at the largest time
  step that still swims: real-time swimmers per core against Shoal's bodies alone
  (`shoal bench --physics-only`) on one thread.

Each figure is the best of `--rounds` rounds in which the peers and Shoal take turns. Prints
a table with the ratios; `--json FILE` also writes every figure.
"""

import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
from machine import cpu_name  # noqa: E402


def run_json(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)



def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shoal", default="target/release/shoal", help="the shoal binary")
    ap.add_argument("--json", help="write every figure to this file")
    ap.add_argument("--rounds", type=int, default=3, help="rounds of every measurement; the best is kept")
    a = ap.parse_args()
    py = sys.executable
    shoal = lambda *args: run_json([a.shoal, "bench", "--json", *args])
    print("MuJoCo swimmer: the largest time step that still swims …", file=sys.stderr)
    swimmer = run_json([py, os.path.join(HERE, "mujoco_swimmer.py"), "--runs", "1"])
    # Each figure the best of three rounds, the peers and Shoal taking turns within each, so
    # that a machine whose speed drifts does not favour either.
    mesa, full, bodies = None, {1: None, 2: None}, None
    best = lambda old, new, key: new if old is None or new[key] > old[key] else old
    for round in range(a.rounds):
        print(f"round {round + 1} of {a.rounds} …", file=sys.stderr)
        m = run_json([py, os.path.join(HERE, "mesa_boids.py"), "--agents", "1000", "--runs", "1"])
        mesa = best(mesa, m, "agent_steps_per_s")
        for t in (1, 2):
            full[t] = best(full[t], shoal("--fish", "1000", "--steps", "300", "--threads", str(t)), "fish_steps_per_s")
        s = run_json([py, os.path.join(HERE, "mujoco_swimmer.py"), "--dt", str(swimmer["dt"]), "--runs", "1"])
        if s["steps_per_s"] > swimmer["steps_per_s"]:
            swimmer.update(steps_per_s=s["steps_per_s"], realtime_swimmers_per_core=s["realtime_swimmers_per_core"])
        bodies = best(bodies, shoal("--physics-only", "--fish", "1000", "--steps", "1000", "--threads", "1"), "realtime_fish")
    r_mesa = {t: full[t]["fish_steps_per_s"] / mesa["agent_steps_per_s"] for t in (1, 2)}
    r_mujoco = bodies["realtime_fish"] / swimmer["realtime_swimmers_per_core"]
    rows = [
        ("Mesa BoidFlockers, 1,000 agents", f"{mesa['agent_steps_per_s']:.0f} agent-steps/s"),
        ("Shoal full model, 1,000 fishes, 1 thread", f"{full[1]['fish_steps_per_s']:.0f} fish-steps/s"),
        ("Shoal full model, 1,000 fishes, 2 threads", f"{full[2]['fish_steps_per_s']:.0f} fish-steps/s"),
        ("  ratio to Mesa, 1 thread / 2 threads", f"{r_mesa[1]:.0f}× / {r_mesa[2]:.0f}×"),
        (
            f"MuJoCo {swimmer['links']}-link swimmer, dt {swimmer['dt']} s, {swimmer['speed_bl_s']:.2f} BL/s",
            f"{swimmer['realtime_swimmers_per_core']:.0f} real-time swimmers per core",
        ),
        ("Shoal bodies alone, 1 thread", f"{bodies['realtime_fish']:.0f} real-time fishes per core"),
        ("  ratio to MuJoCo", f"{r_mujoco:.0f}×"),
    ]
    width = max(len(r[0]) for r in rows)
    print(f"{time.strftime('%Y-%m-%d')}, {cpu_name()}, {os.cpu_count()} cores")
    for name, value in rows:
        print(f"{name:<{width}}  {value}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(
                {
                    "date": time.strftime("%Y-%m-%d"),
                    "cpu": cpu_name(),
                    "cores": os.cpu_count(),
                    "mesa": mesa,
                    "shoal_full_model": full,
                    "mujoco_swimmer": swimmer,
                    "shoal_bodies": bodies,
                    "ratio_to_mesa": r_mesa,
                    "ratio_to_mujoco": r_mujoco,
                },
                f,
                indent=2,
            )


if __name__ == "__main__":
    main()
