"""A literal Algorithm 1 update, the reference the batched ``DPIG.update`` is checked and timed against.

One member of a batch as a single run's plain modules (``mlp``s, a ``DeterministicPolicy``): three
separate steps, each with its own forward passes over the expert and the learner batch, the
objectives written as log(sigmoid(.)), and a full ``backward()`` for the policy (R's gradients are
computed and thrown away), stepped by ``torch.optim.RMSprop``. It draws its batches from a copy of
the member's generator in the same order as ``DPIG.update``, so both see the same samples.
"""

from types import SimpleNamespace

import torch


def plain_copy(agent, k: int = 0) -> SimpleNamespace:
    """Member ``k`` of a fresh ``agent`` (no step taken yet), with ``torch.optim.RMSprop`` optimisers."""
    dpig, size = agent.dpig, agent.buffer.sizes[k]
    plain = SimpleNamespace(
        dpig=dpig, algo=agent.members[k].algo, device=agent.device, policy=agent.policy.member(k),
        reward_net=agent.reward_net.member(k), screening_net=agent.screening_net.member(k),
        generator=torch.Generator(device=agent.device).set_state(agent.generators[k].get_state()),
        expert_states=agent.expert_states[k].clone(), expert_actions=agent.expert_actions.clone(),
        buffer_states=agent.buffer.states[k, :size].clone(), buffer_actions=agent.buffer.actions[k, :size].clone())
    for net, opt in (("policy", "policy_opt"), ("reward_net", "reward_opt"), ("screening_net", "screening_opt")):
        setattr(plain, opt, torch.optim.RMSprop(getattr(plain, net).parameters(), lr=dpig.lr,
                                                alpha=dpig.rms_decay, eps=dpig.rms_eps))
    return plain


def plain_update(agent: SimpleNamespace) -> None:
    n, gen, device = agent.dpig.batch_size, agent.generator, agent.device
    n_e, size = len(agent.expert_states), len(agent.buffer_states)
    i_e = torch.randint(n_e, (n,), generator=gen, device=device)
    i_b = torch.randint(size, (n,), generator=gen, device=device)
    s_e, a_e = agent.expert_states[i_e], agent.expert_actions[i_e]
    s_b, a_b = agent.buffer_states[i_b], agent.buffer_actions[i_b]
    R = lambda s, a: torch.sigmoid(agent.reward_net(torch.cat([s, a], 1)))  # noqa: E731
    V = lambda s: torch.sigmoid(agent.screening_net(s))  # noqa: E731
    # line 14: gradient of K_r (Eq. 9)
    k_r = torch.log(R(s_e, a_e)).mean() + torch.log(1 - R(s_b, a_b)).mean()
    agent.reward_opt.zero_grad()
    (-k_r).backward()
    agent.reward_opt.step()
    # line 15: gradient of K_v (Eq. 10)
    k_v = torch.log(V(s_e)).mean() + torch.log(1 - V(s_b)).mean()
    agent.screening_opt.zero_grad()
    (-k_v).backward()
    agent.screening_opt.step()
    # lines 16-18: DPIG (Eq. 11); Ours\int draws the states from B_E, and only Ours weighs them by v
    if agent.algo == "ours_int":
        s_k = agent.expert_states[torch.randint(n_e, (n,), generator=gen, device=device)]
    else:
        s_k = agent.buffer_states[torch.randint(size, (n,), generator=gen, device=device)]
    v = 1 / (-torch.log(V(s_k)).squeeze(-1) + agent.dpig.ssf_eps) if agent.algo == "ours" else torch.ones(n)
    k_mu = (v.detach() * torch.log(R(s_k, agent.policy(s_k))).squeeze(-1)).mean()
    agent.policy_opt.zero_grad()
    agent.reward_opt.zero_grad()
    (-k_mu).backward()
    agent.policy_opt.step()
    agent.reward_opt.zero_grad()
    agent.screening_opt.zero_grad()
