"""MGAIL (Baram et al. 2017): model-based adversarial imitation, for the paper's Figure 2 on Hopper.

A forward model s' = f(s, a) (residual: f(s, a) = s + g(s, a), trained by mean squared error on the
learner's own transitions) makes the discriminator's judgement differentiable along a short imagined
rollout. The stochastic policy, reparameterised as a = mu(s) + sigma * noise, is trained end to end:
from real states of the replay buffer it rolls ``horizon`` steps through the model and ascends the
discounted sum of the GAIL reward -log(1 - D(s_t, a_t)), back-propagated through f and D into the
policy only. The discriminator D(s, a) (probability of "expert") is trained as GAIL's is.

Each iteration collects at least ``steps_per_iter`` real steps (whole episodes, so that a resumed run
restarts from a seeded reset), then takes ``model_updates``, ``disc_updates`` and ``policy_updates``
minibatch steps in that order. Imagined rollouts ignore terminations (short horizon); all inputs are
standardised by the expert data's statistics. Every real step counts as an interaction.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from algos.core.settings import RunSettings
from algos.core.tasks import get_task, make_env
from algos.data.datasets import Dataset
from algos.data.inputs import input_stats
from algos.harness.context import RandomStreams, RunContext
from algos.harness.networks import BoundedPolicy, expert_pairs, module_actor, tanh_mlp
from algos.methods.gail import Discriminator, discriminator_loss

EXTRA_COLUMNS = ("iteration", "model_loss", "disc_loss", "policy_objective", "policy_std")


@dataclass(frozen=True)
class MgailSettings:
    """The ``mgail`` section: the policy, the forward model, the discriminator and their updates."""

    policy_hidden: tuple[int, ...]  # the stochastic policy's hidden widths (tanh)
    model_hidden: tuple[int, ...]  # the forward model's hidden widths (tanh, residual)
    disc_hidden: tuple[int, ...]  # the discriminator's hidden widths (tanh)
    policy_lr: float  # the policy's Adam learning rate
    model_lr: float  # the forward model's Adam learning rate
    disc_lr: float  # the discriminator's Adam learning rate
    init_log_std: float  # the policy's log std at the start
    horizon: int  # imagined rollout length
    gamma: float  # discount of the imagined return, in (0, 1]
    batch_size: int  # pairs per minibatch step
    buffer_size: int  # capacity of the learner's replay buffer
    steps_per_iter: int  # real steps per iteration (whole episodes)
    iterations: int  # iterations
    model_updates: int  # forward model steps per iteration
    disc_updates: int  # discriminator steps per iteration
    policy_updates: int  # policy steps per iteration
    disc_entropy: float  # coefficient of the discriminator's entropy bonus
    expert_subsample: int  # keep every k-th expert pair
    obs_norm: Literal["none", "expert"]  # none: raw observations; expert: standardised by the dataset's
    checkpoint_every_iters: int  # iterations between checkpoints


Settings = MgailSettings  # the mgail section's settings, which the run dispatcher builds (algos/run.py)


class GaussianPolicy(BoundedPolicy):
    """a = center + scale * tanh(net(s)) + exp(log_std) * noise: (B, obs_dim) -> (B, act_dim)."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: Sequence[int], low, high, init_log_std: float):
        super().__init__(low, high)
        self.net = tanh_mlp(obs_dim, hidden, act_dim)
        self.log_std = nn.Parameter(torch.full((act_dim,), float(init_log_std)))

    def mean(self, states: torch.Tensor) -> torch.Tensor:
        return self.squash(self.net(states))

    def forward(self, states: torch.Tensor, noise: torch.Tensor) -> torch.Tensor:
        return self.mean(states) + self.log_std.exp() * noise


