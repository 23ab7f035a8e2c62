"""DAC's discriminator D(s, a) = sigmoid(logit(s, a)): its network, its loss with the gradient penalty,
its expert inputs (absorbing pairs included) and its trainer."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from algos.data.datasets import Dataset
from algos.harness.networks import expert_pairs, tanh_mlp
from algos.methods.dac.buffer import DiscriminatorReplayBuffer
from algos.methods.dac.wrappers import absorbing_state, with_indicator

# the training statistics a log row averages since the previous row (``critic_loss`` is TD3's)
STAT_NAMES = ("disc_loss", "grad_penalty", "disc_expert_acc", "disc_gen_acc", "gen_reward_mean", "critic_loss")


def expert_data(dataset: Dataset, subsample: int, mean: np.ndarray, std: np.ndarray, low: np.ndarray,
                high: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
    """The discriminator's expert inputs concat(s, a) (n, obs_dim + 1 + act_dim) and their loss weights (n,).

    Every ``subsample``-th pair of each trajectory (indicator 0, action scaled to [-1, 1] as SB3 stores
    the learner's), then one absorbing pair (s_a, 0) per terminated trajectory; a truncated one gets none.
    DAC's subsampling keeps every absorbing pair but 1 in ``subsample`` of the others, so it weights the
    absorbing pairs 1 / subsample; so do we.
    """
    states, actions = expert_pairs(dataset, subsample)
    n_absorbing = sum(t.terminated for t in dataset.trajectories)
    s = np.concatenate([with_indicator(states, mean, std),
                        np.tile(absorbing_state(states.shape[1] + 1), (n_absorbing, 1))])
    a = np.concatenate([2 * (actions - low) / (high - low) - 1, np.zeros((n_absorbing, actions.shape[1]))])
    weights = np.concatenate([np.ones(len(states)), np.full(n_absorbing, 1 / subsample)])
    return (torch.as_tensor(np.concatenate([s, a], -1), dtype=torch.float32),
            torch.as_tensor(weights, dtype=torch.float32))


class Discriminator(nn.Module):
    """tanh perceptron on x = concat(s, a), (B, obs_dim + 1 + act_dim) -> logit (B,); orthogonal weights
    (gain 1) and zero biases, as DAC's code."""

    def __init__(self, in_dim: int, hidden: Sequence[int]):
        super().__init__()
        self.net = tanh_mlp(in_dim, hidden, 1)
        for layer in self.net:
            if isinstance(layer, nn.Linear):
                nn.init.orthogonal_(layer.weight)
                nn.init.zeros_(layer.bias)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x).squeeze(-1)


def gradient_penalty(disc: Discriminator, learner: torch.Tensor, expert: torch.Tensor,
                     alpha: torch.Tensor) -> torch.Tensor:
    """Mean of (||grad_x logit(x)||_2 - 1)^2 at x = alpha * learner + (1 - alpha) * expert.

    :param learner: (B, in_dim) inputs. :param expert: (B, in_dim) inputs. :param alpha: (B, 1) in [0, 1].
    """
    x = (alpha * learner + (1 - alpha) * expert).requires_grad_(True)
    (grad,) = torch.autograd.grad(disc(x).sum(), x, create_graph=True)
    return (grad.norm(dim=-1) - 1).pow(2).mean()


def discriminator_loss(disc: Discriminator, learner: torch.Tensor, expert: torch.Tensor, expert_weight: torch.Tensor,
                       alpha: torch.Tensor, grad_penalty: float) -> tuple[torch.Tensor, dict]:
    """DAC's loss: logistic loss (expert = 1 weighted by ``expert_weight``, learner = 0, each its batch mean)
    plus ``grad_penalty`` times the gradient penalty."""
    logit_e, logit_l = disc(expert), disc(learner)
    penalty = gradient_penalty(disc, learner, expert, alpha)
    loss = (expert_weight * F.softplus(-logit_e)).mean() + F.softplus(logit_l).mean() + grad_penalty * penalty
    stats = {"disc_loss": loss.item(), "grad_penalty": penalty.item(),
             "disc_expert_acc": (logit_e > 0).float().mean().item(),
             "disc_gen_acc": (logit_l < 0).float().mean().item(), "gen_reward_mean": logit_l.mean().item()}
    return loss, stats


class DiscriminatorTrainer:
    """The discriminator, its Adam, the expert data, and the means of the training statistics since the
    last ``pop_means``.

    :param expert: expert inputs (n, in_dim) and their weights (n,), from ``expert_data``.
    """

    def __init__(self, disc: Discriminator, lr: float, expert: tuple[torch.Tensor, torch.Tensor], batch_size: int,
                 grad_penalty: float, obs_dim: int, act_dim: int):
        self.discriminator, self.optimizer = disc, torch.optim.Adam(disc.parameters(), lr=lr, fused=True)
        self.expert, self.expert_weight = expert
        self.batch_size, self.grad_penalty = batch_size, grad_penalty
        self.absorbing_input = torch.cat([torch.as_tensor(absorbing_state(obs_dim + 1)), torch.zeros(act_dim)])[None]
        self.sums, self.count = dict.fromkeys(STAT_NAMES, 0.0), 0

    def step(self, buffer: DiscriminatorReplayBuffer) -> dict:
        """One Adam step on ``batch_size`` learner pairs of the buffer and as many expert pairs (uniform,
        with replacement; NumPy's global generator, as SB3's sampling, and torch's for alpha); its stats."""
        learner = buffer.inputs(np.random.randint(0, buffer.size(), size=self.batch_size))
        pick = torch.randint(len(self.expert), (self.batch_size,))
        alpha = torch.rand(self.batch_size, 1)
        loss, stats = discriminator_loss(self.discriminator, learner, self.expert[pick], self.expert_weight[pick],
                                         alpha, self.grad_penalty)
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        self.optimizer.step()
        return stats

    def record(self, stats: dict) -> None:
        """Add one gradient step's ``STAT_NAMES`` to the means of the next row."""
        for name in STAT_NAMES:
            self.sums[name] += stats[name]
        self.count += 1

    def pop_means(self) -> dict:
        means = {k: v / self.count if self.count else float("nan") for k, v in self.sums.items()}
        self.sums, self.count = dict.fromkeys(STAT_NAMES, 0.0), 0
        return means

    @torch.no_grad()
    def absorbing_reward(self) -> float:
        """The learned reward logit(s_a, 0) of the absorbing state."""
        return float(self.discriminator(self.absorbing_input))

    def state_dict(self) -> dict:
        return {"discriminator": self.discriminator.state_dict(), "optimizer": self.optimizer.state_dict(),
                "sums": dict(self.sums), "count": self.count}

    def load_state_dict(self, state: dict) -> None:
        self.discriminator.load_state_dict(state["discriminator"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.sums, self.count = dict(state["sums"]), state["count"]
