"""DAC (Kostrikov et al., ICLR 2019), beyond the paper: Discriminator-Actor-Critic on stable-baselines3's TD3.

TD3 is composed, not rewritten; DAC's changes sit at four points:

- ``Discriminator``: D(s, a) = sigmoid(logit(s, a)), the probability that (s, a) is the expert's, a tanh
  perceptron trained by Adam on the logistic loss (expert = 1, learner = 0) plus a gradient penalty
  ``grad_penalty * (||grad_x logit(x)|| - 1)^2`` at random interpolates x of a learner and an expert batch.
- ``DiscriminatorReplayBuffer``: SB3's replay buffer, which stores 0 for the task's reward and, whenever
  it hands out a batch, puts in the *current* discriminator's reward log D - log(1 - D) = logit(s, a).
  The task's reward only reaches Monitor, for the ``true_ep_return`` column.
- Absorbing states: every observation carries one more entry, the absorbing indicator (0 for the task's
  states). A terminated episode's last transition leads to the absorbing state s_a = (0, ..., 0, 1),
  which loops to itself under the zero action; its reward logit(s_a, 0) is learned like any other,
  because the expert data holds the same absorbing pairs. Nothing is stored as done, so every target
  bootstraps; a time-limit truncation keeps its real next state (bootstrapping as usual). In s_a the
  critic ignores the action (``AbsorbingCritic``), as DAC's code zeroes the target action there.
- ``DACTD3``: every gradient step is one discriminator step, then one TD3 step; the actor's learning rate
  follows DAC's schedule (0 for the first ``actor_delay`` critic updates, halved every
  ``actor_lr_halving`` interactions).

Observations are standardised (``obs_norm``) before the indicator is appended; actions are SB3's, scaled
to [-1, 1] (the expert's too). One checkpoint file at an episode end holds the TD3 model, the replay
buffer, the discriminator and the RNG states; training episode e resets with a seed of its own, so a
resumed run repeats an uninterrupted one.
"""

from __future__ import annotations

import io
import tempfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
import torch.nn.functional as F
from stable_baselines3 import TD3
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.policies import ContinuousCritic
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.vec_env import DummyVecEnv
from stable_baselines3.td3.policies import TD3Policy
from torch import nn

from algos.core.errors import TrainingDiverged
from algos.core.tasks import get_task, make_env
from algos.data.datasets import Dataset
from algos.data.inputs import input_stats
from algos.harness.context import TRAIN_SEED_OFFSET, RunContext
from algos.harness.networks import expert_pairs, tanh_mlp

STAT_NAMES = ("disc_loss", "grad_penalty", "disc_expert_acc", "disc_gen_acc", "gen_reward_mean", "critic_loss")
EXTRA_COLUMNS = (*STAT_NAMES, "absorbing_reward", "true_ep_return")


# --- absorbing states -------------------------------------------------------------------------------

def absorbing_state(dim: int) -> np.ndarray:
    """The absorbing state of ``dim``-entry observations (indicator last): zeros, indicator 1."""
    state = np.zeros(dim, dtype=np.float32)
    state[-1] = 1.0
    return state


def with_indicator(obs: np.ndarray, mean: np.ndarray, std: np.ndarray) -> np.ndarray:
    """Raw states (..., obs_dim) -> standardised states with the indicator 0 appended, (..., obs_dim + 1)."""
    obs = ((obs - mean) / std).astype(np.float32)
    return np.concatenate([obs, np.zeros((*obs.shape[:-1], 1), np.float32)], -1)


class AbsorbingIndicator(gym.ObservationWrapper):
    """The learner's observations as ``with_indicator`` makes them."""

    def __init__(self, env: gym.Env, mean: np.ndarray, std: np.ndarray):
        super().__init__(env)
        self.mean, self.std = mean, std
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (env.observation_space.shape[0] + 1,), np.float32)

    def observation(self, obs: np.ndarray) -> np.ndarray:
        return with_indicator(obs, self.mean, self.std)


class SeededEpisodes(gym.Wrapper):
    """Training episode e resets with seed ``base_seed + e``, whatever seed the caller passes, so that a
    run resumed at an episode boundary (``first_episode``) meets the episodes an uninterrupted one meets."""

    def __init__(self, env: gym.Env, base_seed: int, first_episode: int):
        super().__init__(env)
        self.base_seed, self.next_episode = base_seed, first_episode

    def reset(self, *, seed=None, options=None):
        self.next_episode += 1
        return self.env.reset(seed=self.base_seed + self.next_episode - 1, options=options)