class ForwardModel(nn.Module):
    """Residual dynamics on standardised states: f(s, a) = s + g(s, a)."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: Sequence[int]):
        super().__init__()
        self.net = tanh_mlp(obs_dim + act_dim, hidden, obs_dim)

    def forward(self, states: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        return states + self.net(torch.cat([states, actions], -1))


class MeanAction(nn.Module):
    """The policy's mean action for raw observations (deterministic evaluation)."""

    def __init__(self, policy: GaussianPolicy, mean: np.ndarray, std: np.ndarray):
        super().__init__()
        self.policy = policy
        self.register_buffer("obs_mean", torch.as_tensor(mean, dtype=torch.float32))
        self.register_buffer("obs_std", torch.as_tensor(std, dtype=torch.float32))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.policy.mean((obs - self.obs_mean) / self.obs_std)


def imagined_return(policy: GaussianPolicy, model: ForwardModel, disc: Discriminator, s0: torch.Tensor,
                    noise: torch.Tensor, gamma: float) -> torch.Tensor:
    """Mean over s0 of sum_t gamma^t * -log(1 - D(s_t, a_t)) along a rollout through ``model``.

    :param s0: start states (B, obs_dim). :param noise: the policy's noise, (horizon, B, act_dim).
    """
    total, s = torch.zeros(len(s0), dtype=s0.dtype), s0
    for t in range(len(noise)):
        a = policy(s, noise[t])
        total = total + gamma**t * F.softplus(disc(s, a))  # -log(1 - sigmoid(logit))
        s = model(s, a)
    return total.mean()


def policy_step(policy, model, disc, optimizer, s0, noise, gamma) -> float:
    """Ascend the imagined return in the policy's parameters only (D and f get no gradient)."""
    objective = imagined_return(policy, model, disc, s0, noise, gamma)
    params = list(policy.parameters())
    for p, g in zip(params, torch.autograd.grad(-objective, params)):
        p.grad = g
    optimizer.step()
    return float(objective.detach())


