"""Mesa's own BoidFlockers example model at a given population, for `make bench-peers`.

Runs `mesa.examples.basic.boid_flockers.model.BoidFlockers` (the model as Mesa ships it,
default parameters) for a number of steps after a warm-up and prints one JSON object with
its agent-steps per second (one core: Mesa steps its agents in Python, one after another).
"""

import argparse
import json
import time

import mesa
from mesa.examples.basic.boid_flockers.model import BoidFlockers


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agents", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--runs", type=int, default=3, help="the best of this many runs is reported")
    a = ap.parse_args()
    best = 0.0
    for run in range(a.runs):
        model = BoidFlockers(population_size=a.agents, seed=run)
        for _ in range(max(1, a.steps // 10)):
            model.step()
        start = time.perf_counter()
        for _ in range(a.steps):
            model.step()
        best = max(best, a.agents * a.steps / (time.perf_counter() - start))
    print(json.dumps({"peer": "mesa-boid-flockers", "mesa": mesa.__version__, "agents": a.agents,
                      "steps": a.steps, "agent_steps_per_s": best}))


if __name__ == "__main__":
    main()
