"""The DPIG trainer: Eq. (9)-(11), the variants, the run directory, determinism, resume and faults."""

import copy
import hashlib
import shutil
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
import torch.nn.functional as F
import yaml

from algos.core.config import run_config
from algos.core.errors import ConfigError
from algos.core.errors import TrainingDiverged
from algos.data.datasets import sample_dataset
from algos.data.inputs import standardisation
from algos.harness.context import TIMING_COLUMNS
from algos.harness.networks import mlp
from algos.harness.run import run, run_batch
from algos.methods.dpig import DPIG, Member, MemberRun, StackedMLP

TINY = {"policy_hidden": [8, 8], "reward_hidden": [16, 16], "screening_hidden": [16, 16],
        "leaky_slope": 0.01, "lr": 1e-3, "rms_decay": 0.99, "rms_eps": 1e-10, "batch_size": 16,
        "buffer_size": 1000, "ssf_eps": 1e-2, "action_noise": 0.0, "obs_norm": "none",
        "episodes": 2000, "max_interactions": None, "checkpoint_every": 100}


def make_agent(algo="ours", seed=0, members=None, **cfg):
    """A DPIG batch (one ``algo``/``seed`` member unless ``members`` are given) on synthetic Hopper
    data, the same whatever the seeds: expert states shifted by +2, and 100 learner states in each
    member's buffer with its own policy's actions."""
    rng = np.random.default_rng(0)
    expert_s = rng.normal(size=(200, 11)).astype(np.float32) + 2.0
    expert_a = np.tanh(rng.normal(size=(200, 3))).astype(np.float32)
    members = members or [Member(algo, seed, cfg.get("obs_norm", "none"))]
    agent = DPIG({**TINY, **cfg}, members, "hopper", expert_s, expert_a, 1000, torch.device("cpu"),
                 stats=[standardisation(m.obs_norm, expert_s) for m in members])
    for s in rng.normal(size=(100, 11)).astype(np.float32):  # learner states far from the expert's
        agent.buffer.add(*agent.act(np.stack([s] * len(members))))
    return agent


VARIANTS = [Member("ours", 0, "none"), Member("ours_nossf", 1, "expert"), Member("ours_int", 2, "none")]


def test_policy_gradient_equals_eq11():
    """The applied policy step equals the gradient of an explicit -mean v(s) log R(s, mu(s))."""
    agent = make_agent("ours")
    ref = copy.deepcopy(agent)
    start = agent.generators[0].get_state()
    agent.update()
    # R and V step first (tested on their own); take the updated nets, then replay the draws.
    ref.reward_net.load_state_dict(agent.reward_net.state_dict())
    ref.screening_net.load_state_dict(agent.screening_net.state_dict())
    gen, n, size = torch.Generator().set_state(start), TINY["batch_size"], agent.buffer.sizes[0]
    torch.randint(200, (n,), generator=gen)
    torch.randint(size, (n,), generator=gen)
    s_k = ref.buffer.states[:, torch.randint(size, (n,), generator=gen)]
    with torch.no_grad():
        v = 1.0 / (-torch.log(torch.sigmoid(ref.screening_net(s_k)).squeeze(-1)) + TINY["ssf_eps"])
    R = torch.sigmoid(ref.reward_net(torch.cat([s_k, ref.policy(s_k)], 2))).squeeze(-1)
    objective = (v * torch.log(R)).mean()  # K_mu, Eq. (11)
    params = list(ref.policy.parameters())
    for p, g in zip(params, torch.autograd.grad(-objective, params)):
        p.grad = g
    ref.policy_opt.step()
    for a, b in zip(agent.policy.parameters(), ref.policy.parameters()):
        torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-7)


def test_dpig_gradient_matches_finite_differences():
    """Algorithm 1, line 18 (chain rule through grad_a log R) against central differences, float64."""
    agent = make_agent("ours")
    for net in (agent.policy, agent.reward_net, agent.screening_net):
        net.double()
    s_k = agent.buffer.states[:, :8].double()
    v = agent.ssf_weight(s_k)

    def objective():
        a = agent.policy(s_k)
        return (v * -F.softplus(-agent.reward_net(torch.cat([s_k, a], 2)).squeeze(-1))).mean()

    a = agent.policy(s_k).detach().requires_grad_(True)
    log_r = -F.softplus(-agent.reward_net(torch.cat([s_k, a], 2)).squeeze(-1))
    (grad_a,) = torch.autograd.grad(log_r.sum(), a)
    weight = agent.policy.net.params[-2]  # the last layer's weight, (1, act_dim, hidden)
    chain = torch.autograd.grad((agent.policy(s_k) * (v[..., None] * grad_a)).sum() / s_k.shape[1], weight)[0]
    h, fd = 1e-6, torch.zeros_like(weight)
    with torch.no_grad():
        for idx in np.ndindex(*weight.shape):
            weight[idx] += h
            up = objective()
            weight[idx] -= 2 * h
            down = objective()
            weight[idx] += h
            fd[idx] = (up - down) / (2 * h)
    assert fd.abs().max() > 1e-4
    torch.testing.assert_close(chain, fd, rtol=1e-5, atol=1e-9)


