"""An Ours-family run's budget: M episodes (``dpig.episodes``) or ``dpig.max_interactions``, whichever
comes first, the last row's ``ended_by`` saying which, and ``dpig.algo_overrides`` setting one method's
budget on one task."""

import pandas as pd
import pytest

from algos.core.errors import ConfigError
from tests.dpig_helpers import run_smoke


def test_a_run_ends_at_m_episodes_or_at_its_cap_and_its_log_says_which(experts_root, tmp_path):
    """Reacher's episodes are 50 steps: M = 3 episodes ends a run at 150 interactions, before a cap of
    300; a cap of 120 ends one before its 3 episodes. Only the last row names the end."""
    by_episodes = pd.read_csv(run_smoke(experts_root, tmp_path, "m", extra=["dpig.episodes=3"]) / "log.csv")
    assert by_episodes[["interactions", "episodes"]].iloc[-1].tolist() == [150, 3]
    assert by_episodes["ended_by"].fillna("").tolist() == ["", "", "episodes"]
    by_cap = pd.read_csv(run_smoke(experts_root, tmp_path, "cap", extra=["dpig.episodes=3", "dpig.max_interactions=120"])
                         / "log.csv")
    assert by_cap[["interactions", "episodes"]].iloc[-1].tolist() == [120, 2]
    assert by_cap["ended_by"].fillna("").tolist() == ["", "", "max_interactions"]


def test_algo_overrides_set_one_methods_budget_on_one_task(monkeypatch):
    """``dpig.algo_overrides`` apply after the task's overrides, to their method and task only."""
    import algos.core.config as config

    preset = config.load_preset("six_tasks")
    preset["dpig"]["algo_overrides"] = {"ours": {"hopper": {"max_interactions": 1234}, "reacher": {"episodes": 7}}}
    config.validate_preset(preset, "six_tasks with algo_overrides")
    monkeypatch.setattr(config, "load_preset", lambda name: preset)
    dpig = lambda algo, task: config.run_config("six_tasks", algo, task, 4, 0)["dpig"]  # noqa: E731
    assert dpig("ours", "hopper")["max_interactions"] == 1234 and dpig("ours", "hopper")["episodes"] == 2000
    assert dpig("ours", "reacher")["episodes"] == 7 and dpig("ours", "reacher")["max_interactions"] == 20_000
    assert dpig("ours_int", "hopper")["max_interactions"] == 300_000
    assert "algo_overrides" not in dpig("ours", "hopper")
    preset["dpig"]["algo_overrides"] = {"bc": {"hopper": {}}}
    with pytest.raises(ConfigError, match="algo_overrides"):
        config.validate_preset(preset, "six_tasks")