def train(settings: RunSettings[MgailSettings], run_dir: Path, dataset: Dataset, performance: dict) -> None:
    mgail, seed = settings.method, settings.seed
    spec = get_task(settings.task)
    env = make_env(settings.task)
    mean, std = input_stats(mgail.obs_norm, dataset, settings.common.episode_constant)
    norm = lambda x: torch.as_tensor((x - mean) / std, dtype=torch.float32)  # noqa: E731
    s_e, a_e = expert_pairs(dataset, mgail.expert_subsample)
    s_e, a_e = norm(s_e), torch.as_tensor(a_e)
    torch.manual_seed(seed)
    generator = torch.Generator().manual_seed(seed)
    streams = RandomStreams(generator=generator)
    policy = GaussianPolicy(spec.obs_dim, spec.act_dim, mgail.policy_hidden, spec.action_low,
                            spec.action_high, mgail.init_log_std)
    model = ForwardModel(spec.obs_dim, spec.act_dim, mgail.model_hidden)
    disc = Discriminator(spec.obs_dim, spec.act_dim, mgail.disc_hidden)
    opts = {"policy": torch.optim.Adam(policy.parameters(), lr=mgail.policy_lr),
            "model": torch.optim.Adam(model.parameters(), lr=mgail.model_lr),
            "disc": torch.optim.Adam(disc.parameters(), lr=mgail.disc_lr)}
    buffer = {k: torch.zeros(mgail.buffer_size, d) for k, d in
              (("s", spec.obs_dim), ("a", spec.act_dim), ("s2", spec.obs_dim))}
    fill = {"size": 0, "next": 0}
    counters = {"interactions": 0, "episodes": 0, "iteration": 0, "updates": 0}
    stats = {"model_loss": float("nan"), "disc_loss": float("nan"), "policy_objective": float("nan")}
    ctx = RunContext(settings, run_dir, performance, EXTRA_COLUMNS)
    nets = {"policy": policy, "model": model, "disc": disc}
    ckpt = ctx.restore()
    if ckpt:
        for name, net in nets.items():
            net.load_state_dict(ckpt[name])
            opts[name].load_state_dict(ckpt[f"{name}_opt"])
        for k in buffer:
            buffer[k][:ckpt["fill"]["size"]] = ckpt["buffer"][k]
        fill, counters, stats = ckpt["fill"], ckpt["counters"], ckpt["stats"]
        streams.restore(ckpt["rng"])
    acting = MeanAction(policy, mean, std)  # raw obs -> mean action: evaluation and the saved policy

    def log_row() -> None:
        ctx.log_row(counters, ctx.evaluate(acting, torch.device("cpu")), iteration=counters["iteration"],
                    policy_std=float(policy.log_std.detach().exp().mean()), **stats)

    def sample(n: int) -> torch.Tensor:
        return torch.randint(fill["size"], (n,), generator=generator)

    ctx.clock.start()
    if not ctx.log.rows:
        log_row()
    n = mgail.batch_size
    while counters["iteration"] < mgail.iterations:
        collected = 0
        while collected < mgail.steps_per_iter:  # whole episodes of the stochastic policy
            obs, _ = env.reset(seed=seed * 1_000_000 + counters["episodes"])
            done = False
            while not done:
                s = norm(obs)
                with torch.no_grad():
                    a = policy(s[None], torch.randn(1, spec.act_dim, generator=generator))[0]
                a_env = np.clip(a.numpy(), spec.action_low, spec.action_high)
                obs, _, terminated, truncated, _ = env.step(a_env)
                done = terminated or truncated
                i = fill["next"]
                buffer["s"][i], buffer["a"][i], buffer["s2"][i] = s, torch.as_tensor(a_env), norm(obs)
                fill["next"], fill["size"] = (i + 1) % mgail.buffer_size, min(fill["size"] + 1, mgail.buffer_size)
                collected += 1
                counters["interactions"] += 1
            counters["episodes"] += 1
        for _ in range(mgail.model_updates):  # forward model on the learner's own transitions
            i = sample(n)
            loss = F.mse_loss(model(buffer["s"][i], buffer["a"][i]), buffer["s2"][i])
            opts["model"].zero_grad(set_to_none=True)
            loss.backward()
            opts["model"].step()
        stats["model_loss"] = float(loss.detach())
        for _ in range(mgail.disc_updates):  # D: expert pairs against the learner's pairs
            i, j = sample(n), torch.randint(len(s_e), (n,), generator=generator)
            loss, _ = discriminator_loss(disc, (s_e[j], a_e[j]), (buffer["s"][i], buffer["a"][i]),
                                         mgail.disc_entropy)
            opts["disc"].zero_grad(set_to_none=True)
            loss.backward()
            opts["disc"].step()
        stats["disc_loss"] = float(loss.detach())
        for _ in range(mgail.policy_updates):  # end to end through f and D, from real states
            noise = torch.randn(mgail.horizon, n, spec.act_dim, generator=generator)
            stats["policy_objective"] = policy_step(policy, model, disc, opts["policy"],
                                                    buffer["s"][sample(n)], noise, mgail.gamma)
        counters["updates"] += mgail.policy_updates
        counters["iteration"] += 1
        if ctx.eval_due(counters["interactions"] - collected, counters["interactions"]) or \
                counters["iteration"] == mgail.iterations:
            log_row()
        if counters["iteration"] % mgail.checkpoint_every_iters == 0:
            ctx.checkpoint({**{k: v.state_dict() for k, v in nets.items()},
                            **{f"{k}_opt": v.state_dict() for k, v in opts.items()},
                            "buffer": {k: v[:fill["size"]].clone() for k, v in buffer.items()}, "fill": dict(fill),
                            "counters": dict(counters), "stats": dict(stats), "rng": streams.capture()})
    env.close()
    ctx.save_policy({"policy": acting.state_dict(), "net": policy.state_dict(), "obs_mean": mean, "obs_std": std})
    ctx.finish()


def load_policy(run_dir: Path, settings: RunSettings[MgailSettings]):
    """obs -> mean action of the run's final policy (``policy.pt``), as evaluation acts."""
    mgail, spec = settings.method, get_task(settings.task)
    saved = torch.load(run_dir / "policy.pt", weights_only=False)
    policy = GaussianPolicy(spec.obs_dim, spec.act_dim, mgail.policy_hidden, spec.action_low,
                            spec.action_high, mgail.init_log_std)
    acting = MeanAction(policy, saved["obs_mean"], saved["obs_std"])
    acting.load_state_dict(saved["policy"])
    return module_actor(acting.eval())