@pytest.mark.parametrize("slope", [0.0, 0.01, 0.2])
def test_hand_written_passes_equal_autograd(slope):
    """The stacked hand-written passes give each member the weight and input gradients autograd
    gives its own ``mlp``, and overwrite old .grad."""
    torch.manual_seed(0)
    nets = [mlp(7, [32, 16], 1, slope).double() for _ in range(2)]
    x, grad_logit = torch.randn(2, 40, 7, dtype=torch.float64), torch.randn(2, 40, 1, dtype=torch.float64)
    expected, expected_x = [], []
    for k, net in enumerate(nets):
        x_ref = x[k].clone().requires_grad_(True)
        (net(x_ref) * grad_logit[k]).sum().backward()
        expected.append([p.grad.clone() for p in net.parameters()])
        expected_x.append(x_ref.grad[:, 4:])
    stacked = StackedMLP(nets, slope)
    for p in stacked.parameters():
        p.grad = torch.full_like(p, 3.0)  # backward must overwrite, not add
    outputs = stacked.logit_forward(x)
    torch.testing.assert_close(outputs[-1], torch.stack([net(x[k]) for k, net in enumerate(nets)]).detach())
    torch.testing.assert_close(stacked(x), outputs[-1])
    grad_x = stacked.logit_backward(grad_logit, outputs, input_cols=slice(4, None))
    for k in range(2):
        for p, q in zip(stacked.member(k).parameters(), nets[k].parameters()):  # a member's own mlp
            torch.testing.assert_close(p, q, rtol=0, atol=0)
        for p, g in zip(stacked.parameters(), expected[k]):
            torch.testing.assert_close(p.grad[k].reshape(g.shape), g)
        torch.testing.assert_close(grad_x[k], expected_x[k])
    saved = [p.grad.clone() for p in stacked.parameters()]
    stacked.logit_backward(grad_logit, stacked.logit_forward(x), weight_grads=False)  # the policy step's pass
    for p, g in zip(stacked.parameters(), saved):
        torch.testing.assert_close(p.grad, g, rtol=0, atol=0)
    clone = copy.deepcopy(stacked)  # a deepcopy drops .grad; the gradients must still be written
    clone.logit_backward(grad_logit, clone.logit_forward(x))
    for p, g in zip(clone.parameters(), saved):
        torch.testing.assert_close(p.grad, g)


def test_ssf_weight_formula_and_variants():
    """v = 1 / (-log V + eps) for the batch's Ours member, 1 for its Ours\\SSF and Ours\\int members."""
    agent = make_agent(members=VARIANTS)
    s = agent.buffer.states[:, :10]
    V = torch.sigmoid(agent.screening_net.member(0)(s[0])).squeeze(-1)
    v = agent.ssf_weight(s)
    torch.testing.assert_close(v[0], 1 / (-torch.log(V) + 1e-2))
    torch.testing.assert_close(v[1:], torch.ones(2, 10))
    assert not v.requires_grad


def test_ours_int_draws_policy_states_only_from_expert_buffer(monkeypatch):
    agent = make_agent(members=VARIANTS)
    seen = []
    original = agent.policy_states
    monkeypatch.setattr(agent, "policy_states", lambda i_k: seen.append(original(i_k)) or seen[-1])
    for _ in range(5):
        agent.update()
    assert len(seen) == 5
    for k, member in enumerate(VARIANTS):
        expert_rows = {tuple(r) for r in agent.expert_states[k].tolist()}
        from_expert = [tuple(r) in expert_rows for batch in seen for r in batch[k].tolist()]
        assert all(from_expert) if member.algo == "ours_int" else not any(from_expert), member


def test_policy_step_leaves_reward_and_screening_nets_alone(monkeypatch):
    """After R's and V's steps, the policy step adds no gradient and no change to R or V."""
    agent = make_agent(members=VARIANTS)
    at_step = {}
    for name, opt in (("reward_net", agent.reward_opt), ("screening_net", agent.screening_opt)):
        original = opt.step

        def recording_step(name=name, original=original):
            original()
            net = getattr(agent, name)
            at_step[name] = [(p.detach().clone(), p.grad.clone()) for p in net.parameters()]

        monkeypatch.setattr(opt, "step", recording_step)
    agent.update()
    for name, saved in at_step.items():
        for p, (value, grad) in zip(getattr(agent, name).parameters(), saved):
            torch.testing.assert_close(p.grad, grad, rtol=0, atol=0)
            torch.testing.assert_close(p.detach(), value, rtol=0, atol=0)


@pytest.mark.parametrize("settings", [{}, {"optimizer": "rmsprop_tf"}, {"reward_grad_penalty": 10.0}],
                         ids=["rmsprop", "rmsprop_tf", "grad_penalty"])
def test_a_batch_equals_its_runs_one_at_a_time(settings):
    """Members of different seeds, variants and obs_norm, trained as one batch, end where each
    trained alone ends: all parameters within 1e-5 after 200 updates, in float32 (the batched and the
    single products differ in the last bits at most; 5e-7 here), and the same losses."""
    batch = make_agent(members=VARIANTS, **settings)
    singles = [make_agent(m.algo, m.seed, obs_norm=m.obs_norm, **settings) for m in VARIANTS]
    for _ in range(200):
        stats = batch.update()
        single_stats = torch.cat([single.update() for single in singles])
    torch.testing.assert_close(stats, single_stats, rtol=1e-4, atol=1e-6)
    for k, single in enumerate(singles):
        for name in ("policy", "reward_net", "screening_net"):
            for a, b in zip(getattr(batch, name).parameters(), getattr(single, name).parameters()):
                torch.testing.assert_close(a[k], b[0], rtol=0, atol=1e-5)
    assert not torch.allclose(batch.policy.net.params[0][0], batch.policy.net.params[0][1])  # members differ


def _separable_losses(algo="ours", steps=300):
    agent = make_agent(algo, lr=1e-3)
    first = agent.update()[0]
    for _ in range(steps):
        last = agent.update()[0]
    return first, last


def test_reward_and_screening_losses_fall_on_separable_data():
    first, last = _separable_losses()
    assert last[0] < 0.2 * first[0]  # -K_r: expert states are shifted by +2, learner's are not
    assert last[1] < 0.2 * first[1]  # -K_v


def _run(experts_root, tmp_path, name, algo="ours", seed=0, extra=()):
    return run(algo, "reacher", 4, seed, "smoke", tmp_path / name, overrides=["dpig.max_interactions=300",
               "dpig.checkpoint_every=50", "common.eval_every=100", *extra], experts_root=experts_root)


