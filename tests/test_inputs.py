"""The one input rule (``algos.data.inputs``): the kinds of coordinate, and how each rule of
``common.episode_constant`` scales the per-episode ones while leaving the others as they were."""

from __future__ import annotations

import numpy as np
import pytest

from algos.core.config import run_config
from algos.core.errors import ConfigError
from algos.data.datasets import Dataset, Trajectory
from algos.data.inputs import RESET_SAMPLES, coordinate_kinds, input_stats, reset_std, standardisation


def _dataset(task: str = "reacher", n: int = 4, obs_dim: int = 10, length: int = 20) -> Dataset:
    """``n`` trajectories whose coordinate 4 is one value per trajectory (a goal), 9 is always 0, and
    the others vary."""
    rng = np.random.default_rng(0)
    trajectories = []
    for i in range(n):
        obs = rng.normal(size=(length + 1, obs_dim)).astype(np.float32)
        obs[:, 4], obs[:, 9] = 0.05 * i, 0.0
        trajectories.append(Trajectory(obs, np.zeros((length, 2), np.float32), np.zeros(length, np.float32),
                                       False, True))
    return Dataset(task, tuple(trajectories), {})


def test_the_coordinates_of_a_dataset_are_sorted_into_their_kinds():
    kinds = coordinate_kinds(_dataset())
    assert kinds[4] == "per_episode" and kinds[9] == "constant"
    assert (kinds[[0, 1, 2, 3, 5, 6, 7, 8]] == "varying").all()


def test_each_rule_scales_only_the_per_episode_coordinates():
    dataset = _dataset()
    states = dataset.states_actions()[0]
    mean, std = input_stats("expert", dataset, "data")
    assert np.array_equal(mean, standardisation("expert", states)[0]) and std[4] == states.std(0)[4]
    assert std[9] == 1.0  # constant: centred, not scaled, under every rule
    for rule, scale in (("centre", 1.0), ("reset", reset_std("reacher")[4])):
        mean_r, std_r = input_stats("expert", dataset, rule)
        assert np.array_equal(mean_r, mean) and std_r[4] == scale
        assert np.array_equal(np.delete(std_r, 4), np.delete(std, 4))
    assert np.array_equal(input_stats("none", dataset, "centre")[1], np.ones(10))  # raw inputs stay raw
    with pytest.raises(ValueError, match="episode_constant 'goal'"):
        input_stats("expert", dataset, "goal")


def test_the_reset_spread_is_the_environments_own():
    """Reacher's goal is drawn uniformly in a disc of radius 0.2: each coordinate's std is 0.1. Its
    fingertip-to-goal vector, 8 and 9, spreads as well; the joint velocities barely at reset."""
    spread = reset_std("reacher")
    assert RESET_SAMPLES >= 1000 and np.allclose(spread[4:6], 0.1, atol=0.005)
    assert (spread[6:8] < 0.01).all()


def test_the_rule_is_a_validated_recorded_setting():
    assert run_config("six_tasks", "ours", "reacher", 4, 0)["episode_constant"] == "centre"
    assert run_config("laptop", "bc", "reacher", 4, 0)["episode_constant"] == "data"
    cfg = run_config("six_tasks", "gail", "reacher", 4, 0, ["common.episode_constant=reset"])
    assert cfg["episode_constant"] == "reset"
    with pytest.raises(ConfigError, match="common.episode_constant"):
        run_config("six_tasks", "ours", "reacher", 4, 0, ["common.episode_constant=goal"])
