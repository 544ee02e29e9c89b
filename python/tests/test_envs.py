"""The swimming environments: Gymnasium's checks, seeding, the vector form against the
single one, autoreset, and the physics they expose."""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import shoal  # noqa: F401  (registers the environments)
from shoal.envs import ACT_SIZE, OBS_SIZE, SwimVectorEnv


@pytest.mark.parametrize("name", ["shoal/Swim-v0", "shoal/SwimToTarget-v0"])
def test_check_env_passes(name):
    env = gym.make(name)
    with warnings.catch_warnings():
        # Unbounded observations (positions, velocities) are the truth, not a mistake.
        warnings.filterwarnings("ignore", message=".*infinity.*")
        check_env(env.unwrapped, skip_render_check=True)
    assert env.observation_space.shape == (OBS_SIZE,)
    assert env.action_space.shape == (ACT_SIZE,)


def rollout(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rewards = []
    for a in actions:
        obs, r, term, trunc, _ = env.step(a)
        out.append(obs)
        rewards.append(r)
    return np.array(out), np.array(rewards)


@pytest.mark.parametrize("name", ["shoal/Swim-v0", "shoal/SwimToTarget-v0"])
def test_seeded_runs_repeat_exactly(name):
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (40, ACT_SIZE))
    a = rollout(gym.make(name), 7, actions)
    b = rollout(gym.make(name), 7, actions)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    if name.endswith("Target-v0"):
        c = rollout(gym.make(name), 8, actions)
        assert not np.array_equal(a[0][0], c[0][0]), "another seed places another target"


@pytest.mark.parametrize("name", ["shoal/Swim-v0", "shoal/SwimToTarget-v0"])
def test_vector_form_steps_the_same_fishes(name):
    # Fish i of the vector form, seeded s + i, swims exactly as a single environment seeded
    # s + i given the same actions: the fishes of one world do not touch.
    n, steps = 3, 25
    rng = np.random.default_rng(1)
    actions = rng.uniform(-1, 1, (steps, n, ACT_SIZE))
    vec = gym.make_vec(name, num_envs=n)
    obs, _ = vec.reset(seed=10)
    vobs, vrew = [obs], []
    for a in actions:
        obs, r, *_ = vec.step(a)
        vobs.append(obs)
        vrew.append(r)
    vobs, vrew = np.array(vobs), np.array(vrew)
    for i in range(n):
        sobs, srew = rollout(gym.make(name), 10 + i, actions[:, i])
        assert np.allclose(vobs[:, i], sobs, rtol=0, atol=1e-6)
        assert np.allclose(vrew[:, i], srew, rtol=0, atol=1e-9)


def test_vector_autoreset_is_next_step():
    vec = SwimVectorEnv(num_envs=2, max_episode_steps=3)
    obs0, info0 = vec.reset(seed=0)
    a = np.full((2, ACT_SIZE), 0.5)
    for _ in range(2):
        _, _, term, trunc, _ = vec.step(a)
        assert not trunc.any()
    _, _, term, trunc, _ = vec.step(a)
    assert trunc.all() and not term.any()
    obs, r, term, trunc, info = vec.step(a)
    assert np.array_equal(obs, obs0) and np.all(r == 0) and not (term | trunc).any()
    assert np.allclose(info["distance_bl"], info0["distance_bl"])


def test_bad_actions_raise():
    env = gym.make("shoal/Swim-v0").unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.full(ACT_SIZE, math.nan))
    vec = SwimVectorEnv(num_envs=2)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros((3, ACT_SIZE)))


def test_a_travelling_wave_swims_and_stillness_does_not():
    # Reward is progress in body lengths: a fish held still earns nothing, a left–right
    # alternation of the muscles (a gait) swims ahead.
    env = gym.make("shoal/Swim-v0").unwrapped
    env.reset(seed=0)
    still = sum(env.step(np.array([-1.0] * 12 + [0.0, 0.0]))[1] for _ in range(75))
    assert abs(still) < 0.01
    sides = np.array([1.0 if s == "left" else -1.0 for _, s in shoal.MUSCLE_TABLE])
    gap = np.array([g for g, _ in shoal.MUSCLE_TABLE])
    _, info = env.reset(seed=0)
    start, total = info["distance_bl"], 0.0
    for k in range(150):
        # The swim-MC's own pattern: amplitude 0.4 at 1.7 Hz, opposite sides in antiphase,
        # each gap a quarter period behind the one before (measured: 6.7 BL in 10 s).
        t = k * env._fish.dt
        c = 0.4 * 0.5 * (1 + sides * np.sin(2 * math.pi * 1.7 * t - (gap - 1) * math.pi / 2))
        _, r, _, _, info = env.step(np.concatenate([2 * c - 1, [0.0, 0.0]]))
        total += r
    covered = start - info["distance_bl"]
    assert covered > 3.0, f"a 1.7 Hz wave covered {covered:.2f} BL in 10 s"
    assert 0 < covered - total < 0.2, "the energy cost is a small part of the reward"