def _log(path):
    return pd.read_csv(path / "log.csv").drop(columns=list(TIMING_COLUMNS))


def test_run_directory_and_log_columns(experts_root, tmp_path):
    out = _run(experts_root, tmp_path, "a")
    assert {p.name for p in out.iterdir()} == {"config.yaml", "log.csv", "policy.pt", "policy_avg.pt"}
    log = pd.read_csv(out / "log.csv")
    assert list(log.columns[:10]) == ["interactions", "episodes", "updates", "cpu_time_s", "wall_time_s",
                                      "return_mean", "return_std", "prr", "return_mean_avg", "prr_avg"]
    assert {"reward_loss", "screening_loss", "policy_loss", "v_mean"} <= set(log.columns)
    assert log["interactions"].tolist() == [0, 100, 200, 300]
    assert (log["updates"] == log["interactions"]).all()
    assert log["episodes"].tolist() == [0, 2, 4, 6]  # Reacher episodes are 50 steps
    assert log["cpu_time_s"].is_monotonic_increasing


def test_a_run_ends_at_m_episodes_or_at_its_cap_and_its_log_says_which(experts_root, tmp_path):
    """Reacher's episodes are 50 steps: M = 3 episodes ends a run at 150 interactions, before a cap of
    300; a cap of 120 ends one before its 3 episodes. Only the last row names the end."""
    by_episodes = pd.read_csv(_run(experts_root, tmp_path, "m", extra=["dpig.episodes=3"]) / "log.csv")
    assert by_episodes[["interactions", "episodes"]].iloc[-1].tolist() == [150, 3]
    assert by_episodes["ended_by"].fillna("").tolist() == ["", "", "episodes"]
    by_cap = pd.read_csv(_run(experts_root, tmp_path, "cap", extra=["dpig.episodes=3", "dpig.max_interactions=120"])
                         / "log.csv")
    assert by_cap[["interactions", "episodes"]].iloc[-1].tolist() == [120, 2]
    assert by_cap["ended_by"].fillna("").tolist() == ["", "", "max_interactions"]


def _flushes_denormals() -> bool:
    return (torch.tensor([1e-39]) * 1.0).item() == 0.0  # 1e-39 is below float32's smallest normal


@pytest.mark.parametrize("flush", [True, False])
def test_training_and_evaluation_use_the_run_float_mode(experts_root, tmp_path, monkeypatch, flush):
    import algos.harness.run
    import algos.methods.dpig
    from algos.data.experts import Episode

    out = _run(experts_root, tmp_path, "a", extra=[f"common.flush_denormal={str(flush).lower()}"])
    assert yaml.safe_load((out / "config.yaml").read_text())["flush_denormal"] is flush
    seen = []
    monkeypatch.setattr(algos.methods.dpig, "train_batch", lambda *args: seen.append(_flushes_denormals()))
    _run(experts_root, tmp_path, "b", extra=[f"common.flush_denormal={str(flush).lower()}"])
    monkeypatch.setattr(algos.methods.dpig, "rollout_stacked",
                        lambda *args: seen.append(_flushes_denormals()) or [[Episode(0.0, 1, False, 0.0)]])
    algos.harness.run.evaluate_run(out)
    assert seen == [flush, flush] and not _flushes_denormals()


def test_same_seed_gives_identical_log(experts_root, tmp_path):
    a, b = _run(experts_root, tmp_path, "a"), _run(experts_root, tmp_path, "b")
    pd.testing.assert_frame_equal(_log(a), _log(b))
    c = _run(experts_root, tmp_path, "c", seed=1)
    assert not _log(a)["return_mean"].equals(_log(c)["return_mean"])


def _killed_at_update(monkeypatch, update: int, train) -> None:
    """Run ``train()`` until it is stopped (KeyboardInterrupt, as a kill) at its ``update``-th update."""
    calls, original = {"n": 0}, DPIG.update

    def dying_update(self):
        calls["n"] += 1
        if calls["n"] == update:
            raise KeyboardInterrupt
        return original(self)

    monkeypatch.setattr(DPIG, "update", dying_update)
    with pytest.raises(KeyboardInterrupt):
        train()
    monkeypatch.setattr(DPIG, "update", original)


def test_kill_and_resume_gives_the_same_log(experts_root, tmp_path, monkeypatch):
    whole = _run(experts_root, tmp_path, "whole", algo="ours_nossf")
    # killed after the checkpoint at 200 interactions
    _killed_at_update(monkeypatch, 230, lambda: _run(experts_root, tmp_path, "killed", algo="ours_nossf"))
    killed = tmp_path / "killed"
    assert (killed / "checkpoint.pt").exists() and not (killed / "log.csv").exists()
    (killed / "progress.csv").rename(killed / "partial_log.csv")  # the stop's committed evaluations
    _run(experts_root, tmp_path, "killed", algo="ours_nossf")
    pd.testing.assert_frame_equal(_log(whole), _log(killed))
    assert not (killed / "checkpoint.pt").exists() and not (killed / "partial_log.csv").exists()
    mtime = (killed / "log.csv").stat().st_mtime_ns
    _run(experts_root, tmp_path, "killed", algo="ours_nossf")  # a finished run rerun does nothing
    assert (killed / "log.csv").stat().st_mtime_ns == mtime


def test_nan_in_a_batch_stops_with_a_clear_error(experts_root, tmp_path, monkeypatch):
    original = DPIG.update

    def poisoned(self):
        if self.buffer.sizes[0] == 120:
            self.expert_states[:] = float("nan")
        return original(self)

    monkeypatch.setattr(DPIG, "update", poisoned)
    with pytest.raises(TrainingDiverged, match=r"non-finite reward_loss.*at interaction 120") as err:
        _run(experts_root, tmp_path, "nan")
    assert "checkpoint.pt" in str(err.value)
    assert (tmp_path / "nan" / "checkpoint.pt").exists()  # the last good checkpoint (100) is kept
    assert (tmp_path / "nan" / "progress.csv").exists()


