"""A literal Algorithm 1 update, the reference the fast ``DPIG.update`` is checked and timed against.

Three separate steps, each with its own forward passes over the expert and the learner batch, the
objectives written as log(sigmoid(.)), and a full ``backward()`` for the policy (R's gradients are
computed and thrown away), stepped by ``torch.optim.RMSprop``. It draws its batches from
``agent.generator`` in the same order as ``DPIG.update``, so both see the same samples.
"""

import copy

import torch


def plain_copy(agent):
    """A copy of a fresh ``agent`` (no step taken yet) whose optimisers are ``torch.optim.RMSprop``."""
    plain = copy.deepcopy(agent)
    plain.generator.set_state(agent.generator.get_state())
    cfg = agent.cfg
    for net, opt in (("policy", "policy_opt"), ("reward_net", "reward_opt"),
                     ("screening_net", "screening_opt")):
        setattr(plain, opt, torch.optim.RMSprop(getattr(plain, net).parameters(), lr=cfg["lr"],
                                                alpha=cfg["rms_decay"], eps=cfg["rms_eps"]))
    return plain


def plain_update(agent) -> None:
    n, gen = agent.cfg["batch_size"], agent.generator
    i_e = torch.randint(len(agent.expert_states), (n,), generator=gen, device=agent.device)
    i_b = agent.buffer.sample_indices(n, gen)
    s_e, a_e = agent.expert_states[i_e], agent.expert_actions[i_e]
    s_b, a_b = agent.buffer.states[i_b], agent.buffer.actions[i_b]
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
    # lines 16-18: DPIG (Eq. 11)
    s_k = agent.sample_policy_states(n)
    v = 1 / (-torch.log(V(s_k)).squeeze(-1) + agent.cfg["ssf_eps"]) if agent.use_ssf else torch.ones(n)
    k_mu = (v.detach() * torch.log(R(s_k, agent.policy(s_k))).squeeze(-1)).mean()
    agent.policy_opt.zero_grad()
    agent.reward_opt.zero_grad()
    (-k_mu).backward()
    agent.policy_opt.step()
    agent.reward_opt.zero_grad()
    agent.screening_opt.zero_grad()
