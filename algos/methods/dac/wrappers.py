"""DAC's observations: the absorbing indicator appended to standardised states, and the training
environment whose episode e resets with a seed of its own."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

from algos.core.tasks import make_env


def absorbing_state(dim: int) -> np.ndarray:
    """The absorbing state of ``dim``-entry observations (indicator last): zeros, indicator 1."""
    state = np.zeros(dim, dtype=np.float32)
    state[-1] = 1.0
    return state


def with_indicator(obs: np.ndarray, mean: np.ndarray, std: np.ndarray) -> np.ndarray:
    """Raw states (..., obs_dim) -> standardised states with the indicator 0 appended, (..., obs_dim + 1)."""
    obs = ((obs - mean) / std).astype(np.float32)
    return np.concatenate([obs, np.zeros((*obs.shape[:-1], 1), np.float32)], -1)


class AbsorbingIndicator(gym.ObservationWrapper):
    """The learner's observations as ``with_indicator`` makes them."""

    def __init__(self, env: gym.Env, mean: np.ndarray, std: np.ndarray):
        super().__init__(env)
        self.mean, self.std = mean, std
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (env.observation_space.shape[0] + 1,), np.float32)

    def observation(self, obs: np.ndarray) -> np.ndarray:
        return with_indicator(obs, self.mean, self.std)


class SeededEpisodes(gym.Wrapper):
    """Training episode e resets with seed ``base_seed + e``, whatever seed the caller passes, so that a
    run resumed at an episode boundary (``first_episode``) meets the episodes an uninterrupted one meets."""

    def __init__(self, env: gym.Env, base_seed: int, first_episode: int):
        super().__init__(env)
        self.base_seed, self.next_episode = base_seed, first_episode

    def reset(self, *, seed=None, options=None):
        self.next_episode += 1
        return self.env.reset(seed=self.base_seed + self.next_episode - 1, options=options)


def make_venv(task: str, mean: np.ndarray, std: np.ndarray, base_seed: int, first_episode: int) -> DummyVecEnv:
    """One training environment: Monitor (the task's reward, for logging) inside the indicator."""
    return DummyVecEnv([lambda: AbsorbingIndicator(SeededEpisodes(Monitor(make_env(task)), base_seed,
                                                                  first_episode), mean, std)])