def test_missing_inputs_and_changed_config_are_clear_errors(experts_root, tmp_path):
    from algos.core.errors import ConfigError
    from algos.core.performance import ExpertFileError

    with pytest.raises(ExpertFileError, match="performance.json is missing"):
        run("ours", "reacher", 4, 0, "smoke", tmp_path / "x", experts_root=tmp_path / "nowhere")
    _run(experts_root, tmp_path, "y", extra=["dpig.max_interactions=100"])
    (tmp_path / "y" / "log.csv").unlink()
    with pytest.raises(ConfigError, match="differing keys: \\['dpig'\\]"):
        _run(experts_root, tmp_path, "y", extra=["dpig.lr=0.5"])


def test_a_resume_under_another_rule_for_per_episode_coordinates_is_refused_only_where_it_changes_inputs(
        experts_root, tmp_path):
    """Reacher's goal is constant within each trajectory, so common.episode_constant changes its inputs
    and a resume under another value is refused; Hopper has no such coordinate, and resumes."""
    from algos.core.errors import ConfigError

    for task, refused in (("reacher", True), ("hopper", False)):
        out = run("ours", task, 4, 0, "smoke", tmp_path / task, overrides=["dpig.max_interactions=100"],
                  experts_root=experts_root)
        (out / "log.csv").unlink()
        again = lambda: run("ours", task, 4, 0, "smoke", out, experts_root=experts_root,  # noqa: E731
                            overrides=["dpig.max_interactions=100", "common.episode_constant=reset"])
        if refused:
            with pytest.raises(ConfigError, match=r"differing keys: \['episode_constant'\]"):
                again()
        else:
            again()
            assert yaml.safe_load((out / "config.yaml").read_text())["episode_constant"] == "reset"