def make_venv(task: str, mean: np.ndarray, std: np.ndarray, base_seed: int, first_episode: int) -> DummyVecEnv:
    """One training environment: Monitor (the task's reward, for logging) inside the indicator."""
    return DummyVecEnv([lambda: AbsorbingIndicator(SeededEpisodes(Monitor(make_env(task)), base_seed,
                                                                  first_episode), mean, std)])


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


# --- the discriminator ------------------------------------------------------------------------------

class Discriminator(nn.Module):
    """tanh perceptron on x = concat(s, a), (B, obs_dim + 1 + act_dim) -> logit (B,); orthogonal weights
    (gain 1) and zero biases, as DAC's code."""

    def __init__(self, in_dim: int, hidden: list[int]):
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


# --- the generator: SB3's TD3 with DAC's buffer, critic and schedule ---------------------------------

BUFFER_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")  # SB3's, by row


class DiscriminatorReplayBuffer(ReplayBuffer):
    """SB3's replay buffer with DAC's rewards and absorbing states (one environment)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **{**kwargs, "handle_timeout_termination": False})
        if self.n_envs != 1:
            raise ValueError("DiscriminatorReplayBuffer holds the transitions of one environment")
        self.discriminator: Discriminator | None = None  # attached by ``configure``, never pickled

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


def make_generator(d: dict, venv: DummyVecEnv, seed: int, buffer_size: int) -> DACTD3:
    """SB3's TD3 with the ``dac`` section's settings (one gradient step per ``train_freq`` step). Its
    Adams, like the discriminator's, are torch's fused kernel: the same update, and on Hopper 1.15x the
    interactions per CPU second of the per-tensor loop (docs/dac.md)."""
    act_dim = venv.action_space.shape[0]
    return DACTD3(AbsorbingTD3Policy, venv, learning_rate=d["critic_lr"], buffer_size=buffer_size,
                  learning_starts=d["learning_starts"], batch_size=d["batch_size"], tau=d["tau"], gamma=d["gamma"],
                  train_freq=1, gradient_steps=d["updates_per_step"],
                  action_noise=NormalActionNoise(np.zeros(act_dim), np.full(act_dim, d["exploration_noise"])),
                  replay_buffer_class=DiscriminatorReplayBuffer, policy_delay=d["policy_delay"],
                  target_policy_noise=d["target_noise"], target_noise_clip=d["target_noise_clip"],
                  policy_kwargs={"net_arch": d["policy_hidden"], "optimizer_kwargs": {"fused": True}},
                  seed=seed, device="cpu")


def configure(model: DACTD3, d: dict, trainer: DiscriminatorTrainer) -> None:
    """Attach what a saved model does not hold: the discriminator, DAC's schedule, a silent logger."""
    model.discriminator_trainer = trainer
    model.replay_buffer.discriminator = trainer.discriminator
    model.actor_lr, model.critic_lr = d["actor_lr"], d["critic_lr"]
    model.actor_delay, model.actor_lr_halving = d["actor_delay"], d["actor_lr_halving"]
    model.set_logger(Logger(folder=None, output_formats=[]))


class CheckpointAtEpisodeEnds(BaseCallback):
    """Calls ``save()`` when a step begins after an episode's end (its transitions stored and trained on,
    the environment reset), once ``every`` interactions have passed since interaction ``last``."""

    def __init__(self, save, every: int, last: int):
        super().__init__()
        self.save, self.every, self.last, self.episode_ended = save, every, last, False

    def _on_step(self) -> bool:
        self.episode_ended = bool(self.locals["dones"][0])
        return True

    def _on_rollout_start(self) -> None:
        if self.episode_ended and self.model.num_timesteps - self.last >= self.every:
            self.save()
            self.last = self.model.num_timesteps


def generator_actor(policy: TD3Policy, mean: np.ndarray, std: np.ndarray):
    """obs (obs_dim,) -> the actor's deterministic action (act_dim,) in the task's bounds."""

    def act(obs: np.ndarray) -> np.ndarray:
        return policy.predict(with_indicator(obs, mean, std), deterministic=True)[0]

    return act


