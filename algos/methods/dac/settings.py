"""The ``dac`` section: DAC's settings (config/schema.yaml; their sources in config/presets/dac.yaml)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal


@dataclass(frozen=True)
class DacSettings:
    """TD3's networks and updates, the discriminator, DAC's actor schedule and the budget."""

    policy_hidden: tuple[int, ...]  # the TD3 actor's and twin critics' hidden widths (ReLU)
    disc_hidden: tuple[int, ...]  # the discriminator's hidden widths (tanh)
    actor_lr: float  # the actor's Adam learning rate, before its halvings
    actor_lr_halving: int  # interactions between halvings of actor_lr
    actor_delay: int  # critic updates before the actor's learning rate leaves 0
    critic_lr: float  # the critics' Adam learning rate
    disc_lr: float  # the discriminator's Adam learning rate
    grad_penalty: float  # coefficient of (||grad_x logit|| - 1)^2 at interpolates
    batch_size: int  # learner and expert pairs per discriminator and TD3 step
    buffer_size: int  # replay capacity (transitions, absorbing ones included)
    learning_starts: int  # uniform random actions before the first update
    updates_per_step: int  # discriminator + TD3 steps per interaction
    exploration_noise: float  # std of Gaussian noise on the actor's action in [-1, 1]
    gamma: float  # discount, in (0, 1)
    tau: float  # the target networks' Polyak coefficient, in (0, 1]
    policy_delay: int  # critic updates per actor update
    target_noise: float  # std of TD3's target policy smoothing noise
    target_noise_clip: float  # bound of that noise
    expert_subsample: int  # keep every k-th expert pair
    obs_norm: Literal["none", "expert"]  # none: raw observations; expert: standardised by the dataset's
    max_interactions: int  # the run's budget
    checkpoint_every: int  # interactions between checkpoints (taken at episode ends)