def test_a_resume_on_another_dataset_is_refused(experts_root, tmp_path):
    """A run records its dataset's sha256; resumed after the dataset was sampled again with other bytes
    (as on another kind of CPU) it stops with an error naming the recorded hash; a config.yaml written
    before the hash was recorded resumes."""
    root = tmp_path / "experts"
    shutil.copytree(experts_root / "reacher", root / "reacher")
    demos, short = root / "reacher" / "demos.npz", ["dpig.max_interactions=100"]
    out = _run(root, tmp_path, "r", extra=short)
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    assert cfg["demos_sha256"] == hashlib.sha256(demos.read_bytes()).hexdigest()
    (out / "log.csv").unlink()
    sample_dataset("reacher", root / "reacher", demos, 25, seed=301)
    with pytest.raises(ConfigError, match=f"started on another dataset \\(demos_sha256 {cfg['demos_sha256']}\\)"):
        _run(root, tmp_path, "r", extra=short)
    del cfg["demos_sha256"]
    (out / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    _run(root, tmp_path, "r", extra=short)
    assert (out / "log.csv").is_file()


def test_run_config_records_the_variant(experts_root):
    cfg = run_config("smoke", "ours_int", "reacher", 4, 0)
    assert cfg["algo"] == "ours_int" and cfg["dpig"]["obs_norm"] == "expert"


@pytest.mark.parametrize("members", [[Member("ours", 0, "none")], [Member("ours_nossf", 0, "none")],
                                     [Member("ours_int", 0, "none")], VARIANTS], ids=["ours", "ours_nossf", "ours_int",
                                                                                     "batch_of_all_three"])
def test_fast_update_matches_the_plain_algorithm(members):
    """Each member of a batch (of one, or of all three variants) follows the literal Algorithm 1."""
    from tests.plain_dpig import plain_copy, plain_update

    fast = make_agent(members=members)
    plains = [plain_copy(fast, k) for k in range(len(members))]  # also checks the fused RMSprop
    for _ in range(20):
        fast.update()
        for plain in plains:
            plain_update(plain)
    for k, plain in enumerate(plains):
        for name in ("policy", "reward_net", "screening_net"):
            for a, b in zip(getattr(fast, name).member(k).parameters(), getattr(plain, name).parameters()):
                torch.testing.assert_close(a, b, rtol=1e-4, atol=1e-6)


def test_tf_rmsprop_follows_tensorflows_update_rule():
    """rmsprop_tf: ms starts at 1, eps inside the root; two steps written out by hand."""
    from algos.methods.dpig import TFRMSprop

    theta = torch.tensor([0.5, -1.0, 2.0], requires_grad=True)
    opt = TFRMSprop([theta], lr=0.1, alpha=0.9, eps=1e-3)
    ref, ms = theta.detach().clone(), torch.ones(3)
    for g in (torch.tensor([1.0, -2.0, 0.5]), torch.tensor([0.3, 0.0, -4.0])):
        theta.grad = g.clone()
        opt.step()
        ms = 0.9 * ms + 0.1 * g ** 2
        ref = ref - 0.1 * g / torch.sqrt(ms + 1e-3)
        torch.testing.assert_close(theta.detach(), ref)
    torch.testing.assert_close(opt.state[theta]["ms"], ms)
    # PyTorch's RMSProp (the paper preset's reading) takes a different first step
    agent_tf, agent_pt = make_agent(optimizer="rmsprop_tf"), make_agent()
    agent_tf.update(), agent_pt.update()
    a, b = agent_tf.reward_net.params[0], agent_pt.reward_net.params[0]
    assert not torch.allclose(a, b)


def test_reward_grad_penalty_adds_its_gradient_to_r_only():
    """reward_grad_penalty: R's step is grad(-K_r) + coef * grad(mean (||grad_x logit|| - 1)^2) at the
    interpolates drawn from the run's generator, written out here with a fresh autograd pass."""
    from algos.methods.dpig.algorithm import reward_grad_penalty

    coef = 10.0
    agent, ref = make_agent(reward_grad_penalty=coef), make_agent()
    reward_net = ref.reward_net.member(0)
    gen = torch.Generator().set_state(agent.generators[0].get_state())
    n, size = TINY["batch_size"], ref.buffer.sizes[0]
    i_e = torch.randint(200, (n,), generator=gen)
    i_b = torch.randint(size, (n,), generator=gen)
    u = torch.rand(n, 1, generator=gen)
    x_e = torch.cat([ref.expert_states[0, i_e], ref.expert_actions[i_e]], 1)
    x_b = torch.cat([ref.buffer.states[0, i_b], ref.buffer.actions[0, i_b]], 1)
    x = (u * x_e + (1 - u) * x_b).requires_grad_(True)
    logit = reward_net(x).squeeze(-1)
    (grad_x,) = torch.autograd.grad(logit.sum(), x, create_graph=True)
    penalty = ((grad_x.pow(2).sum(1).sqrt() - 1) ** 2).mean()
    value = reward_grad_penalty(ref.reward_net, x_e[None], x_b[None], u[None])
    assert value.shape == (1,) and value.item() == pytest.approx(penalty.item(), rel=1e-6)
    z = reward_net(torch.cat([x_e, x_b])).squeeze(-1)
    neg_k_r = F.softplus(-z[:n]).mean() + F.softplus(z[n:]).mean()
    params = list(reward_net.parameters())
    (without,) = torch.autograd.grad(neg_k_r, params[0], retain_graph=True)
    expected = torch.autograd.grad(neg_k_r + coef * penalty, params)  # penalty: not on the last bias
    agent.reward_opt.step = lambda: None  # keep the gradients the update computes
    agent.update()
    for p, g in zip(agent.reward_net.parameters(), expected):
        torch.testing.assert_close(p.grad[0].reshape(g.shape), g, rtol=1e-4, atol=1e-6)
    assert (agent.reward_net.params[0].grad[0] - without).abs().max() > 1e-3  # the penalty counts


BATCH = [("ours", 0), ("ours_nossf", 1), ("ours_int", 2)]


def _run_batch(experts_root, tmp_path, name, members=BATCH, extra=()):
    return run_batch(members, "reacher", 4, "smoke", [tmp_path / name / a / f"seed{s}" for a, s in members],
                     overrides=["dpig.max_interactions=300", "dpig.checkpoint_every=50", "common.eval_every=100",
                                *extra], experts_root=experts_root)


def _counters(path):
    return pd.read_csv(path / "log.csv")[["interactions", "episodes", "updates"]]


def test_a_members_run_does_not_depend_on_its_batch(experts_root, tmp_path):
    """A run trained alone, in a batch of 3 and in a batch of 9 (``run --algo a,b,c --seed 0,1,2``)
    writes the same log.csv, timing aside, and the same policy.pt and policy_avg.pt, bit for bit, for
    each Ours-family method: what a rerun of one missing member of a cell computes."""
    from algos.cli import main

    everyone = [(a, s) for a in ("ours", "ours_nossf", "ours_int") for s in (0, 1, 2)]
    common = ["--task", "reacher", "--ds", "4", "--preset", "smoke", "--experts", str(experts_root),
              "--set", "dpig.max_interactions=300", "--set", "common.eval_every=100"]
    assert main(["run", "--algo", "ours,ours_nossf,ours_int", "--seed", "0,1,2", "--out", str(tmp_path / "nine"),
                 *common]) == 0
    _run_batch(experts_root, tmp_path, "three", extra=["dpig.checkpoint_every=10000"])
    for algo, seed in BATCH:
        alone = _run(experts_root, tmp_path, f"{algo}{seed}", algo=algo, seed=seed, extra=["dpig.checkpoint_every=10000"])
        for batch in (tmp_path / "three" / algo / f"seed{seed}", tmp_path / "nine" / algo / f"seed{seed}"):
            pd.testing.assert_frame_equal(_log(batch), _log(alone), check_exact=True)
            for name in ("policy.pt", "policy_avg.pt"):
                a, b = (torch.load(d / name, weights_only=False)["policy"] for d in (batch, alone))
                assert all(torch.equal(a[key], b[key]) for key in a), f"{batch / name}"
        cfg = yaml.safe_load((tmp_path / "nine" / algo / f"seed{seed}" / "config.yaml").read_text())
        assert cfg["batch"] == {"size": 9, "members": [f"{a} seed{s}" for a, s in everyone]}
        assert yaml.safe_load((alone / "config.yaml").read_text())["batch"]["size"] == 1
    logs = [_log(tmp_path / "nine" / a / f"seed{s}") for a, s in everyone]
    assert not logs[0]["return_mean"].equals(logs[1]["return_mean"])  # the members are different runs


def test_run_directories_of_a_batch_follow_the_out_template():
    from algos.cli import member_dirs
    from algos.core.errors import ConfigError

    members = [("ours", 0), ("ours", 1), ("ours_int", 0)]
    assert member_dirs(Path("r/{algo}-wide/seed{seed}"), members) == [
        Path("r/ours-wide/seed0"), Path("r/ours-wide/seed1"), Path("r/ours_int-wide/seed0")]
    assert member_dirs(Path("r"), members)[2] == Path("r/ours_int/seed0")
    assert member_dirs(Path("r/one"), [("ours", 3)]) == [Path("r/one")]
    with pytest.raises(ConfigError, match="must name {algo} and {seed}"):
        member_dirs(Path("r/{algo}"), members)
    with pytest.raises(ConfigError, match="only {algo} and {seed}"):
        member_dirs(Path("r/{task}/{seed}"), members)


def test_a_batch_charges_each_member_its_share_of_the_cpu_time():
    from algos.harness.context import RunContext
    from algos.methods.dpig.batch import start_clocks, stop_clocks

    cfg = {"algo": "ours", "task": "reacher", "ds": 4, "seed": 0}
    runs = [MemberRun(RunContext(cfg, Path(tmp), {}, ()), None) for tmp in ("a", "b", "c")]
    cpu0 = time.process_time()
    start_clocks(runs[:2])  # c does not train in this stretch
    sum(i * i for i in range(300_000))
    stop_clocks(runs[:2])
    spent = time.process_time() - cpu0
    cpu = [r.ctx.clock.cpu_s for r in runs]
    assert cpu[0] == pytest.approx(cpu[1], rel=0.05) and cpu[2] == 0.0
    assert cpu[0] == pytest.approx(spent / 2, rel=0.2) and runs[0].ctx.clock.wall_s > cpu[0]


def test_kill_and_resume_of_a_batch_gives_the_same_logs(experts_root, tmp_path, monkeypatch):
    whole = _run_batch(experts_root, tmp_path, "whole")
    # killed after the checkpoints at 200 interactions (a batch update is one call for all members)
    _killed_at_update(monkeypatch, 230, lambda: _run_batch(experts_root, tmp_path, "killed"))
    killed = [tmp_path / "killed" / a / f"seed{s}" for a, s in BATCH]
    assert all((d / "checkpoint.pt").exists() and not (d / "log.csv").exists() for d in killed)
    _run_batch(experts_root, tmp_path, "killed")
    for a, b in zip(whole, killed):
        pd.testing.assert_frame_equal(_log(a), _log(b))
        assert not (b / "checkpoint.pt").exists()


def test_nan_in_one_member_stops_that_member_only(experts_root, tmp_path, monkeypatch):
    """A NaN in member 1's expert data stops member 1 (the error names it, the interaction and the
    quantity; its last good checkpoint is kept); members 0 and 2 finish as in a batch without it."""
    whole = _run_batch(experts_root, tmp_path, "whole")
    original = DPIG.update

    def poisoned(self):
        if self.buffer.sizes[0] == 120 and len(self.members) == 3:
            self.expert_states[1] = float("nan")
        return original(self)

    monkeypatch.setattr(DPIG, "update", poisoned)
    with pytest.raises(TrainingDiverged, match=r"^ours_nossf reacher ds4 seed1: non-finite reward_loss, "
                                               r"screening_loss.* at interaction 120 .*checkpoint.pt$"):
        _run_batch(experts_root, tmp_path, "nan")
    nan = [tmp_path / "nan" / a / f"seed{s}" for a, s in BATCH]
    assert (nan[1] / "checkpoint.pt").exists() and (nan[1] / "progress.csv").exists()
    assert not (nan[1] / "log.csv").exists()
    for k in (0, 2):
        assert (nan[k] / "policy.pt").exists() and not (nan[k] / "checkpoint.pt").exists()
        pd.testing.assert_frame_equal(_counters(nan[k]), _counters(whole[k]))
        pd.testing.assert_frame_equal(_log(nan[k]), _log(whole[k]), check_exact=False, rtol=1e-4, atol=1e-4)
    # Snakemake deletes a failed job's outputs: the rerun restores the finished members' logs from
    # their kept copies and trains only member 1, from its checkpoint.
    finished = {k: (nan[k] / "log.csv").read_bytes() for k in (0, 2)}
    for k in (0, 2):
        (nan[k] / "log.csv").unlink()
    monkeypatch.setattr(DPIG, "update", original)
    trained = []
    monkeypatch.setattr("algos.methods.dpig.batch.MemberRun.done", lambda self, _done=MemberRun.done: (
        trained.append(self.cfg["seed"]) or _done(self)))
    _run_batch(experts_root, tmp_path, "nan")
    assert set(trained) == {1}
    for k in (0, 2):
        assert (nan[k] / "log.csv").read_bytes() == finished[k] and not (nan[k] / "log.kept.csv").exists()
    assert (nan[1] / "log.csv").is_file()


def test_a_batch_of_runs_that_differ_in_other_settings_is_refused(experts_root, tmp_path):
    with pytest.raises(ConfigError, match=r"differ only in algo, seed, dpig.obs_norm, dpig.max_interactions, "
                                          r"dpig.episodes; ours seed0 and "
                                          r"ours seed1 differ in dpig.lr"):
        run_batch([("ours", 0), ("ours", 1)], "reacher", 4, "smoke", experts_root=experts_root,
                  member_overrides=[[], ["dpig.lr=0.5"]])
    with pytest.raises(ConfigError, match=r"only the methods config/methods.yaml marks batched \(ours, ours_nossf, ours_int\) .* not bc"):
        run_batch([("ours", 0), ("bc", 0)], "reacher", 4, "smoke", experts_root=experts_root)
    with pytest.raises(ConfigError, match="lists a run twice"):
        run_batch([("ours", 0), ("ours", 0)], "reacher", 4, "smoke", experts_root=experts_root)
    outs = run_batch([("ours", 0), ("ours", 1)], "reacher", 4, "smoke", [tmp_path / "n0", tmp_path / "n1"],
                     overrides=["dpig.max_interactions=100"], experts_root=experts_root,
                     member_overrides=[[], ["dpig.obs_norm=none"]])  # obs_norm may differ
    assert [yaml.safe_load((d / "config.yaml").read_text())["dpig"]["obs_norm"] for d in outs] == ["expert", "none"]
    assert all((d / "log.csv").exists() for d in outs)


def test_a_member_with_a_shorter_budget_leaves_its_batch_as_its_single_run_ends(experts_root, tmp_path):
    """Members of a batch may have their own max_interactions: the shorter one's log equals its single
    run's, and the other trains on to its own budget."""
    common = ["dpig.checkpoint_every=10000", "common.eval_every=50"]
    short, long = run_batch([("ours", 0), ("ours_int", 0)], "reacher", 4, "smoke",
                            [tmp_path / "b" / "ours", tmp_path / "b" / "ours_int"], overrides=common,
                            experts_root=experts_root,
                            member_overrides=[["dpig.max_interactions=100"], ["dpig.max_interactions=250"]])
    alone = run("ours", "reacher", 4, 0, "smoke", tmp_path / "alone", overrides=[*common, "dpig.max_interactions=100"],
                experts_root=experts_root)
    pd.testing.assert_frame_equal(_log(short), _log(alone))
    assert _log(long)["interactions"].iloc[-1] == 250


def test_algo_overrides_set_one_methods_budget_on_one_task(monkeypatch):
    """``dpig.algo_overrides`` apply after the task's overrides, to their method and task only."""
    import algos.core.config as config

    preset = config.load_preset("six_tasks")
    preset["dpig"]["algo_overrides"] = {"ours": {"hopper": {"max_interactions": 1234}, "reacher": {"episodes": 7}}}
    config.validate_preset(preset, "six_tasks with algo_overrides")
    monkeypatch.setattr(config, "load_preset", lambda name: preset)
    dpig = lambda algo, task: config.run_config("six_tasks", algo, task, 4, 0)["dpig"]  # noqa: E731
    assert dpig("ours", "hopper")["max_interactions"] == 1234 and dpig("ours", "hopper")["episodes"] == 2000
    assert dpig("ours", "reacher")["episodes"] == 7 and dpig("ours", "reacher")["max_interactions"] == 20_000
    assert dpig("ours_int", "hopper")["max_interactions"] == 300_000
    assert "algo_overrides" not in dpig("ours", "hopper")
    preset["dpig"]["algo_overrides"] = {"bc": {"hopper": {}}}
    with pytest.raises(ConfigError, match="algo_overrides"):
        config.validate_preset(preset, "six_tasks")


def test_a_members_state_is_a_single_runs_state():
    """A member's part of a batch checkpoint has a single run's format (state dicts of an ``mlp``, a
    ``DeterministicPolicy`` and their optimisers), and a batch of one resumed from it goes on as the
    member does (in either direction, so single runs and batches resume from each other)."""
    from algos.harness.networks import DeterministicPolicy

    batch = make_agent(members=VARIANTS)
    for _ in range(5):
        batch.update()
    state = batch.member_state_dict(1)
    mlp(14, TINY["reward_hidden"], 1, 0.01).load_state_dict(state["reward_net"])
    mlp(11, TINY["screening_hidden"], 1, 0.01).load_state_dict(state["screening_net"])
    low, high = np.full(3, -1.0), np.full(3, 1.0)
    DeterministicPolicy(11, 3, TINY["policy_hidden"], 0.01, low, high).load_state_dict(state["policy"])
    assert set(state["reward_opt"]["state"]) == set(range(6)) and state["buffer"]["size"] == 100
    single = make_agent(VARIANTS[1].algo, VARIANTS[1].seed, obs_norm=VARIANTS[1].obs_norm)
    single.load_member_state_dict(0, state)
    single.generators[0].set_state(batch.generators[1].get_state())
    for _ in range(5):
        batch.update(), single.update()
    for name in ("policy", "reward_net", "screening_net"):
        for a, b in zip(getattr(batch, name).parameters(), getattr(single, name).parameters()):
            torch.testing.assert_close(a[1], b[0], rtol=0, atol=1e-6)


def test_a_members_checkpoint_holds_its_own_rows_not_the_batchs_storage():
    """torch.save writes a view's whole storage: a member's buffer saved as a slice of the batch's
    (K, capacity, dim) tensor made each member's checkpoint of an Ant batch of 9 1.2 GB. Every tensor of a
    member's state owns exactly its own bytes."""
    batch = make_agent(members=VARIANTS)
    for _ in range(3):
        batch.update()

    def tensors(tree):
        if isinstance(tree, torch.Tensor):
            yield tree
        elif isinstance(tree, dict):
            for value in tree.values():
                yield from tensors(value)
        elif isinstance(tree, (list, tuple)):
            for value in tree:
                yield from tensors(value)

    state = tensors(batch.member_state_dict(1))
    assert all(t.untyped_storage().nbytes() == t.numel() * t.element_size() for t in state)


def test_the_averaged_policy_is_the_bias_corrected_moving_average_of_the_weights():
    """After t updates the averaged policy's weights are sum_i (1 - d) d^(t - i) theta_i / (1 - d^t)
    over the policy's weights theta_1..theta_t after each update; it is never acted on."""
    decay = 0.9
    agent = make_agent(members=VARIANTS, policy_avg_decay=decay)
    history = []
    for _ in range(5):
        agent.update()
        history.append([p.detach().clone() for p in agent.policy.parameters()])
    t = len(history)
    weights = [(1 - decay) * decay ** (t - i) / (1 - decay ** t) for i in range(1, t + 1)]
    for k in range(len(VARIANTS)):
        averaged = agent.averaged_policy(k, t)[1].net.state_dict()
        for j, key in enumerate(averaged):
            expected = sum(w * h[j][k, 0] if j % 2 else w * h[j][k] for w, h in zip(weights, history))
            torch.testing.assert_close(averaged[key], expected, rtol=1e-5, atol=1e-7)
    acting = agent.acting_policy(0)[1].net.state_dict()
    assert not torch.equal(acting["0.weight"], agent.averaged_policy(0, t)[1].net.state_dict()["0.weight"])
    assert agent.averaged_policy(0, 0)[1].net.state_dict()["0.weight"].equal(acting["0.weight"])  # no update yet


@pytest.mark.parametrize("optimizer", ["rmsprop", "rmsprop_tf"])
def test_the_public_fallbacks_of_the_private_kernels_compute_the_same_update(optimizer, monkeypatch):
    """With none of the private kernels (``algos.methods.dpig.FAST``: the fused Adam step, the foreach
    operations, the leaky ReLU backward) the update goes through public operations: TensorFlow's
    RMSProp and the backward give the same bits, PyTorch's RMSProp the same parameters to float
    rounding (the fused kernel orders its arithmetic otherwise) after 50 updates."""
    from algos.methods.dpig.optim import FAST

    kernels, public_only = dict(FAST), dict.fromkeys(FAST)
    assert all(k is not None and k is not False for k in kernels.values())  # this torch has them all
    fast, public = make_agent(members=VARIANTS, optimizer=optimizer), make_agent(members=VARIANTS, optimizer=optimizer)
    for _ in range(50):
        for agent, chosen in ((fast, kernels), (public, public_only)):
            for key, kernel in chosen.items():  # the one table that optim.py and stacked.py read
                monkeypatch.setitem(FAST, key, kernel)
            agent.update()
    for name in ("policy", "reward_net", "screening_net"):
        for a, b in zip(getattr(fast, name).parameters(), getattr(public, name).parameters()):
            if optimizer == "rmsprop_tf":
                assert torch.equal(a, b), name
            else:
                torch.testing.assert_close(a, b, rtol=1e-4, atol=1e-6)


LAPTOP = {"reward_hidden": [256, 256], "screening_hidden": [256, 256], "policy_hidden": [100, 100], "batch_size": 64}


def _bfloat16_agent(members, **cfg):
    """``make_agent``'s batch with bfloat16 products (the same networks, buffers and draws)."""
    agent = make_agent(members=members, **cfg)
    agent.products = torch.bfloat16
    for net in (agent.policy.net, agent.reward_net, agent.screening_net):
        net.products = torch.bfloat16
        net.refresh()
    return agent


def test_a_bfloat16_update_takes_the_float32_updates_step():
    """One update from the same state and draws at the laptop widths. bfloat16 keeps 8 significant
    bits, so each product is off by up to 2^-8 (0.4%) relative before float32 accumulation: the losses
    agree to 2%. PyTorch's RMSProp's first step is lr g / sqrt(0.01 g^2) = 10 lr sign(g) wherever
    |g| >> eps, so the steps differ only where rounding flips the sign of a gradient within about 1%
    of 0: per net, at least 98% of the steps have the same sign and the steps differ by under 3% (L1)."""
    fp32, bf16 = make_agent(members=VARIANTS, **LAPTOP), _bfloat16_agent(VARIANTS, **LAPTOP)
    nets = ("policy", "reward_net", "screening_net")
    before = {n: torch.cat([p.detach().flatten() for p in getattr(fp32, n).parameters()]) for n in nets}
    torch.testing.assert_close(bf16.update(), fp32.update(), rtol=2e-2, atol=1e-4)
    for n in nets:
        steps = [torch.cat([p.detach().flatten() for p in getattr(a, n).parameters()]) - before[n] for a in (fp32, bf16)]
        assert (torch.sign(steps[0]) == torch.sign(steps[1])).float().mean() >= 0.98, n
        assert (steps[0] - steps[1]).abs().sum() / steps[0].abs().sum() < 0.03, n
    assert bf16.reward_net.lowp[0][0].dtype == torch.bfloat16 and bf16.reward_net.params[0].dtype == torch.float32


def test_a_bfloat16_members_bits_do_not_depend_on_its_batch():
    members = [Member(a, s, "expert") for a in ("ours", "ours_nossf", "ours_int") for s in (0, 1, 2)]
    agents = [_bfloat16_agent(members[:k], **LAPTOP) for k in (1, 3, 9)]
    for _ in range(100):
        stats = [a.update()[0] for a in agents]
    assert all(torch.equal(stats[0], s) for s in stats[1:])
    for p1, p3, p9 in zip(*(a.policy.parameters() for a in agents)):
        assert torch.equal(p1[0], p3[0]) and torch.equal(p1[0], p9[0])


@pytest.mark.parametrize("algo, overrides, message", [
    ("bc", [], "implemented for the Ours family .* not bc"),
    ("ours", ["dpig.reward_grad_penalty=10.0"], "penalty's double backward is float32 only"),
    ("ours", [], r"this CPU \(x86_64\) has none of the instruction sets AVX512_BF16 or AMX_BF16; use --set "
                 r"common.precision=float32"),
])
def test_bfloat16_where_it_cannot_run_is_refused(algo, overrides, message, experts_root, tmp_path, monkeypatch):
    import algos.harness.precision
    import algos.harness.run

    monkeypatch.setattr(algos.harness.run, "bfloat16_missing",
                        lambda device: algos.harness.precision.bfloat16_missing(device, cpuinfo="flags : fpu avx2 avx512f"))
    monkeypatch.setattr("platform.machine", lambda: "x86_64")
    with pytest.raises(ConfigError, match=message):
        run(algo, "reacher", 4, 0, "smoke", tmp_path / "r", overrides=["common.precision=bfloat16", *overrides],
            experts_root=experts_root)
    assert algos.harness.precision.bfloat16_missing("cpu", cpuinfo="flags : fpu avx512f amx_bf16") is None


def test_a_bfloat16_run_records_its_precision_and_its_policy_evaluates_as_it_trained(experts_root, tmp_path,
                                                                                      monkeypatch):
    """On a CPU without native bfloat16 products (refused there for speed alone) torch emulates them,
    so that the test runs on every CPU."""
    import algos.harness.run
    from algos.harness.run import evaluate_run

    monkeypatch.setattr(algos.harness.run, "bfloat16_missing", lambda device: None)
    out = _run(experts_root, tmp_path, "bf16", extra=["common.precision=bfloat16"])
    assert yaml.safe_load((out / "config.yaml").read_text())["precision"] == "bfloat16"
    replay = evaluate_run(out)  # policy.pt, acting with bfloat16 products as the training's evaluations did
    assert replay["return_mean"] == replay["logged_return_mean"]
    assert not pd.read_csv(out / "log.csv").equals(pd.read_csv(_run(experts_root, tmp_path, "fp32") / "log.csv"))
