"""Behavioural cloning: regress the expert's actions from its states with the shared policy network.

Settings as GAIL's pipeline ran BC (Adam, batch 128, a 70/30 train/validation split of the dataset's
state-action pairs, early stopping on the validation loss). BC never touches the environment while
training: every log row has ``interactions = 0``; one row per ``eval_every_epochs`` epochs.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from algos.core.settings import RunSettings
from algos.core.tasks import get_task
from algos.data.datasets import Dataset
from algos.data.inputs import input_stats
from algos.harness.context import RandomStreams, RunContext
from algos.harness.networks import (DeterministicPolicy, ObsNormalizer, deterministic_policy_state,
                                    load_deterministic_policy)

load_policy = load_deterministic_policy  # (run_dir, settings) -> obs -> action of policy.pt
EXTRA_COLUMNS = ("epoch", "train_loss", "val_loss", "best_val_loss")


@dataclass(frozen=True)
class BcSettings:
    """The ``bc`` section: the policy network and its supervised training."""

    policy_hidden: tuple[int, ...]  # the policy's hidden widths (the Ours family's network)
    leaky_slope: float  # the leaky ReLUs' negative slope, in [0, 1)
    lr: float  # Adam's learning rate
    batch_size: int  # pairs per Adam step
    val_fraction: float  # the dataset's pairs held out for validation, in (0, 1)
    max_epochs: int  # epochs at most
    patience: int  # epochs without a better validation loss before stopping
    eval_every_epochs: int  # epochs between evaluations
    obs_norm: Literal["none", "expert"]  # none: raw observations; expert: standardised by the dataset's


Settings = BcSettings  # the bc section's settings, which the run dispatcher builds (algos/run.py)


def split(n: int, val_fraction: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Shuffled train and validation indices of ``n`` pairs; at least one pair in each."""
    order = rng.permutation(n)
    n_val = min(max(1, round(n * val_fraction)), n - 1)
    return order[n_val:], order[:n_val]


def train(settings: RunSettings[BcSettings], run_dir: Path, dataset: Dataset, performance: dict) -> None:
    bc, seed = settings.method, settings.seed
    spec, device = get_task(settings.task), torch.device(settings.common.device)
    states, actions = dataset.states_actions()
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    generator = torch.Generator(device=device).manual_seed(seed)
    streams = RandomStreams(rng, generator)
    normalizer = ObsNormalizer(*input_stats(bc.obs_norm, dataset, settings.common.episode_constant)).to(device)
    policy = DeterministicPolicy(spec.obs_dim, spec.act_dim, bc.policy_hidden, bc.leaky_slope,
                                 spec.action_low, spec.action_high).to(device)
    opt = torch.optim.Adam(policy.parameters(), lr=bc.lr)
    train_idx, val_idx = split(len(states), bc.val_fraction, rng)
    with torch.no_grad():
        s_all = normalizer(torch.as_tensor(states, device=device))
    a_all = torch.as_tensor(actions, device=device)
    s_tr, a_tr, s_val, a_val = s_all[train_idx], a_all[train_idx], s_all[val_idx], a_all[val_idx]
    acting = nn.Sequential(normalizer, policy)
    state = {"epoch": 0, "updates": 0, "best_val": float("inf"), "best": None, "since_best": 0,
             "train_loss": float("nan"), "logged_best": False}
    ctx = RunContext(settings, run_dir, performance, EXTRA_COLUMNS)
    ckpt = ctx.restore()
    if ckpt:
        policy.load_state_dict(ckpt["policy"])
        opt.load_state_dict(ckpt["opt"])
        streams.restore(ckpt["rng"])
        state = ckpt["state"]

    def val_loss() -> float:
        with torch.no_grad():
            return float(F.mse_loss(policy(s_val), a_val))

    def log_row(val: float) -> None:
        ctx.log_row({"interactions": 0, "episodes": 0, "updates": state["updates"]}, ctx.evaluate(acting, device),
                    epoch=state["epoch"], train_loss=state["train_loss"], val_loss=val,
                    best_val_loss=state["best_val"])
        ctx.checkpoint({"policy": policy.state_dict(), "opt": opt.state_dict(), "rng": streams.capture(),
                        "state": state})

    ctx.clock.start()
    if not ctx.log.rows:
        log_row(val_loss())
    while state["epoch"] < bc.max_epochs and state["since_best"] < bc.patience:
        order = torch.randperm(len(s_tr), generator=generator, device=device)
        losses = []
        for start in range(0, len(order), bc.batch_size):
            i = order[start:start + bc.batch_size]
            loss = F.mse_loss(policy(s_tr[i]), a_tr[i])
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            losses.append(loss.detach())
            state["updates"] += 1
        state["epoch"] += 1
        state["train_loss"] = float(torch.stack(losses).mean())
        val = val_loss()
        if val < state["best_val"]:  # early stopping keeps the best policy on the validation split
            state.update(best_val=val, since_best=0,
                         best={k: v.clone() for k, v in policy.state_dict().items()})
        else:
            state["since_best"] += 1
        if state["epoch"] % bc.eval_every_epochs == 0:
            log_row(val)
    if not state["logged_best"]:  # else resumed from the checkpoint of the kept policy's row
        policy.load_state_dict(state["best"])
        state["logged_best"] = True
        log_row(val_loss())  # the kept (best) policy
    ctx.save_policy(deterministic_policy_state(acting, bc.policy_hidden, bc.leaky_slope))
    ctx.finish()
