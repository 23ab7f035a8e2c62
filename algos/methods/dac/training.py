"""DAC's training loop and its final policy: SB3's ``learn`` between evaluations, checkpoints at
episode ends, and ``policy.pt`` holding the actor alone."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

from algos.core.errors import TrainingDiverged
from algos.core.settings import RunSettings
from algos.core.tasks import get_task
from algos.data.datasets import Dataset
from algos.data.inputs import input_stats
from algos.harness.context import TRAIN_SEED_OFFSET, RunContext
from algos.methods.dac.checkpoint import CheckpointAtEpisodeEnds, checkpoint_state, load_checkpoint
from algos.methods.dac.discriminator import STAT_NAMES, Discriminator, DiscriminatorTrainer, expert_data
from algos.methods.dac.settings import DacSettings
from algos.methods.dac.td3 import AbsorbingTD3Policy, configure, generator_actor, make_generator
from algos.methods.dac.wrappers import make_venv

EXTRA_COLUMNS = (*STAT_NAMES, "absorbing_reward", "true_ep_return")


def train(settings: RunSettings[DacSettings], run_dir: Path, dataset: Dataset, performance: dict) -> None:
    """Train DAC for ``settings`` into ``run_dir``, resuming from its checkpoint if there is one."""
    dac, task, seed = settings.method, settings.task, settings.seed
    spec, total = get_task(task), dac.max_interactions
    mean, std = input_stats(dac.obs_norm, dataset, settings.common.episode_constant)
    expert = expert_data(dataset, dac.expert_subsample, mean, std, spec.action_low, spec.action_high)
    torch.manual_seed(seed)
    trainer = DiscriminatorTrainer(Discriminator(spec.obs_dim + 1 + spec.act_dim, dac.disc_hidden), dac.disc_lr,
                                   expert, dac.batch_size, dac.grad_penalty, spec.obs_dim, spec.act_dim)
    base_seed = seed * 1_000_000 + TRAIN_SEED_OFFSET
    ctx = RunContext(settings, run_dir, performance, EXTRA_COLUMNS)
    state = ctx.restore()
    if state:
        model = load_checkpoint(state, make_venv(task, mean, std, base_seed, state["episodes"]), trainer)
    else:
        # room for the interactions and one absorbing transition per terminated episode
        model = make_generator(dac, make_venv(task, mean, std, base_seed, 0), seed, min(dac.buffer_size, 2 * total))
    configure(model, dac, trainer)
    act = generator_actor(model.policy, mean, std)

    def log_row() -> None:
        returns, episodes = ctx.evaluate(act), list(model.ep_info_buffer or [])
        if not np.isfinite(np.mean(returns)):
            raise TrainingDiverged(f"{ctx.tag}: non-finite evaluation return at interaction {model.num_timesteps}")
        ctx.log_row({"interactions": model.num_timesteps, "episodes": model._episode_num, "updates": model._n_updates},
                    returns, **trainer.pop_means(), absorbing_reward=trainer.absorbing_reward(),
                    true_ep_return=float(np.mean([e["r"] for e in episodes])) if episodes else float("nan"))

    def checkpoint() -> None:
        with ctx.not_training():
            ctx.checkpoint(checkpoint_state(model, trainer))

    ctx.clock.start()
    if not ctx.log.rows:
        log_row()
    callback = CheckpointAtEpisodeEnds(checkpoint, dac.checkpoint_every, model.num_timesteps)
    while model.num_timesteps < total:
        model.learn(ctx.next_eval(model.num_timesteps, total) - model.num_timesteps, callback=callback,
                    log_interval=None, reset_num_timesteps=False)
        log_row()
    ctx.save_policy({"actor": model.policy.actor.state_dict(), "obs_mean": mean, "obs_std": std,
                     "hidden": list(dac.policy_hidden)})  # the actor alone acts
    ctx.finish()


def load_policy(run_dir: Path, settings: RunSettings[DacSettings]):
    """obs -> action of the run's final actor (``policy.pt``), as evaluation acts."""
    saved, spec = torch.load(run_dir / "policy.pt", weights_only=False), get_task(settings.task)
    obs_space = gym.spaces.Box(-np.inf, np.inf, (spec.obs_dim + 1,), np.float32)
    act_space = gym.spaces.Box(spec.action_low, spec.action_high, dtype=np.float32)
    policy = AbsorbingTD3Policy(obs_space, act_space, lambda _: 0.0, net_arch=saved["hidden"])
    policy.actor.load_state_dict(saved["actor"])
    return generator_actor(policy.eval(), saved["obs_mean"], saved["obs_std"])
