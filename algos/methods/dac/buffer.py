"""DAC's replay buffer: SB3's, storing reward 0 and absorbing transitions, and handing out the current
discriminator's reward with every batch."""

from __future__ import annotations

import numpy as np
import torch
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from torch import nn

from algos.methods.dac.wrappers import absorbing_state

BUFFER_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")  # SB3's, by row


class DiscriminatorReplayBuffer(ReplayBuffer):
    """SB3's replay buffer with DAC's rewards and absorbing states (one environment)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **{**kwargs, "handle_timeout_termination": False})
        if self.n_envs != 1:
            raise ValueError("DiscriminatorReplayBuffer holds the transitions of one environment")
        # the ``Discriminator``, attached by ``algos.methods.dac.td3.configure``, never pickled
        self.discriminator: nn.Module | None = None

    def __getstate__(self) -> dict:
        """Pickled (SB3's ``save_replay_buffer``) without the discriminator and with the filled rows only:
        the arrays hold ``buffer_size`` rows from the start (2.8 GB of observations on Humanoid)."""
        filled = self.buffer_size if self.full else self.pos
        return {**self.__dict__, "discriminator": None,
                **{name: getattr(self, name)[:filled] for name in BUFFER_ARRAYS}}

    def __setstate__(self, state: dict) -> None:
        for name in BUFFER_ARRAYS:
            rows = state[name]
            state[name] = np.zeros((state["buffer_size"], *rows.shape[1:]), rows.dtype)
            state[name][:len(rows)] = rows
        self.__dict__.update(state)

    def add(self, obs, next_obs, action, reward, done, infos) -> None:
        """Store (s, a, s') with reward 0 and done False; a terminated episode's s' is s_a, followed by the
        transition (s_a, 0, s_a). A time-limit truncation (``TimeLimit.truncated``) keeps its real s'."""
        zero, not_done = np.zeros_like(reward), np.zeros_like(done)
        if bool(done[0]) and not infos[0].get("TimeLimit.truncated", False):
            absorbing = absorbing_state(obs.shape[-1])[None]
            super().add(obs, absorbing, action, zero, not_done, infos)
            super().add(absorbing, absorbing, np.zeros_like(action), zero, not_done, infos)
        else:
            super().add(obs, next_obs, action, zero, not_done, infos)

    def inputs(self, inds: np.ndarray) -> torch.Tensor:
        """The discriminator's inputs concat(s, a) of stored transitions ``inds``: (B, obs_dim + 1 + act_dim)."""
        return torch.as_tensor(np.concatenate([self.observations[inds, 0], self.actions[inds, 0]], -1))

    def _get_samples(self, batch_inds: np.ndarray, env=None) -> ReplayBufferSamples:
        samples = super()._get_samples(batch_inds, env)
        with torch.no_grad():  # the current discriminator's reward log D - log(1 - D) = logit
            reward = self.discriminator(torch.cat([samples.observations, samples.actions], -1))
        return samples._replace(rewards=reward.unsqueeze(-1))
