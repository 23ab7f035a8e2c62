"""DAC (Kostrikov et al., ICLR 2019), beyond the paper: Discriminator-Actor-Critic on stable-baselines3's TD3.

TD3 is composed, not rewritten; DAC's changes sit at four points:

- ``Discriminator`` (``discriminator.py``): D(s, a) = sigmoid(logit(s, a)), the probability that (s, a)
  is the expert's, a tanh perceptron trained by Adam on the logistic loss (expert = 1, learner = 0) plus
  a gradient penalty ``grad_penalty * (||grad_x logit(x)|| - 1)^2`` at random interpolates x of a
  learner and an expert batch.
- ``DiscriminatorReplayBuffer`` (``buffer.py``): SB3's replay buffer, which stores 0 for the task's
  reward and, whenever it hands out a batch, puts in the *current* discriminator's reward
  log D - log(1 - D) = logit(s, a). The task's reward only reaches Monitor, for the ``true_ep_return``
  column.
- Absorbing states (``wrappers.py``): every observation carries one more entry, the absorbing indicator
  (0 for the task's states). A terminated episode's last transition leads to the absorbing state
  s_a = (0, ..., 0, 1), which loops to itself under the zero action; its reward logit(s_a, 0) is learned
  like any other, because the expert data holds the same absorbing pairs. Nothing is stored as done, so
  every target bootstraps; a time-limit truncation keeps its real next state (bootstrapping as usual).
  In s_a the critic ignores the action (``AbsorbingCritic``), as DAC's code zeroes the target action there.
- ``DACTD3`` (``td3.py``): every gradient step is one discriminator step, then one TD3 step; the actor's
  learning rate follows DAC's schedule (0 for the first ``actor_delay`` critic updates, halved every
  ``actor_lr_halving`` interactions).

Observations are standardised (``obs_norm``) before the indicator is appended; actions are SB3's, scaled
to [-1, 1] (the expert's too). One checkpoint file at an episode end (``checkpoint.py``) holds the TD3
model, the replay buffer, the discriminator and the RNG states; training episode e resets with a seed of
its own, so a resumed run repeats an uninterrupted one. ``training.py`` holds the loop (``train``) and
reads the final actor back (``load_policy``); ``settings.py`` holds the ``dac`` section's settings.
"""

from algos.methods.dac.buffer import DiscriminatorReplayBuffer
from algos.methods.dac.checkpoint import checkpoint_state
from algos.methods.dac.discriminator import (Discriminator, DiscriminatorTrainer, discriminator_loss, expert_data,
                                             gradient_penalty)
from algos.methods.dac.settings import DacSettings
from algos.methods.dac.td3 import AbsorbingCritic, AbsorbingTD3Policy, DACTD3, configure, make_generator
from algos.methods.dac.training import EXTRA_COLUMNS, load_policy, train
from algos.methods.dac.wrappers import absorbing_state, make_venv

Settings = DacSettings  # the dac section's settings, which the run dispatcher builds (algos/run.py)

__all__ = ["DACTD3", "EXTRA_COLUMNS", "AbsorbingCritic", "AbsorbingTD3Policy", "DacSettings", "Discriminator",
           "DiscriminatorReplayBuffer", "DiscriminatorTrainer", "Settings", "absorbing_state", "checkpoint_state",
           "configure", "discriminator_loss", "expert_data", "gradient_penalty", "load_policy", "make_generator",
           "make_venv", "train"]
