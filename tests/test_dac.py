"""DAC: the reward the critic trains on, the gradient penalty, absorbing states, determinism and resume."""

import importlib.util
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch

from algos.core.config import run_config, validate_preset
from algos.core.errors import ConfigError
from algos.core.settings import build_section
from algos.core.tasks import get_task
from algos.data.datasets import Dataset, Trajectory
from algos.harness.context import TIMING_COLUMNS
from algos.methods.dac import (DACTD3, DacSettings, Discriminator, DiscriminatorReplayBuffer, DiscriminatorTrainer,
                               absorbing_state, checkpoint_state, configure, discriminator_loss, expert_data,
                               gradient_penalty, make_generator, make_venv)
from algos.run import evaluate_run, run

TOOLS = Path(__file__).resolve().parents[1] / "tools"


def _smoke_model(task: str, learning_starts: int) -> DACTD3:
    """A smoke-sized DAC generator on ``task`` with a random expert set, ready to ``learn``."""
    section = {**run_config("smoke", "dac", task, 4, 0)["dac"], "learning_starts": learning_starts}
    dac = build_section(DacSettings, section, "dac")
    spec = get_task(task)
    mean, std = np.zeros(spec.obs_dim), np.ones(spec.obs_dim)
    torch.manual_seed(0)
    in_dim = spec.obs_dim + 1 + spec.act_dim
    trainer = DiscriminatorTrainer(Discriminator(in_dim, dac.disc_hidden), dac.disc_lr,
                                   (torch.randn(50, in_dim), torch.ones(50)), dac.batch_size, dac.grad_penalty,
                                   spec.obs_dim, spec.act_dim)
    model = make_generator(dac, make_venv(task, mean, std, base_seed=0, first_episode=0), 0, buffer_size=2000)
    configure(model, dac, trainer)
    return model


def test_critic_trains_on_the_current_discriminators_log_d_minus_log_1_minus_d(monkeypatch):
    model = _smoke_model("hopper", learning_starts=50)
    buffer, disc = model.replay_buffer, model.discriminator_trainer.discriminator
    seen, original = [], DiscriminatorReplayBuffer.sample

    def recording_sample(self, batch_size, env=None):
        samples = original(self, batch_size, env)
        with torch.no_grad():  # D of the discriminator as it is now, in float64
            d = torch.sigmoid(disc(torch.cat([samples.observations, samples.actions], -1)).double())
        seen.append((samples.rewards.squeeze(-1).double(), torch.log(d) - torch.log(1 - d),
                     disc.net[0].weight.detach().clone()))
        return samples

    monkeypatch.setattr(DiscriminatorReplayBuffer, "sample", recording_sample)
    model.learn(150, log_interval=None)
    assert len(seen) == 100  # one TD3 step per interaction after the 50 random ones
    for rewards, expected, _ in seen:
        torch.testing.assert_close(rewards, expected, rtol=1e-5, atol=1e-5)
    assert not torch.equal(seen[0][2], seen[-1][2])  # the discriminator moved, so "current" matters
    # the task's reward was earned (Monitor) but never stored or handed out
    assert sum(e["r"] for e in model.ep_info_buffer) > 10
    assert not buffer.rewards[:buffer.size()].any()


def test_gradient_penalty_is_its_formula():
    torch.manual_seed(1)
    disc = Discriminator(5, [7]).double()
    learner, expert, alpha = torch.randn(6, 5).double(), torch.randn(6, 5).double(), torch.rand(6, 1).double()
    penalty = gradient_penalty(disc, learner, expert, alpha)
    # by hand: logit = w2 . tanh(W1 x + b1) + b2, so grad_x logit = W1^T (w2 * (1 - tanh^2))
    w1, b1, w2 = disc.net[0].weight.detach(), disc.net[0].bias.detach(), disc.net[2].weight.detach()[0]
    x = alpha * learner + (1 - alpha) * expert
    h = torch.tanh(x @ w1.T + b1)
    grad = (w2 * (1 - h ** 2)) @ w1
    torch.testing.assert_close(penalty, ((grad.norm(dim=1) - 1) ** 2).mean())
    penalty.backward()  # it trains the discriminator (the graph is kept)
    assert disc.net[0].weight.grad.abs().sum() > 0
    # and the loss holds it with its coefficient
    weight = torch.ones(6).double()
    loss, stats = discriminator_loss(disc, learner, expert, weight, alpha, 10.0)
    loss0, _ = discriminator_loss(disc, learner, expert, weight, alpha, 0.0)
    assert float((loss - loss0).detach()) == pytest.approx(10 * stats["grad_penalty"], rel=1e-9)
    assert stats["grad_penalty"] == pytest.approx(float(penalty.detach()), rel=1e-9)


