"""The DPIG update's steps as the paper writes them: the policy's step is the gradient of Eq. (11),
checked against finite differences and an explicit objective; the hand-written passes against
autograd; the SSF weight and the variants; R's gradient penalty; R and V learning separable data."""

import copy

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from algos.harness.networks import mlp
from algos.methods.dpig import StackedMLP
from tests.dpig_helpers import TINY, VARIANTS, make_agent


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

