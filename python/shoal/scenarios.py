"""Randomized scenarios for judging behaviors on scenes nobody tuned.

Each scenario is a whole scene drawn from wide ranges by a seeded generator: the body length
(0.05–1.5 m, log-uniform), the tank (in body lengths, each side drawn), a uniform current
(0–0.3 BL/s in a random horizontal direction), 0–5 rocks on the seabed (placed where they
fit clear of the start region), the population, and the world's seed. The same master seed gives the same scenarios. Lengths are drawn in body
lengths so that a 5 cm fish and a 1.5 m one meet the same kinds of scene; everything else
(the species' minds, the controllers) is the built-in or the shipped scene's own.

Behaviors and what a scenario must show (issue "truth", item 5):

- ``school``: 8–64 prey; polarization ≥ 0.8 and nearest neighbour 0.7–1.5 BL over the
  second half of 60 s;
- ``predation``: one predator (2.5× the prey's length) and 6–16 prey; ≥ 3 prey eaten in
  180 s;
- ``courtship``: a male and a female pacifist (the species of ``scenes/courtship.toml``);
  a mating within 8 minutes;
- ``hook``: 8 fishes (the species of ``scenes/go-fish.toml``) and a baited hook that descends
  and waits; a bite within 4 minutes;

and in every one 0 non-finite resets and 0 rock penetrations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
import tomli_w

BEHAVIORS = ("school", "predation", "courtship", "hook")
DT = 1.0 / 60.0


@dataclass
class Scenario:
    """One drawn scene: its behavior, what was drawn, the TOML, how long to run it and the
    criterion its run summary must meet."""

    behavior: str
    index: int
    params: dict[str, Any]
    toml: str
    duration: float
    criterion: str
    check: Callable[[dict], bool] = field(repr=False)

    @property
    def name(self) -> str:
        return f"{self.behavior}-{self.index:03d}"


def _healthy(s: dict) -> bool:
    h = s["health"]
    return h["nonfinite_resets"] == 0 and h["obstacle_penetrations"] == 0


def _box(center, half) -> dict:
    return {"min": [c - h for c, h in zip(center, half)], "max": [c + h for c, h in zip(center, half)]}


def _rocks(rng: np.random.Generator, size, L: float, keep_clear: list[tuple[list[float], float]], n: int) -> list[dict]:
    """`n` spheres on the seabed, radius 1–4 BL, clear of the start regions."""
    rocks = []
    tries = 0
    while len(rocks) < n and tries < 200:
        tries += 1
        r = rng.uniform(1.0, 4.0) * L
        c = [rng.uniform(r, size[0] - r), rng.uniform(r, size[1] - r), 0.0]
        if all(math.dist(c[:2], k[:2]) > r + rad + 2 * L for k, rad in keep_clear):
            rocks.append({"shape": "sphere", "center": c, "radius": r})
            keep_clear.append((c, r))
    return rocks


def _world(rng: np.random.Generator, L: float, sides_bl) -> tuple[dict, list[float], float]:
    size = [rng.uniform(*s) * L for s in sides_bl]
    u = rng.uniform(0.0, 0.3) * L
    theta = rng.uniform(-math.pi, math.pi)
    world = {
        "size": size,
        "visibility": max(min(size), 1.0),
        "current": {"uniform": [u * math.cos(theta), u * math.sin(theta), 0.0]},
    }
    return world, size, u / L


def _scene(name: str, seed: int, world: dict, **tables) -> str:
    doc: dict[str, Any] = {"name": name, "dt": DT, "seed": seed, "world": world}
    doc.update({k: v for k, v in tables.items() if v})
    return tomli_w.dumps(doc)


def _draw(behavior: str, i: int, rng: np.random.Generator) -> Scenario:
    L = float(math.exp(rng.uniform(math.log(0.05), math.log(1.5))))
    seed = int(rng.integers(0, 2**31))
    n_rocks = int(rng.integers(0, 6))
    name = f"{behavior}-{i:03d}"
    if behavior == "school":
        n = int(rng.integers(8, 65))
        world, size, cur = _world(rng, L, [(40, 80), (30, 60), (15, 30)])
        centre = [size[0] / 2, size[1] / 2, size[2] / 2]
        half = [0.9 * L * n ** (1 / 3)] * 2 + [0.5 * L * n ** (1 / 3)]
        rocks = _rocks(rng, size, L, [(centre, max(half))], n_rocks)
        species = [{"name": "prey", "inherits": "prey", "body_length": L}]
        pop = [{"species": "prey", "count": n, "region": _box(centre, half)}]
        toml = _scene(name, seed, world, species=species, population=pop, rock=rocks)
        params = {"body_length": L, "fish": n, "current_bl_s": cur, "rocks": len(rocks), "seed": seed}

        def ok(s: dict) -> bool:
            sc = s["school"]
            return _healthy(s) and sc["polarization_mean"] >= 0.8 and 0.7 <= sc["nn_distance_bl_mean"] <= 1.5

        return Scenario(behavior, i, params, toml, 60.0, "polarization ≥ 0.8, nearest 0.7–1.5 BL", ok)
    if behavior == "predation":
        n = int(rng.integers(6, 17))
        world, size, cur = _world(rng, L, [(30, 60), (25, 45), (15, 25)])
        prey_c = [0.7 * size[0], 0.6 * size[1], 0.5 * size[2]]
        pred_c = [0.15 * size[0], 0.15 * size[1], 0.5 * size[2]]
        rocks = _rocks(rng, size, L, [(prey_c, 6 * L), (pred_c, 3 * L)], n_rocks)
        species = [
            {"name": "prey", "inherits": "prey", "body_length": L},
            {"name": "predator", "inherits": "predator", "body_length": 2.5 * L},
        ]
        pop = [
            {"species": "predator", "count": 1, "region": _box(pred_c, [2 * L] * 3)},
            {"species": "prey", "count": n, "region": _box(prey_c, [5 * L, 5 * L, 4 * L])},
        ]
        toml = _scene(name, seed, world, species=species, population=pop, rock=rocks)
        params = {"body_length": L, "fish": n + 1, "current_bl_s": cur, "rocks": len(rocks), "seed": seed}
        return Scenario(
            behavior, i, params, toml, 180.0, "≥ 3 prey eaten in 180 s", lambda s: _healthy(s) and s["events"]["prey_eaten"] >= 3
        )
    if behavior == "courtship":
        world, size, cur = _world(rng, L, [(15, 30), (12, 25), (10, 20)])
        c = [size[0] / 2, size[1] / 2, 0.4 * size[2]]
        rocks = _rocks(rng, size, L, [(c, 6 * L)], n_rocks)
        species = [
            {
                "name": "wrasse",
                "inherits": "default",
                "body_length": L,
                "sensitivity_box": [0.7, 0.3, 0.25],
                "mind": {"p1": 0.006, "r": 0.25, "p0": 0.0001},
            }
        ]
        pop = [
            {"species": "wrasse", "count": 1, "sex_ratio": 1.0, "region": _box([c[0] - 3 * L, c[1], c[2]], [1.5 * L] * 3)},
            {"species": "wrasse", "count": 1, "sex_ratio": 0.0, "region": _box([c[0] + 3 * L, c[1], c[2]], [1.5 * L] * 3)},
        ]
        food = {"count": 6, "sink_speed": 0.0, "region": _box(c, [3 * L, 3 * L, 1.5 * L])}
        toml = _scene(name, seed, world, food=food, species=species, population=pop, rock=rocks)
        params = {"body_length": L, "fish": 2, "current_bl_s": cur, "rocks": len(rocks), "seed": seed}
        return Scenario(
            behavior, i, params, toml, 480.0, "a mating within 8 min", lambda s: _healthy(s) and s["events"]["matings"] >= 1
        )
    if behavior == "hook":
        world, size, cur = _world(rng, L, [(18, 30), (14, 22), (10, 16)])
        c = [size[0] / 2, size[1] / 2, 0.4 * size[2]]
        rocks = _rocks(rng, size, L, [(c, 8 * L)], n_rocks)
        species = [{"name": "snapper", "inherits": "default", "body_length": L, "mind": {"p0": 0.002}}]
        pop = [{"species": "snapper", "count": 8, "region": _box(c, [6 * L, 4 * L, 2.5 * L])}]
        hook = {
            "x": c[0],
            "y": c[1],
            "bait": True,
            "script": [
                {"action": "descend", "depth": 0.6 * size[2], "speed": 0.85 * L},
                {"action": "wait", "seconds": 300.0},
                {"action": "rise", "speed": 1.15 * L},
            ],
        }
        toml = _scene(name, seed, world, species=species, population=pop, hook=hook, rock=rocks)
        params = {"body_length": L, "fish": 8, "current_bl_s": cur, "rocks": len(rocks), "seed": seed}
        return Scenario(
            behavior, i, params, toml, 240.0, "a bite within 4 min", lambda s: _healthy(s) and s["events"]["hooked"] >= 1
        )
    raise ValueError(f"behavior must be one of {BEHAVIORS}, got {behavior!r}")


def generate(behavior: str, count: int, master_seed: int = 1994) -> list[Scenario]:
    """`count` scenarios of `behavior` (one of :data:`BEHAVIORS`), the same for the same
    master seed; the first k of a longer list are the k of a shorter one."""
    if behavior not in BEHAVIORS:
        raise ValueError(f"behavior must be one of {BEHAVIORS}, got {behavior!r}")
    if count < 0:
        raise ValueError(f"count must be ≥ 0, got {count}")
    root = np.random.SeedSequence([master_seed, BEHAVIORS.index(behavior)])
    return [_draw(behavior, i, np.random.default_rng(s)) for i, s in enumerate(root.spawn(count))]