def _info(truncated: bool) -> list[dict]:
    return [{"TimeLimit.truncated": truncated}]


def test_absorbing_transition_after_termination_only_in_the_learners_buffer():
    import gymnasium as gym

    buffer = DiscriminatorReplayBuffer(10, gym.spaces.Box(-np.inf, np.inf, (4,), np.float32),
                                       gym.spaces.Box(-1, 1, (2,), np.float32), device="cpu")
    s, s2, a = np.array([[1, 2, 3, 0]], np.float32), np.array([[4, 5, 6, 0]], np.float32), np.ones((1, 2))
    buffer.add(s, s2, a, np.array([7.0]), np.array([False]), _info(False))  # mid-episode
    buffer.add(s, s2, a, np.array([7.0]), np.array([True]), _info(True))  # time limit: bootstraps from s2
    buffer.add(s, s2, a, np.array([7.0]), np.array([True]), _info(False))  # terminated
    assert buffer.size() == 4
    s_a = absorbing_state(4)
    np.testing.assert_array_equal(buffer.next_observations[:4, 0], [s2[0], s2[0], s_a, s_a])
    np.testing.assert_array_equal(buffer.observations[3, 0], s_a)
    np.testing.assert_array_equal(buffer.actions[3, 0], [0, 0])
    assert not buffer.dones[:4].any() and not buffer.rewards[:4].any()


def _filled_buffer(capacity: int, added: int) -> DiscriminatorReplayBuffer:
    import gymnasium as gym

    buffer = DiscriminatorReplayBuffer(capacity, gym.spaces.Box(-np.inf, np.inf, (4,), np.float32),
                                       gym.spaces.Box(-1, 1, (2,), np.float32), device="cpu")
    for i in range(added):
        s = np.full((1, 4), i, np.float32)
        buffer.add(s, s + 1, np.full((1, 2), 0.5), np.array([0.0]), np.array([False]), _info(False))
    return buffer


@pytest.mark.parametrize("added", [3, 12])  # part-filled, and wrapped around (full)
def test_the_buffer_unpickles_to_the_same_buffer(added):
    import pickle

    buffer = _filled_buffer(10, added)
    again = pickle.loads(pickle.dumps(buffer))
    assert (again.pos, again.full, again.buffer_size) == (buffer.pos, buffer.full, 10)
    for name in ("observations", "next_observations", "actions", "rewards", "dones", "timeouts"):
        np.testing.assert_array_equal(getattr(again, name), getattr(buffer, name))


def test_the_buffer_pickles_its_filled_rows_only():
    """A checkpoint holds SB3's pickled buffer: its filled rows only, not the buffer_size rows its arrays
    hold from the start (DAC's 1M rows of Humanoid's 349 inputs: 2.8 GB from the first checkpoint on)."""
    import pickle

    small, large = (len(pickle.dumps(_filled_buffer(capacity, 3))) for capacity in (10, 100_000))
    assert large - small < 100  # the whole arrays would add 100,000 x 13 float32s (5.2 MB)


def test_absorbing_pairs_for_terminated_expert_trajectories_only():
    def trajectory(length, terminated):
        return Trajectory(np.arange((length + 1) * 3, dtype=np.float32).reshape(length + 1, 3),
                          np.full((length, 2), 0.5, np.float32), np.zeros(length), terminated, not terminated)

    dataset = Dataset("hopper", (trajectory(40, True), trajectory(40, False)), {})
    inputs, weights = expert_data(dataset, 20, np.zeros(3), np.ones(3), -np.ones(2), np.ones(2))
    assert inputs.shape == (2 * 2 + 1, 3 + 1 + 2)  # 2 of 40 pairs per trajectory, one absorbing pair
    assert inputs[:4, 3].eq(0).all() and inputs[:4, 4:].eq(0.5).all()
    torch.testing.assert_close(inputs[4], torch.tensor([0, 0, 0, 1, 0, 0], dtype=torch.float32))
    torch.testing.assert_close(weights, torch.tensor([1, 1, 1, 1, 1 / 20]))


@pytest.mark.parametrize("task, falls", [("hopper", True), ("reacher", False)])
def test_absorbing_states_follow_gymnasiums_terminations_not_its_time_limits(task, falls):
    model = _smoke_model(task, learning_starts=10_000)  # uniform random actions: Hopper falls, Reacher never
    model.learn(300, log_interval=None)
    buf, episodes = model.replay_buffer, model._episode_num
    flags = buf.observations[:buf.size(), 0, -1]
    next_flags = buf.next_observations[:buf.size(), 0, -1]
    absorbing = int(flags.sum())
    assert buf.size() == 300 + absorbing
    if falls:
        assert absorbing == episodes > 0  # one absorbing transition per (terminated) episode
        assert (np.flatnonzero(next_flags) == np.sort(np.r_[np.flatnonzero(flags), np.flatnonzero(flags) - 1])).all()
    else:
        assert episodes == 6 and absorbing == 0 and not next_flags.any()  # 50-step episodes, truncated


