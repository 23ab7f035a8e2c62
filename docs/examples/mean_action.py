"""Mean action: a policy that plays the expert data's mean action in every state.

The worked example of docs/adding-a-method.md, copied to ``algos/methods/mean_action.py`` when registered. It
learns nothing from the states, so it is a floor any imitation method should clear. It never acts in
the environment while training, so its rows log ``interactions = 0`` (as BC's do), and Figure 1 draws
its final PRR as a level line.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torch import nn

from algos.data.datasets import Dataset
from algos.harness.context import RunContext

EXTRA_COLUMNS = ("action_norm",)  # log.csv's columns after the shared ones


class MeanAction(nn.Module):
    """obs (obs_dim,) -> the same action (act_dim,) for every state."""

    def __init__(self, action: np.ndarray):
        super().__init__()
        self.register_buffer("action", torch.as_tensor(action, dtype=torch.float32))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.action


def train(cfg: dict, run_dir: Path, dataset: Dataset, performance: dict) -> None:
    """Fit, evaluate once, and write ``log.csv`` and ``policy.pt`` into ``run_dir``."""
    ctx = RunContext(cfg, run_dir, performance, EXTRA_COLUMNS)
    ctx.clock.start()
    _, actions = dataset.states_actions()
    policy = MeanAction(cfg["mean_action"]["action_scale"] * actions.mean(axis=0))
    returns = ctx.evaluate(policy, torch.device(cfg["device"]))  # the clock stands still meanwhile
    ctx.log_row({"interactions": 0, "episodes": 0, "updates": 0}, returns, action_norm=float(policy.action.norm()))
    ctx.save_policy({"action": policy.action})
    ctx.finish()


def load_policy(run_dir: Path, cfg: dict):
    """obs (obs_dim,) -> action (act_dim,) of the saved policy, as NumPy."""
    action = torch.load(Path(run_dir) / "policy.pt")["action"].numpy()
    return lambda obs: action
