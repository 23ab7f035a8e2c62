"""DAC's generator: SB3's TD3 with DAC's replay buffer, a critic blind to the action in the absorbing
state, one discriminator step before every TD3 step, and DAC's actor schedule."""

from __future__ import annotations

import numpy as np
import torch
from stable_baselines3 import TD3
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.policies import ContinuousCritic
from stable_baselines3.common.vec_env import DummyVecEnv
from stable_baselines3.td3.policies import TD3Policy

from algos.core.errors import TrainingDiverged
from algos.methods.dac.buffer import DiscriminatorReplayBuffer
from algos.methods.dac.discriminator import DiscriminatorTrainer
from algos.methods.dac.settings import DacSettings
from algos.methods.dac.wrappers import with_indicator


def _absorbing_blind(obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
    return actions * (1 - obs[:, -1:])


class AbsorbingCritic(ContinuousCritic):
    """SB3's twin critic with Q(s_a, a) = Q(s_a, 0): the absorbing state's only action is none."""

    def forward(self, obs: torch.Tensor, actions: torch.Tensor) -> tuple[torch.Tensor, ...]:
        return super().forward(obs, _absorbing_blind(obs, actions))

    def q1_forward(self, obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        return super().q1_forward(obs, _absorbing_blind(obs, actions))


class AbsorbingTD3Policy(TD3Policy):
    """SB3's TD3 policy with the ``AbsorbingCritic``."""

    def make_critic(self, features_extractor=None) -> AbsorbingCritic:
        kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)
        return AbsorbingCritic(**kwargs).to(self.device)


class DACTD3(TD3):
    """SB3's TD3 whose gradient steps each begin with one discriminator step, with DAC's actor schedule.

    Set by ``configure``: ``discriminator_trainer`` (not saved with the model: its state is in the
    checkpoint), ``actor_lr``, ``critic_lr``, ``actor_delay``, ``actor_lr_halving``.
    """

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "discriminator_trainer"]

    def _update_learning_rate(self, optimizers) -> None:
        """Actor: 0 for the first ``actor_delay`` critic updates (DAC's delayed actor; Adam's moments still
        move), then ``actor_lr`` * 0.5^(interactions // actor_lr_halving). Critic: ``critic_lr``."""
        actor_lr = (0.0 if self._n_updates < self.actor_delay
                    else self.actor_lr * 0.5 ** (self.num_timesteps // self.actor_lr_halving))
        for optimizer, lr in ((self.actor.optimizer, actor_lr), (self.critic.optimizer, self.critic_lr)):
            for group in optimizer.param_groups:
                group["lr"] = lr

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        for _ in range(gradient_steps):
            stats = self.discriminator_trainer.step(self.replay_buffer)
            super().train(1, batch_size)
            stats["critic_loss"] = self.logger.name_to_value["train/critic_loss"]
            bad = [name for name in ("disc_loss", "critic_loss") if not np.isfinite(stats[name])]
            if bad:
                raise TrainingDiverged(f"non-finite {', '.join(bad)} at interaction {self.num_timesteps} "
                                       f"(update {self._n_updates}); the last checkpoint is kept")
            self.discriminator_trainer.record(stats)


def make_generator(dac: DacSettings, venv: DummyVecEnv, seed: int, buffer_size: int) -> DACTD3:
    """SB3's TD3 with the ``dac`` section's settings (one gradient step per ``train_freq`` step). Its
    Adams, like the discriminator's, are torch's fused kernel: the same update, and on Hopper 1.15x the
    interactions per CPU second of the per-tensor loop (docs/dac.md)."""
    act_dim = venv.action_space.shape[0]
    return DACTD3(AbsorbingTD3Policy, venv, learning_rate=dac.critic_lr, buffer_size=buffer_size,
                  learning_starts=dac.learning_starts, batch_size=dac.batch_size, tau=dac.tau, gamma=dac.gamma,
                  train_freq=1, gradient_steps=dac.updates_per_step,
                  action_noise=NormalActionNoise(np.zeros(act_dim), np.full(act_dim, dac.exploration_noise)),
                  replay_buffer_class=DiscriminatorReplayBuffer, policy_delay=dac.policy_delay,
                  target_policy_noise=dac.target_noise, target_noise_clip=dac.target_noise_clip,
                  policy_kwargs={"net_arch": list(dac.policy_hidden), "optimizer_kwargs": {"fused": True}},
                  seed=seed, device="cpu")


def configure(model: DACTD3, dac: DacSettings, trainer: DiscriminatorTrainer) -> None:
    """Attach what a saved model does not hold: the discriminator, DAC's schedule, a silent logger."""
    model.discriminator_trainer = trainer
    model.replay_buffer.discriminator = trainer.discriminator
    model.actor_lr, model.critic_lr = dac.actor_lr, dac.critic_lr
    model.actor_delay, model.actor_lr_halving = dac.actor_delay, dac.actor_lr_halving
    model.set_logger(Logger(folder=None, output_formats=[]))


def generator_actor(policy: TD3Policy, mean: np.ndarray, std: np.ndarray):
    """obs (obs_dim,) -> the actor's deterministic action (act_dim,) in the task's bounds."""

    def act(obs: np.ndarray) -> np.ndarray:
        return policy.predict(with_indicator(obs, mean, std), deterministic=True)[0]

    return act
