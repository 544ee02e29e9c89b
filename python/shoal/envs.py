"""Gymnasium environments for learning to swim, as Grzeszczuk & Terzopoulos (SIGGRAPH 1995)
learned the muscle-actuated locomotion of these bodies.

One fish (the built-in ``prey`` species, 0.2 m long, unless told otherwise) in open water. It
moves only by its muscles and fins against the water: the world runs the bodies alone
(``World.set_physics_only``), with no mind, no walls and no other fish to meet.

- **Action** ``Box(-1, 1, (14,))``: the twelve muscle contractions (``a`` → contraction
  ``(a + 1) / 2`` in [0, 1], muscle order ``shoal.MUSCLES``) and the two pectoral fin angles
  (``a`` → γ = π/2 + a·π/4, in [π/4, 3π/4]; π/2 is neutral). Held for ``frame_skip`` steps
  of 1/60 s.
- **Observation** ``Box(-inf, inf, (145,), float32)``, all in the fish's body frame (forward,
  left, up) and in body lengths: the 23 node positions relative to the centre of mass (69),
  the 23 node velocities relative to the centre of mass's (69), the centre of mass's
  velocity (3), the unit direction to the target (3) and the distance to it (1).
- **Reward** per step: progress toward the target in body lengths, less
  ``energy_cost · Σ contraction² · (seconds of the step)``.
- ``Swim-v0``: the target is far ahead along the starting heading (``1000`` BL): swim
  forward. ``SwimToTarget-v0``: a target 4–8 BL away in a random direction (up to 30° above
  or below the horizontal); reaching within 0.5 BL ends the episode with a bonus of 1.
- An episode also ends (terminated, reward −1) if the body's state stops being finite.

The vector forms (``gymnasium.make_vec("shoal/Swim-v0", num_envs=N)``) step N fishes of one
world in one call; the fishes cannot touch (the bodies alone are simulated), so each is its
own environment. Seeded resets repeat exactly.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

from shoal._shoal import MUSCLES, NODES, World

__all__ = ["SwimEnv", "SwimToTargetEnv", "SwimVectorEnv", "SwimToTargetVectorEnv", "OBS_SIZE", "ACT_SIZE"]

OBS_SIZE = NODES * 3 * 2 + 3 + 3 + 1
ACT_SIZE = MUSCLES + 2

_FAR = 1000.0  # Swim-v0's target distance, body lengths: straight ahead, never reached


def _scene(species: str, count: int) -> str:
    # A tank of the largest size a scene allows: only its time step and species matter here,
    # as the bodies alone are simulated (no walls).
    return (
        'name = "swim"\n'
        "dt = 0.016666666666666666\n"
        "seed = 0\n"
        "[world]\nsize = [40.0, 40.0, 40.0]\n"
        f'[[population]]\nspecies = "{species}"\ncount = 0\n'
    )


class _Fishes:
    """N fishes of one world, each an environment: the shared machinery of the single and
    the vector forms."""

    def __init__(
        self,
        n: int,
        *,
        task: str,
        frame_skip: int,
        energy_cost: float,
        species: str,
        threads: int,
    ) -> None:
        if frame_skip < 1:
            raise ValueError(f"frame_skip must be at least 1, got {frame_skip}")
        if not (math.isfinite(energy_cost) and energy_cost >= 0):
            raise ValueError(f"energy_cost must be finite and ≥ 0, got {energy_cost}")
        self.n = n
        self.task = task
        self.frame_skip = frame_skip
        self.energy_cost = energy_cost
        self.world = World.from_scene(_scene(species, n), threads=threads)
        self.world.set_physics_only(True)
        self.world.autonomous = False
        self.species = species
        self.ids = [self.world.add_fish(species, [0.0, 0.0, 0.0]) for _ in range(n)]
        self.bl = float(self.world.body_length[self.ids[0]])
        self.target = np.zeros((n, 3))
        self.dist = np.zeros(n)
        self.dt = self.world.dt * frame_skip

    def reset_one(self, i: int, rng: np.random.Generator) -> None:
        """Puts fish ``i`` back at rest at its environment's origin with a new target."""
        self.world.remove_fish(self.ids[i])
        yaw = rng.uniform(-math.pi, math.pi) if self.task == "target" else 0.0
        heading = [math.cos(yaw), math.sin(yaw), 0.0]
        self.ids[i] = self.world.add_fish(self.species, [0.0, 0.0, 0.0], heading)
        com = self.world.bodies([self.ids[i]])[2][0]
        if self.task == "forward":
            self.target[i] = com + np.asarray(heading) * _FAR * self.bl
        else:
            az = rng.uniform(-math.pi, math.pi)
            el = rng.uniform(-math.pi / 6, math.pi / 6)
            r = rng.uniform(4.0, 8.0) * self.bl
            self.target[i] = com + r * np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        self.dist[i] = np.linalg.norm(self.target[i] - com) / self.bl

    def act(self, actions: np.ndarray, which: np.ndarray) -> np.ndarray:
        """Applies ``actions`` (k, 14) to the fishes ``which``; returns the contractions."""
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (len(which), ACT_SIZE):
            raise ValueError(f"actions must have shape ({len(which)}, {ACT_SIZE}), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError("actions must be finite (got NaN or infinity)")
        a = np.clip(a, -1.0, 1.0)
        c = (a[:, :MUSCLES] + 1.0) * 0.5
        fins = math.pi / 2 + a[:, MUSCLES:] * (math.pi / 4)
        self.world.set_controls([self.ids[i] for i in which], c, fins)
        return c

    def observe(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Observations (n, 145), new distances to the targets (BL), and finiteness (n,)."""
        obs, dist, ok = self.world.swim_observations(self.ids, self.target)
        return obs, np.where(ok, dist, self.dist), ok

    def rewards(self, dist: np.ndarray, ok: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rewards, terminations and successes for moving from ``self.dist`` to ``dist``."""
        progress = self.dist - dist
        energy = self.energy_cost * np.sum(c * c, axis=1) * self.dt
        reward = progress - energy
        reached = (dist < 0.5) & ok if self.task == "target" else np.zeros(self.n, dtype=bool)
        reward = np.where(reached, reward + 1.0, reward)
        reward = np.where(ok, reward, -1.0)
        self.dist = dist
        return reward, reached | ~ok, reached


def _spaces() -> tuple[spaces.Box, spaces.Box]:
    obs = spaces.Box(-np.inf, np.inf, shape=(OBS_SIZE,), dtype=np.float32)
    act = spaces.Box(-1.0, 1.0, shape=(ACT_SIZE,), dtype=np.float32)
    return obs, act


class _OneWorld:
    """What both forms expose of the world they run."""

    _fish: _Fishes

    @property
    def world(self) -> World:
        """The world the fishes swim in (read its state; do not step it)."""
        return self._fish.world

    @property
    def dt(self) -> float:
        """Simulated seconds of one environment step (``frame_skip`` steps of the world)."""
        return self._fish.dt


class SwimEnv(_OneWorld, gym.Env):
    """``shoal/Swim-v0``: one fish learns to swim forward (see the module docs)."""

    metadata = {"render_modes": []}
    _task = "forward"

    def __init__(self, frame_skip: int = 4, energy_cost: float = 0.01, species: str = "prey") -> None:
        self._fish = _Fishes(
            1, task=self._task, frame_skip=frame_skip, energy_cost=energy_cost, species=species, threads=1
        )
        self.observation_space, self.action_space = _spaces()

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        f = self._fish
        f.reset_one(0, self.np_random)
        obs, f.dist[:], _ = f.observe()
        return obs[0], {"distance_bl": float(f.dist[0])}

    def step(self, action):
        f = self._fish
        c = f.act(np.asarray(action)[None, :], np.array([0]))
        f.world.step(f.frame_skip)
        obs, dist, ok = f.observe()
        reward, terminated, reached = f.rewards(dist, ok, c)
        info = {"distance_bl": float(dist[0]), "reached": bool(reached[0]), "finite": bool(ok[0])}
        return obs[0], float(reward[0]), bool(terminated[0]), False, info


class SwimToTargetEnv(SwimEnv):
    """``shoal/SwimToTarget-v0``: one fish learns to reach a target 4–8 BL away."""

    _task = "target"


class SwimVectorEnv(_OneWorld, VectorEnv):
    """``N`` swimming fishes of one world stepped in one call (Gymnasium's vector API, with
    next-step autoreset). ``max_episode_steps`` truncates each fish's episode."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}
    _task = "forward"

    def __init__(
        self,
        num_envs: int = 8,
        frame_skip: int = 4,
        energy_cost: float = 0.01,
        species: str = "prey",
        max_episode_steps: int = 300,
        threads: int = 1,
    ) -> None:
        if num_envs < 1:
            raise ValueError(f"num_envs must be at least 1, got {num_envs}")
        self.num_envs = num_envs
        self._fish = _Fishes(
            num_envs,
            task=self._task,
            frame_skip=frame_skip,
            energy_cost=energy_cost,
            species=species,
            threads=threads,
        )
        self.single_observation_space, self.single_action_space = _spaces()
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        self.max_episode_steps = max_episode_steps
        self._elapsed = np.zeros(num_envs, dtype=np.int64)
        self._done = np.zeros(num_envs, dtype=bool)
        self._rngs: list[np.random.Generator] = []

    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None):
        if seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, int):
            seeds = [seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"reset needs {self.num_envs} seeds, got {len(seeds)}")
        if seed is not None or not self._rngs:
            self._rngs = [np.random.default_rng(s) for s in seeds]
        f = self._fish
        for i in range(self.num_envs):
            f.reset_one(i, self._rngs[i])
        obs, f.dist[:], _ = f.observe()
        self._elapsed[:] = 0
        self._done[:] = False
        return obs, {"distance_bl": f.dist.copy()}

    def step(self, actions):
        f = self._fish
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.num_envs, ACT_SIZE):
            raise ValueError(f"actions must have shape ({self.num_envs}, {ACT_SIZE}), got {a.shape}")
        restart = np.flatnonzero(self._done)
        c = f.act(a, np.arange(self.num_envs))
        f.world.step(f.frame_skip)
        # Next-step autoreset: an environment whose episode ended at the last step ignores
        # this action and reports its reset (reward 0, not done).
        for i in restart:
            f.reset_one(i, self._rngs[i])
            self._elapsed[i] = 0
        obs, dist, ok = f.observe()
        f.dist[restart] = dist[restart]
        reward, terminated, reached = f.rewards(dist, ok, c)
        self._elapsed += 1
        self._elapsed[restart] = 0
        truncated = (self._elapsed >= self.max_episode_steps) & ~terminated
        reward[restart] = 0.0
        terminated[restart] = False
        truncated[restart] = False
        self._done = terminated | truncated
        info = {"distance_bl": dist.copy(), "reached": reached, "finite": ok}
        return obs, reward, terminated, truncated, info


class SwimToTargetVectorEnv(SwimVectorEnv):
    """The vector form of ``shoal/SwimToTarget-v0``."""

    _task = "target"
