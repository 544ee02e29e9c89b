"""Loads scenes/school.toml, steps 10 simulated seconds, and measures the school from the
state arrays: polarization and nearest-neighbour distance over the second half, each step,
beside the figures of the run summary (``shoal.run``, the same as ``shoal run
--summary-json``) for the same seed and duration.

    python python/examples/school.py [scene] [--seed N] [--duration S]
"""

import argparse
from pathlib import Path

import numpy as np

import shoal

here = Path(__file__).resolve().parents[2]
p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("scene", nargs="?", default=str(here / "scenes" / "school.toml"))
p.add_argument("--seed", type=int, default=None)
p.add_argument("--duration", type=float, default=10.0)
a = p.parse_args()

world = shoal.World.from_scene(a.scene, seed=a.seed)
steps = round(a.duration / world.dt)
pol, nn = [], []
for k in range(steps):
    world.step()
    if k >= steps // 2:
        live = world.alive
        pol.append(shoal.polarization(world.nodes[live]))
        nn.append(shoal.nearest_neighbour_bl(world.nodes[live], world.body_length[live]))
print("nodes.shape ==", world.nodes.shape)
summary = shoal.run(a.scene, duration=a.duration, seed=world.seed)
print(f"polarization   arrays {np.mean(pol):.4f}   shoal run {summary['school']['polarization_mean']:.4f}")
print(f"nearest (BL)   arrays {np.mean(nn):.4f}   shoal run {summary['school']['nn_distance_bl_mean']:.4f}")
