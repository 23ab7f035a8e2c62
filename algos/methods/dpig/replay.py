"""The replay buffer of the Ours family: one FIFO buffer per member of a batch, stacked."""

from __future__ import annotations

import torch


class ReplayBuffer:
    """The FIFO buffers of state-action pairs of K runs trained as a batch: (K, capacity, dim) tensors
    on ``device``; run k's filled part is its first ``sizes[k]`` rows, and its oldest pair is
    overwritten first."""

    def __init__(self, members: int, capacity: int, obs_dim: int, act_dim: int, device: torch.device):
        self.capacity, self.sizes, self.nexts = capacity, [0] * members, [0] * members
        self.states = torch.zeros(members, capacity, obs_dim, device=device)
        self.actions = torch.zeros(members, capacity, act_dim, device=device)

    def add(self, states: torch.Tensor, actions: torch.Tensor) -> None:
        """One pair per member: ``states`` (K, obs_dim), ``actions`` (K, act_dim)."""
        rows = torch.arange(len(self.sizes), device=states.device)
        at = torch.tensor(self.nexts, device=states.device)
        self.states[rows, at], self.actions[rows, at] = states, actions
        self.nexts = [(i + 1) % self.capacity for i in self.nexts]
        self.sizes = [min(s + 1, self.capacity) for s in self.sizes]

    def keep(self, members: list[int]) -> None:
        self.states, self.actions = self.states[members], self.actions[members]
        self.sizes, self.nexts = [self.sizes[k] for k in members], [self.nexts[k] for k in members]

    def member_state_dict(self, k: int) -> dict:
        """Member k's filled rows, copied: a view would carry the whole (K, capacity, dim) storage into
        ``torch.save`` (on Humanoid, 3.9 GB per member of a batch of 9 at a 300k capacity)."""
        size = self.sizes[k]
        return {"states": self.states[k, :size].cpu().clone(), "actions": self.actions[k, :size].cpu().clone(),
                "size": size, "next": self.nexts[k]}

    def load_member(self, k: int, state: dict) -> None:
        self.sizes[k], self.nexts[k] = state["size"], state["next"]
        self.states[k, :state["size"]] = state["states"].to(self.states.device)
        self.actions[k, :state["size"]] = state["actions"].to(self.actions.device)
