"""GAIL (Ho & Ermon 2016) with an sb3-contrib TRPO generator, composed rather than rewritten.

The discriminator D(s, a) = sigmoid(logit) is the probability that (s, a) is the expert's. A VecEnv
wrapper gives the generator the reward -log(1 - D(s, a)) = softplus(logit) in place of the task's
reward (which Monitor still records, for the evaluation numbers only) and standardises observations
with the expert data's statistics. Each TRPO iteration is one ``learn`` call; at the end of its rollout
the discriminator takes ``disc_steps`` full-batch Adam steps on that rollout against the expert pairs.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import torch
import torch.nn.functional as F
from sb3_contrib import TRPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.vec_env import VecEnvWrapper
from torch import nn

from algos.core.settings import RunSettings
from algos.core.tasks import get_task
from algos.data.datasets import Dataset
from algos.data.inputs import input_stats
from algos.harness.context import RandomStreams, RunContext
from algos.harness.networks import expert_pairs, tanh_mlp

EXTRA_COLUMNS = ("iteration", "disc_loss", "disc_expert_acc", "disc_gen_acc", "gen_reward_mean",
                 "true_ep_return")


@dataclass(frozen=True)
class GailSettings:
    """The ``gail`` section: the TRPO generator, its critic and the discriminator."""

    policy_hidden: tuple[int, ...]  # the TRPO policy's and value net's hidden widths (tanh)
    disc_hidden: tuple[int, ...]  # the discriminator's hidden widths (tanh)
    steps_per_iter: int  # state-action pairs per TRPO iteration
    iterations: int  # TRPO iterations
    max_kl: float  # TRPO's KL bound per step
    cg_damping: float  # damping of the conjugate gradient's Fisher products
    cg_max_steps: int  # conjugate gradient steps
    gamma: float  # discount, in (0, 1]
    gae_lambda: float  # GAE's lambda, in [0, 1]
    critic_lr: float  # the value net's Adam learning rate
    n_critic_updates: int  # value net epochs per iteration
    critic_batch_size: int  # the value net's minibatch
    disc_lr: float  # the discriminator's Adam learning rate
    disc_steps: int  # full-batch Adam steps of the discriminator per iteration
    disc_entropy: float  # coefficient of the discriminator's entropy bonus
    expert_subsample: int  # keep every k-th expert pair
    obs_norm: Literal["none", "expert"]  # none: raw observations; expert: standardised by the dataset's
    checkpoint_every_iters: int  # iterations between checkpoints


Settings = GailSettings  # the gail section's settings, which the run dispatcher builds (algos/run.py)


class Discriminator(nn.Module):
    """tanh perceptron on concat(s, a): (B, obs_dim), (B, act_dim) -> logit (B,)."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: Sequence[int]):
        super().__init__()
        self.net = tanh_mlp(obs_dim + act_dim, hidden, 1)

        self.version = 0  # bumped after every training step, so that copies of the weights can refresh

    def forward(self, states: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        return self.net(torch.cat([states, actions], -1)).squeeze(-1)

    def numpy_weights(self) -> list[tuple[np.ndarray, np.ndarray]]:
        return [(m.weight.detach().numpy().T.copy(), m.bias.detach().numpy().copy())
                for m in self.net if isinstance(m, nn.Linear)]


def numpy_reward(weights: list[tuple[np.ndarray, np.ndarray]], states: np.ndarray,
                 actions: np.ndarray) -> np.ndarray:
    """-log(1 - D(s, a)) = softplus(logit) for (n, obs_dim) normalised states and (n, act_dim) actions,
    evaluated in NumPy (one environment step at a time, torch's per-call overhead dominates)."""
    x = np.concatenate([states, actions], -1).astype(np.float32)
    for i, (w, b) in enumerate(weights):
        x = x @ w + b
        if i < len(weights) - 1:
            x = np.tanh(x)
    return np.logaddexp(0.0, x[:, 0])


def discriminator_loss(disc: Discriminator, expert: tuple[torch.Tensor, torch.Tensor],
                       gen: tuple[torch.Tensor, torch.Tensor], entropy_coef: float) -> tuple[torch.Tensor, dict]:
    """Logistic loss (expert = 1, generator = 0), each class's mean, minus entropy_coef * mean entropy."""
    logit_e, logit_g = disc(*expert), disc(*gen)
    bce = F.softplus(-logit_e).mean() + F.softplus(logit_g).mean()
    logits = torch.cat([logit_e, logit_g])
    p = torch.sigmoid(logits)
    entropy = (F.softplus(-logits) * p + F.softplus(logits) * (1 - p)).mean()  # Bernoulli entropy
    stats = {"disc_expert_acc": float((logit_e > 0).float().mean()),
             "disc_gen_acc": float((logit_g < 0).float().mean())}
    return bce - entropy_coef * entropy, stats


class DiscriminatorReward(VecEnvWrapper):
    """Standardise observations by fixed (mean, std) and reward -log(1 - D(s_t, a_t)).

    The task's reward of each step goes to ``info["true_reward"]``.
    """

    def __init__(self, venv, disc: Discriminator, mean: np.ndarray, std: np.ndarray):
        super().__init__(venv)
        self.disc, self.mean, self.std = disc, mean, std
        self._obs = self._actions = self._weights = self._version = None

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        return ((obs - self.mean) / self.std).astype(np.float32)

    def reset(self):
        self._obs = self.normalize(self.venv.reset())
        return self._obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions
        self.venv.step_async(actions)

    def step_wait(self):
        obs, true_reward, dones, infos = self.venv.step_wait()
        if self._version != self.disc.version:
            self._weights, self._version = self.disc.numpy_weights(), self.disc.version
        reward = numpy_reward(self._weights, self._obs, self._actions)
        for i, info in enumerate(infos):
            info["true_reward"] = float(true_reward[i])
            if "terminal_observation" in info:
                info["terminal_observation"] = self.normalize(info["terminal_observation"])
        self._obs = self.normalize(obs)
        return self._obs, reward, dones, infos


class TrainDiscriminator(BaseCallback):
    """After each rollout, ``steps`` full-batch Adam steps of D on the rollout against the expert.

    :param expert: normalised expert states (n, obs_dim) and actions (n, act_dim).
    """

    def __init__(self, disc: Discriminator, optimizer, expert: tuple[torch.Tensor, torch.Tensor],
                 steps: int, entropy_coef: float):
        super().__init__()
        self.disc, self.optimizer, self.expert = disc, optimizer, expert
        self.steps, self.entropy_coef = steps, entropy_coef
        self.episodes, self.stats = 0, {}

    def _on_step(self) -> bool:
        self.episodes += int(np.sum(self.locals["dones"]))
        return True

    def _on_rollout_end(self) -> None:
        buf, space = self.model.rollout_buffer, self.model.action_space
        obs = torch.as_tensor(buf.observations.reshape(len(buf.observations) * buf.n_envs, -1))
        acts = np.clip(buf.actions.reshape(len(obs), -1), space.low, space.high)  # what the env executed
        gen = (obs.float(), torch.as_tensor(acts, dtype=torch.float32))
        for _ in range(self.steps):
            loss, stats = discriminator_loss(self.disc, self.expert, gen, self.entropy_coef)
            self.optimizer.zero_grad(set_to_none=True)
            loss.backward()
            self.optimizer.step()
            self.disc.version += 1
        self.stats = {**stats, "disc_loss": float(loss.detach()), "gen_reward_mean": float(buf.rewards.mean())}


def make_generator(gail: GailSettings, venv, seed: int) -> TRPO:
    """sb3-contrib TRPO with the ``gail`` section's settings and a (pi, vf) = policy_hidden tanh net."""
    widths = list(gail.policy_hidden)
    return TRPO("MlpPolicy", venv, n_steps=gail.steps_per_iter, batch_size=gail.critic_batch_size,
                gamma=gail.gamma, gae_lambda=gail.gae_lambda, cg_max_steps=gail.cg_max_steps,
                cg_damping=gail.cg_damping, n_critic_updates=gail.n_critic_updates,
                learning_rate=gail.critic_lr, target_kl=gail.max_kl, seed=seed, device="cpu",
                policy_kwargs={"net_arch": {"pi": widths, "vf": widths}})


def generator_actor(model: TRPO, mean: np.ndarray, std: np.ndarray):
    """obs -> the generator's deterministic action, clipped to the bounds (how GAIL is evaluated)."""

    def act(obs: np.ndarray) -> np.ndarray:
        action, _ = model.policy.predict(((obs - mean) / std).astype(np.float32), deterministic=True)
        return np.clip(action, model.action_space.low, model.action_space.high)

    return act


def train(settings: RunSettings[GailSettings], run_dir: Path, dataset: Dataset, performance: dict) -> None:
    gail, seed = settings.method, settings.seed
    spec = get_task(settings.task)
    mean, std = input_stats(gail.obs_norm, dataset, settings.common.episode_constant)
    s_e, a_e = expert_pairs(dataset, gail.expert_subsample)
    expert = (torch.as_tensor((s_e - mean) / std, dtype=torch.float32), torch.as_tensor(a_e))
    torch.manual_seed(seed)
    disc = Discriminator(spec.obs_dim, spec.act_dim, gail.disc_hidden)
    disc_opt = torch.optim.Adam(disc.parameters(), lr=gail.disc_lr)
    callback = TrainDiscriminator(disc, disc_opt, expert, gail.disc_steps, gail.disc_entropy)
    ctx = RunContext(settings, run_dir, performance, EXTRA_COLUMNS)
    streams = RandomStreams(numpy_global=True)  # TRPO samples its minibatches with NumPy's global generator
    state, iteration = ctx.restore(), 0  # one checkpoint file: the TRPO model's zip as bytes, and the rest
    if state:
        disc.load_state_dict(state["disc"])
        disc_opt.load_state_dict(state["disc_opt"])
        iteration, callback.episodes, callback.stats = state["iteration"], state["episodes"], state["stats"]
    # A resumed run restarts its environment from a reset seeded by the iteration it resumes at.
    venv = DiscriminatorReward(make_vec_env(spec.env_id, n_envs=1, seed=seed * 1_000_000 + iteration),
                               disc, mean, std)
    if state:
        model = TRPO.load(io.BytesIO(state["model"]), env=venv, device="cpu")
        streams.restore(state["rng"])  # after the load: it seeds the global generators from the run's seed
    else:
        model = make_generator(gail, venv, seed)
    model.set_logger(Logger(folder=None, output_formats=[]))
    act = generator_actor(model, mean, std)

    def log_row() -> None:
        infos = list(model.ep_info_buffer or [])
        ctx.log_row({"interactions": model.num_timesteps, "episodes": callback.episodes, "updates": iteration},
                    ctx.evaluate(act), iteration=iteration,
                    true_ep_return=float(np.mean([e["r"] for e in infos])) if infos else float("nan"),
                    **{k: callback.stats.get(k, float("nan")) for k in
                       ("disc_loss", "disc_expert_acc", "disc_gen_acc", "gen_reward_mean")})

    def checkpoint() -> None:
        zipped = io.BytesIO()
        with ctx.not_training():
            model.save(zipped)
        ctx.checkpoint({"model": zipped.getvalue(), "disc": disc.state_dict(), "disc_opt": disc_opt.state_dict(),
                        "iteration": iteration, "episodes": callback.episodes, "stats": callback.stats,
                        "rng": streams.capture()})

    ctx.clock.start()
    if not ctx.log.rows:
        log_row()
    while iteration < gail.iterations:
        before = model.num_timesteps
        model.learn(gail.steps_per_iter, reset_num_timesteps=False, callback=callback)  # one iteration
        iteration += 1
        last = iteration == gail.iterations
        if ctx.eval_due(before, model.num_timesteps) or last:
            log_row()
        if iteration % gail.checkpoint_every_iters == 0 and not last:
            checkpoint()
    ctx.save_policy({"policy": model.policy.state_dict(), "obs_mean": mean, "obs_std": std,
                     "hidden": list(gail.policy_hidden)})
    ctx.finish()


def load_policy(run_dir: Path, settings: RunSettings[GailSettings]):
    """obs -> action of the run's final generator (``policy.pt``), as evaluation acts."""
    from stable_baselines3.common.env_util import make_vec_env

    saved = torch.load(run_dir / "policy.pt", weights_only=False)
    venv = make_vec_env(get_task(settings.task).env_id, n_envs=1)
    model = make_generator(settings.method, venv, settings.seed)
    model.policy.load_state_dict(saved["policy"])
    venv.close()
    return generator_actor(model, saved["obs_mean"], saved["obs_std"])
