"""Mean action: a policy that plays the expert data's mean action in every state.

The worked example of docs/adding-a-method.md, copied to ``algos/methods/mean_action.py`` when registered. It
learns nothing from the states, so it is a floor any imitation method should clear. It never acts in
the environment while training, so its rows log ``interactions = 0`` (as BC's do), and Figure 1 draws
its final PRR as a level line.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from algos.core.settings import RunSettings
from algos.data.datasets import Dataset
from algos.harness.context import RunContext

EXTRA_COLUMNS = ("action_norm",)  # log.csv's columns after the shared ones


@dataclass(frozen=True)
class Settings:
    """The ``mean_action`` section of a preset (its schema in config/schema.yaml)."""

    action_scale: float  # multiplies the expert data's mean action (1: the mean)


class MeanAction(nn.Module):
    """obs (obs_dim,) -> the same action (act_dim,) for every state."""

    def __init__(self, action: np.ndarray):
        super().__init__()
        self.register_buffer("action", torch.as_tensor(action, dtype=torch.float32))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.action


def train(settings: RunSettings[Settings], run_dir: Path, dataset: Dataset, performance: dict) -> None:
    """Fit, evaluate once, and write ``log.csv`` and ``policy.pt`` into ``run_dir``."""
    ctx = RunContext(settings, run_dir, performance, EXTRA_COLUMNS)
    ctx.clock.start()
    _, actions = dataset.states_actions()
    policy = MeanAction(settings.method.action_scale * actions.mean(axis=0))
    returns = ctx.evaluate(policy, torch.device(settings.common.device))  # the clock stands still meanwhile
    ctx.log_row({"interactions": 0, "episodes": 0, "updates": 0}, returns, action_norm=float(policy.action.norm()))
    ctx.save_policy({"action": policy.action})
    ctx.finish()


def load_policy(run_dir: Path, settings: RunSettings[Settings]):
    """obs (obs_dim,) -> action (act_dim,) of the saved policy, as NumPy."""
    action = torch.load(Path(run_dir) / "policy.pt")["action"].numpy()
    return lambda obs: action
