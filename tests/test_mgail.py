"""MGAIL: the forward model learns, the policy gradient flows only through f and D, determinism."""

import copy

import numpy as np
import pandas as pd
import torch
import torch.nn.functional as F

from algos.core.tasks import make_env
from algos.harness.context import TIMING_COLUMNS
from algos.methods.gail import Discriminator
from algos.methods.mgail import ForwardModel, GaussianPolicy, imagined_return, policy_step
from algos.run import run


def _transitions(n=600, seed=0):
    env, rng = make_env("hopper"), np.random.default_rng(seed)
    s, a, s2 = [], [], []
    obs, _ = env.reset(seed=seed)
    for _ in range(n):
        act = rng.uniform(-1, 1, 3).astype(np.float32)
        nxt, _, term, trunc, _ = env.step(act)
        s.append(obs), a.append(act), s2.append(nxt)
        obs = env.reset(seed=int(rng.integers(1 << 30)))[0] if term or trunc else nxt
    return [torch.as_tensor(np.asarray(x), dtype=torch.float32) for x in (s, a, s2)]


def test_forward_model_loss_falls_on_real_transitions():
    torch.manual_seed(0)
    s, a, s2 = _transitions()
    mean, std = s.mean(0), s.std(0) + 1e-6
    s, s2 = (s - mean) / std, (s2 - mean) / std
    model = ForwardModel(11, 3, [64, 64])
    opt = torch.optim.Adam(model.parameters(), lr=1e-3)
    first = float(F.mse_loss(model(s, a), s2).detach())
    for _ in range(300):
        loss = F.mse_loss(model(s, a), s2)
        opt.zero_grad()
        loss.backward()
        opt.step()
    assert float(loss.detach()) < 0.3 * first


def _tiny(dtype=torch.float32):
    torch.manual_seed(0)
    nets = (GaussianPolicy(4, 2, [8, 8], -np.ones(2), np.ones(2), -1.0), ForwardModel(4, 2, [8, 8]),
            Discriminator(4, 2, [8, 8]))
    return [net.to(dtype) for net in nets]


def test_policy_step_changes_only_the_policy_and_gradient_is_nonzero():
    policy, model, disc = _tiny()
    before = {id(net): copy.deepcopy(net.state_dict()) for net in (policy, model, disc)}
    s0, noise = torch.randn(16, 4), torch.randn(5, 16, 2)
    opt = torch.optim.Adam(policy.parameters(), lr=1e-2)
    policy_step(policy, model, disc, opt, s0, noise, 0.99)
    for net in (model, disc):
        for k, v in net.state_dict().items():
            torch.testing.assert_close(v, before[id(net)][k], rtol=0, atol=0)
        assert all(p.grad is None for p in net.parameters())
    assert any(not torch.equal(v, before[id(policy)][k]) for k, v in policy.state_dict().items())


def test_policy_gradient_matches_finite_differences_through_model_and_discriminator():
    policy, model, disc = _tiny(torch.float64)
    s0, noise = torch.randn(6, 4, dtype=torch.float64), torch.randn(4, 6, 2, dtype=torch.float64)
    weight = policy.net[0].weight
    (grad,) = torch.autograd.grad(imagined_return(policy, model, disc, s0, noise, 0.9), weight)
    h, fd = 1e-6, torch.zeros_like(weight)
    with torch.no_grad():
        for idx in np.ndindex(*weight.shape):
            weight[idx] += h
            up = imagined_return(policy, model, disc, s0, noise, 0.9)
            weight[idx] -= 2 * h
            down = imagined_return(policy, model, disc, s0, noise, 0.9)
            weight[idx] += h
            fd[idx] = (up - down) / (2 * h)
    assert grad.abs().max() > 1e-6
    torch.testing.assert_close(grad, fd, rtol=1e-5, atol=1e-9)
    # the gradient does flow through the model: a horizon-1 rollout never touches f
    (grad_h1,) = torch.autograd.grad(imagined_return(policy, model, disc, s0, noise[:1], 0.9), weight)
    assert not torch.allclose(grad, grad_h1)


def test_same_seed_gives_identical_log(experts_root, tmp_path):
    overrides = ["mgail.iterations=2"]
    a = run("mgail", "hopper", 4, 0, "smoke", tmp_path / "a", overrides=overrides, experts_root=experts_root)
    b = run("mgail", "hopper", 4, 0, "smoke", tmp_path / "b", overrides=overrides, experts_root=experts_root)
    log_a = pd.read_csv(a / "log.csv").drop(columns=list(TIMING_COLUMNS))
    pd.testing.assert_frame_equal(log_a, pd.read_csv(b / "log.csv").drop(columns=list(TIMING_COLUMNS)))
    assert log_a["interactions"].is_monotonic_increasing and log_a["interactions"].iloc[-1] >= 200