SMOKE = ["dac.max_interactions=400", "common.eval_every=100"]


def _log(path):
    return pd.read_csv(path / "log.csv").drop(columns=list(TIMING_COLUMNS))


def test_same_seed_same_log_and_kill_and_resume_repeats_it(experts_root, tmp_path, monkeypatch):
    a = run("dac", "hopper", 4, 0, "smoke", tmp_path / "a", overrides=SMOKE, experts_root=experts_root)
    log = pd.read_csv(a / "log.csv")
    assert log["interactions"].tolist() == [0, 100, 200, 300, 400]
    assert log["updates"].tolist() == [0, 0, 100, 200, 300]  # learning starts after 100 random actions
    assert log.loc[2:, "disc_loss"].notna().all() and not (a / "checkpoint.pt").exists()
    b = run("dac", "hopper", 4, 0, "smoke", tmp_path / "b", overrides=SMOKE, experts_root=experts_root)
    pd.testing.assert_frame_equal(_log(a), _log(b))

    original, calls = DACTD3.train, {"n": 0}

    def dying_train(self, gradient_steps, batch_size=100):
        calls["n"] += 1
        if calls["n"] == 250:
            raise KeyboardInterrupt
        return original(self, gradient_steps, batch_size)

    monkeypatch.setattr(DACTD3, "train", dying_train)
    with pytest.raises(KeyboardInterrupt):
        run("dac", "hopper", 4, 0, "smoke", tmp_path / "k", overrides=SMOKE, experts_root=experts_root)
    assert (tmp_path / "k" / "checkpoint.pt").exists() and not (tmp_path / "k" / "log.csv").exists()
    monkeypatch.setattr(DACTD3, "train", original)
    run("dac", "hopper", 4, 0, "smoke", tmp_path / "k", overrides=SMOKE, experts_root=experts_root)
    pd.testing.assert_frame_equal(_log(a), _log(tmp_path / "k"))
    assert not (tmp_path / "k" / "checkpoint.pt").exists()
    replay = evaluate_run(a)  # the saved actor acts as the last row's evaluation did
    assert replay["return_mean"] == pytest.approx(replay["logged_return_mean"])


@pytest.mark.parametrize("override, message", [
    ("dac.grad_penalty=-1", "dac.grad_penalty"), ("dac.batch_size=0", "dac.batch_size"),
    ("dac.gamma=1.5", "dac.gamma"), ("dac.obs_norm=zscore", "dac.obs_norm"),
    ("dac.disc_hidden=[]", "dac.disc_hidden"), ("dac.colour=1", "unknown key 'colour'"),
])
def test_bad_dac_config_is_refused(override, message):
    with pytest.raises(ConfigError, match=message):
        run_config("dac", "dac", "hopper", 4, 0, [override])


def test_a_preset_listing_dac_needs_its_section():
    from algos.core.config import load_preset

    preset = {k: v for k, v in load_preset("dac").items() if k != "dac"}
    with pytest.raises(ConfigError, match="dac: missing"):
        validate_preset(preset, "test")


def test_the_saturation_probe_reads_the_checkpoints_actor_and_leaves_absorbing_states_out():
    """tools/dac_actor_saturation.py: its actor outputs from a checkpoint's bytes are SB3's actor's
    before the tanh, on the buffer's states of the task (absorbing ones dropped)."""
    spec = importlib.util.spec_from_file_location("dac_actor_saturation", TOOLS / "dac_actor_saturation.py")
    probe = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(probe)
    model = _smoke_model("hopper", learning_starts=50)
    model.learn(300)  # Hopper falls under random actions: the buffer holds absorbing states
    state = checkpoint_state(model, model.discriminator_trainer)
    buffer = model.replay_buffer.observations[:model.replay_buffer.pos, 0]
    assert (buffer[:, -1] == 1).any()
    obs = probe.latest_states(state, recent=10_000)
    np.testing.assert_array_equal(obs, buffer[buffer[:, -1] == 0])
    with torch.no_grad():
        expected = model.policy.actor.mu[:-1](torch.as_tensor(obs))  # mu ends with its tanh
    torch.testing.assert_close(probe.actor_outputs(state, obs), expected)
