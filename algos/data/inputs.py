"""How the methods scale their inputs: the one rule every method that standardises observations calls.

``obs_norm`` (each method's section) picks raw inputs (``none``) or inputs standardised by the expert
data (``expert``, or ``expert_masked`` for the Ours family). The expert data has three kinds of
coordinate (``coordinate_kinds``), and the rule treats each on its own:

- **varying** within a trajectory: standardised by the data's mean and std;
- **constant** in the whole dataset (Ant's contact forces that the expert never makes, Humanoid's body
  masses): centred and not scaled (std 1), or dropped (std inf) by ``expert_masked``;
- **per-episode**: constant within every trajectory but different between them (Reacher's goal). With
  a few trajectories the data's std of such a coordinate is that of a few draws of the reset
  distribution; ``common.episode_constant`` says how it is scaled: ``data`` (the data's std),
  ``centre`` (centred, std 1) or ``reset`` (the std of that coordinate over ``RESET_SAMPLES`` resets of
  the environment, the spread the learner meets).
"""

from __future__ import annotations

from functools import cache

import numpy as np

from algos.core.tasks import make_env
from algos.data.datasets import Dataset

CONSTANT_STD = 1e-6  # a coordinate of the expert data with a smaller std counts as constant
KINDS = ("varying", "per_episode", "constant")
EPISODE_CONSTANT_RULES = ("data", "centre", "reset")
RESET_SAMPLES = 2000
RESET_SEED = 500_000  # the resets' seeds: RESET_SEED + i, apart from training and evaluation seeds


def constant_coordinates(states: np.ndarray) -> np.ndarray:
    """(obs_dim,) bool: the coordinates of ``states`` (n, obs_dim) that are constant, every value the
    same or std below ``CONSTANT_STD``. Equality, not the std alone: a float32 std of a constant column
    carries the rounding of its float32 mean (Humanoid's body masses, 74,989 equal values, have a
    float32 std of 4e-4 to 6e-3)."""
    return (states.max(0) == states.min(0)) | (states.std(0) < CONSTANT_STD)


def coordinate_kinds(dataset: Dataset) -> np.ndarray:
    """(obs_dim,) str: each coordinate's kind in ``dataset``'s states (``KINDS``)."""
    states = dataset.states_actions()[0]
    constant = constant_coordinates(states)
    within = np.all([constant_coordinates(t.obs[:-1]) for t in dataset.trajectories], axis=0)
    return np.where(constant, "constant", np.where(within, "per_episode", "varying"))


@cache
def reset_std(task: str) -> np.ndarray:
    """(obs_dim,) std of each coordinate of the first observation over ``RESET_SAMPLES`` resets of the
    task's environment (seeds ``RESET_SEED + i``)."""
    env = make_env(task)
    first = np.stack([env.reset(seed=RESET_SEED + i)[0] for i in range(RESET_SAMPLES)])
    env.close()
    return first.std(0)


def input_stats(mode: str, dataset: Dataset, episode_constant: str = "data") -> tuple[np.ndarray, np.ndarray]:
    """(mean, std), (obs_dim,) each, by which a method standardises raw observations s as (s - mean) / std.

    :param mode: the method's ``obs_norm``: ``none`` gives (0, 1); ``expert`` the data's mean and std
        with a constant coordinate centred (std 1; the mean of one that holds a single value is that
        value), since dividing the learner's value by a floored std would feed the networks values
        near 1e6; ``expert_masked`` drops a constant coordinate instead (std inf: it reaches the
        networks as 0 whatever the learner's value).
    :param episode_constant: ``common.episode_constant``, the scale of a per-episode coordinate.
    """
    if episode_constant not in EPISODE_CONSTANT_RULES:
        raise ValueError(f"common.episode_constant {episode_constant!r}: expected one of "
                         f"{', '.join(EPISODE_CONSTANT_RULES)}")
    states = dataset.states_actions()[0]
    mean, std = standardisation(mode, states)
    if mode == "none" or episode_constant == "data":
        return mean, std
    per_episode = coordinate_kinds(dataset) == "per_episode"
    scale = np.ones_like(std) if episode_constant == "centre" else reset_std(dataset.task)
    return mean, np.where(per_episode, scale, std)


def standardisation(mode: str, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``input_stats`` with every coordinate scaled by the data (``episode_constant: data``), from the
    expert states (n, obs_dim) alone."""
    dim = states.shape[1]
    if mode == "none":
        return np.zeros(dim), np.ones(dim)
    constant = constant_coordinates(states)
    single_value = states.max(0) == states.min(0)
    mean = np.where(single_value, states[0], states.mean(0))
    return mean, np.where(constant, np.inf if mode == "expert_masked" else 1.0, states.std(0))
