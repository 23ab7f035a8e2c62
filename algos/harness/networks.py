"""The networks the methods share: leaky-ReLU and tanh perceptrons, the deterministic policy (the
paper's DPN) and its fixed observation standardisation, and what a ``policy.pt`` of it holds and how
it is read back (the run context writes it)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch
from torch import nn

from algos.core.settings import RunSettings
from algos.harness.precision import PRODUCTS, lowp_products


def mlp(in_dim: int, hidden: Sequence[int], out_dim: int, leaky_slope: float) -> nn.Sequential:
    """Leaky-ReLU perceptron, Xavier (Glorot) uniform weights and zero biases (Appendix B)."""
    layers: list[nn.Module] = []
    for width in hidden:
        layers += [nn.Linear(in_dim, width), nn.LeakyReLU(leaky_slope, inplace=leaky_slope > 0)]
        in_dim = width
    layers.append(nn.Linear(in_dim, out_dim))
    for layer in layers:
        if isinstance(layer, nn.Linear):
            nn.init.xavier_uniform_(layer.weight)
            nn.init.zeros_(layer.bias)
    return nn.Sequential(*layers)


def tanh_mlp(in_dim: int, hidden: Sequence[int], out_dim: int) -> nn.Sequential:
    """tanh perceptron with PyTorch's default initialisation (the GAIL and MGAIL networks)."""
    layers: list[nn.Module] = []
    for width in hidden:
        layers += [nn.Linear(in_dim, width), nn.Tanh()]
        in_dim = width
    return nn.Sequential(*layers, nn.Linear(in_dim, out_dim))

class BoundedPolicy(nn.Module):
    """A policy whose mean action is tanh(net(s)) scaled to the box [low, high] (act_dim,)."""

    def __init__(self, low: np.ndarray, high: np.ndarray):
        super().__init__()
        low_t, high_t = torch.as_tensor(low, dtype=torch.float32), torch.as_tensor(high, dtype=torch.float32)
        self.register_buffer("act_center", (high_t + low_t) / 2)
        self.register_buffer("act_scale", (high_t - low_t) / 2)

    def squash(self, x: torch.Tensor) -> torch.Tensor:
        """(B, act_dim) pre-activations -> actions inside the box."""
        return self.act_center + self.act_scale * torch.tanh(x)


class DeterministicPolicy(BoundedPolicy):
    """The paper's DPN: state (B, obs_dim) -> action (B, act_dim), tanh scaled to the action bounds."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: Sequence[int], leaky_slope: float,
                 low: np.ndarray, high: np.ndarray):
        super().__init__(low, high)
        self.net = mlp(obs_dim, hidden, act_dim, leaky_slope)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.squash(self.net(obs))


def expert_pairs(dataset, subsample: int) -> tuple[np.ndarray, np.ndarray]:
    """Expert pairs, every ``subsample``-th step of each trajectory (Ho & Ermon's pipeline)."""
    states = np.concatenate([t.obs[:-1][::subsample] for t in dataset.trajectories])
    actions = np.concatenate([t.acts[::subsample] for t in dataset.trajectories])
    return states, actions


class ObsNormalizer(nn.Module):
    """Fixed standardisation s -> (s - mean) / std (``algos.data.inputs.input_stats``); identity for raw
    observations."""

    def __init__(self, mean: np.ndarray, std: np.ndarray):
        super().__init__()
        self.register_buffer("mean", torch.as_tensor(mean, dtype=torch.float32))
        self.register_buffer("std", torch.as_tensor(std, dtype=torch.float32))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return (obs - self.mean) / self.std


def deterministic_policy_state(acting: nn.Sequential, hidden: Sequence[int], leaky_slope: float) -> dict:
    """What ``policy.pt`` holds for an ``ObsNormalizer`` + ``DeterministicPolicy`` pair (DPIG and BC),
    as ``load_acting`` reads it back."""
    policy = acting[1]
    return {"policy": acting.state_dict(), "obs_dim": policy.net[0].in_features,
            "act_dim": policy.net[-1].out_features, "hidden": list(hidden), "leaky_slope": leaky_slope}


def load_deterministic_policy(run_dir: Path, settings: RunSettings | None = None):
    """obs -> action (NumPy) of the ``policy.pt`` that a DPIG or BC run wrote, as evaluation acts."""
    return module_actor(load_acting(run_dir, settings))


def load_acting(run_dir: Path, settings: RunSettings | None = None) -> nn.Sequential:
    """The ``ObsNormalizer`` + ``DeterministicPolicy`` of the ``policy.pt`` that a DPIG or BC run
    wrote, in eval mode, its products in the run's precision (float32 without ``settings``)."""
    saved = torch.load(run_dir / "policy.pt", weights_only=False)
    obs_dim, act_dim = saved["obs_dim"], saved["act_dim"]
    placeholder = np.zeros(act_dim, dtype=np.float32)  # the state dict holds the normaliser and the bounds
    acting = nn.Sequential(ObsNormalizer(np.zeros(obs_dim), np.ones(obs_dim)),
                           DeterministicPolicy(obs_dim, act_dim, saved["hidden"], saved["leaky_slope"],
                                               placeholder, placeholder))
    acting.load_state_dict(saved["policy"])
    precision = settings.common.precision if settings else "float32"
    return lowp_products(acting, PRODUCTS[precision]).eval()


def module_actor(policy: nn.Module, device: torch.device | None = None):
    """obs (obs_dim,) -> action (act_dim,) as NumPy, by a torch ``policy`` of raw observations."""

    @torch.no_grad()
    def act(obs: np.ndarray) -> np.ndarray:
        return policy(torch.as_tensor(obs, dtype=torch.float32, device=device)).cpu().numpy()

    return act