def checkpoint_state(model: DACTD3, trainer: DiscriminatorTrainer) -> dict:
    """A checkpoint's content (one file): the TD3 model (SB3's ``save``) and replay buffer (SB3's
    ``save_replay_buffer``) as bytes, the discriminator and the generators (the run context adds the
    log rows and the clock)."""
    with tempfile.TemporaryDirectory() as tmp:
        zip_path, buffer_path = Path(tmp) / "td3.zip", Path(tmp) / "replay.pkl"
        model.save(zip_path)
        model.save_replay_buffer(buffer_path)
        state = {"model": zip_path.read_bytes(), "replay_buffer": buffer_path.read_bytes()}
    state.update(episodes=model._episode_num, trainer=trainer.state_dict(), torch_rng=torch.get_rng_state(),
                 np_rng=np.random.get_state(), action_space_rng=model.action_space.np_random.bit_generator.state)
    return state


def load_checkpoint(state: dict, venv: DummyVecEnv, trainer: DiscriminatorTrainer) -> DACTD3:
    """The model of a checkpoint ``state`` on ``venv``, with its replay buffer; the discriminator and the
    generators as they were."""
    model = DACTD3.load(io.BytesIO(state["model"]), env=venv, device="cpu")  # reseeds the generators ...
    model.load_replay_buffer(io.BytesIO(state["replay_buffer"]))
    trainer.load_state_dict(state["trainer"])
    torch.set_rng_state(state["torch_rng"])  # ... so that theirs are put back afterwards
    np.random.set_state(state["np_rng"])
    model.action_space.np_random.bit_generator.state = state["action_space_rng"]
    return model


def train(cfg: dict, run_dir: Path, dataset: Dataset, performance: dict) -> None:
    """Train DAC for ``cfg`` into ``run_dir``, resuming from its checkpoint if there is one."""
    d, task, seed = cfg["dac"], cfg["task"], cfg["seed"]
    spec, total = get_task(task), d["max_interactions"]
    mean, std = input_stats(d["obs_norm"], dataset, cfg["episode_constant"])
    expert = expert_data(dataset, d["expert_subsample"], mean, std, spec.action_low, spec.action_high)
    torch.manual_seed(seed)
    trainer = DiscriminatorTrainer(Discriminator(spec.obs_dim + 1 + spec.act_dim, d["disc_hidden"]), d["disc_lr"],
                                   expert, d["batch_size"], d["grad_penalty"], spec.obs_dim, spec.act_dim)
    base_seed = seed * 1_000_000 + TRAIN_SEED_OFFSET
    ctx = RunContext(cfg, run_dir, performance, EXTRA_COLUMNS)
    state = ctx.restore()
    if state:
        model = load_checkpoint(state, make_venv(task, mean, std, base_seed, state["episodes"]), trainer)
    else:
        # room for the interactions and one absorbing transition per terminated episode
        model = make_generator(d, make_venv(task, mean, std, base_seed, 0), seed, min(d["buffer_size"], 2 * total))
    configure(model, d, trainer)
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
    callback = CheckpointAtEpisodeEnds(checkpoint, d["checkpoint_every"], model.num_timesteps)
    while model.num_timesteps < total:
        model.learn(ctx.next_eval(model.num_timesteps, total) - model.num_timesteps, callback=callback,
                    log_interval=None, reset_num_timesteps=False)
        log_row()
    torch.save({"actor": model.policy.actor.state_dict(), "obs_mean": mean, "obs_std": std,
                "hidden": d["policy_hidden"]}, run_dir / "policy.pt")  # the actor alone acts
    ctx.finish()


def load_policy(run_dir: Path, cfg: dict):
    """obs -> action of the run's final actor (``policy.pt``), as evaluation acts."""
    saved, spec = torch.load(run_dir / "policy.pt", weights_only=False), get_task(cfg["task"])
    obs_space = gym.spaces.Box(-np.inf, np.inf, (spec.obs_dim + 1,), np.float32)
    act_space = gym.spaces.Box(spec.action_low, spec.action_high, dtype=np.float32)
    policy = AbsorbingTD3Policy(obs_space, act_space, lambda _: 0.0, net_arch=saved["hidden"])
    policy.actor.load_state_dict(saved["actor"])
    return generator_actor(policy.eval(), saved["obs_mean"], saved["obs_std"])
