"""Algorithm 1's networks and its update (lines 11-18): Eq. (9) for the reward net R, Eq. (10) for the
screening net V, and the DPIG step of Eq. (11) for the policy, for the K members of a batch at once."""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from algos.core.settings import RunSettings
from algos.core.tasks import get_task
from algos.data.datasets import Dataset
from algos.data.inputs import input_stats
from algos.harness.networks import DeterministicPolicy, ObsNormalizer, mlp
from algos.harness.precision import PRODUCTS, lowp_products
from algos.methods.dpig.optim import load_optimizer_member, make_optimizer, optimizer_member
from algos.methods.dpig.replay import ReplayBuffer
from algos.methods.dpig.settings import DpigSettings
from algos.methods.dpig.stacked import StackedMLP, StackedPolicy, per_member

STAT_NAMES = ("reward_loss", "screening_loss", "policy_loss", "v_mean")  # the order of update()'s values


class Member(NamedTuple):
    """What may differ between the runs of a batch."""

    algo: str  # ours | ours_nossf | ours_int
    seed: int
    obs_norm: str  # none | expert | expert_masked


def reward_grad_penalty(reward_net: StackedMLP, x_expert: torch.Tensor, x_learner: torch.Tensor,
                        u: torch.Tensor) -> torch.Tensor:
    """Per member, mean (||grad_x logit R(x)|| - 1)^2 at the interpolates x = u x_E + (1 - u) x_beta
    (beyond the paper: DAC's and WGAN-GP's penalty, on R's logit), (K,). ``x_*``: (K, N, obs_dim +
    act_dim); ``u``: (K, N, 1). Member k's value depends on member k's parameters only."""
    x = (u * x_expert + (1.0 - u) * x_learner).requires_grad_(True)
    (grad_x,) = torch.autograd.grad(reward_net(x).sum(), x, create_graph=True)
    return (grad_x.norm(dim=2) - 1.0).pow(2).mean(1)


class DPIG:
    """The networks, buffers and optimisers of a batch of runs, and the update of Algorithm 1
    (lines 11-18) for all of them at once.

    :param dpig: the ``dpig`` section the members share (its ``obs_norm`` is each member's own).
    :param members: each run's variant, seed and ``obs_norm``; member k's networks start as a single
        run's with its seed (``torch.manual_seed(seed)``, then policy, R, V) and it draws from its own
        ``torch.Generator`` seeded with its seed.
    :param expert_states: B_E's states, raw, (n_E, obs_dim).
    :param expert_actions: B_E's actions, (n_E, act_dim).
    :param capacity: replay buffer size (the config's buffer_size, or fewer if the run is shorter).
    :param precision: the matrix products' (``common.precision``): float32, or bfloat16 operands with
        float32 accumulation (weights, optimiser state, losses and the rest stay float32).
    :param stats: each member's input standardisation (mean, std), (obs_dim,) each
        (``algos.data.inputs.input_stats`` of its ``obs_norm``).
    """

    def __init__(self, dpig: DpigSettings, members: Sequence[Member], task: str, expert_states: np.ndarray,
                 expert_actions: np.ndarray, capacity: int, device: torch.device, precision: str = "float32", *,
                 stats: Sequence[tuple[np.ndarray, np.ndarray]]):
        spec = get_task(task)
        self.dpig, self.members, self.device = dpig, list(members), device
        self.products = PRODUCTS[precision]
        slope = dpig.leaky_slope
        policies, reward_nets, screening_nets = [], [], []
        for m in self.members:
            torch.manual_seed(m.seed)
            policies.append(DeterministicPolicy(spec.obs_dim, spec.act_dim, dpig.policy_hidden, slope,
                                                spec.action_low, spec.action_high))
            reward_nets.append(mlp(spec.obs_dim + spec.act_dim, dpig.reward_hidden, 1, slope))
            screening_nets.append(mlp(spec.obs_dim, dpig.screening_hidden, 1, slope))
        self.policy = StackedPolicy(policies, slope, spec.action_low, spec.action_high, self.products).to(device)
        self.reward_net = StackedMLP(reward_nets, slope, self.products).to(device)
        self.screening_net = StackedMLP(screening_nets, slope, self.products).to(device)
        self._refresh(self.policy.net, self.reward_net, self.screening_net)
        self.policy_opt = make_optimizer(self.policy.parameters(), dpig)
        self.reward_opt = make_optimizer(self.reward_net.parameters(), dpig)
        self.screening_opt = make_optimizer(self.screening_net.parameters(), dpig)
        self.normalizers = [ObsNormalizer(mean, std).to(device) for mean, std in stats]
        raw = torch.as_tensor(expert_states, device=device)
        with torch.no_grad():  # each member's B_E, in its own input scaling, (K, n_E, obs_dim)
            self.expert_states = torch.stack([norm(raw) for norm in self.normalizers])
        self.expert_actions = torch.as_tensor(expert_actions, device=device)
        self.buffer = ReplayBuffer(len(self.members), capacity, spec.obs_dim, spec.act_dim, device)
        # beyond the paper: an exponential moving average of the policy's weights, evaluated, never acted on
        self.avg_decay = dpig.policy_avg_decay
        self.policy_avg = [torch.zeros_like(p) for p in self.policy.parameters()] if self.avg_decay else []
        self.generators = []
        for m in self.members:
            self.generators.append(torch.Generator(device=device))
            self.generators[-1].manual_seed(m.seed)
        n = dpig.batch_size  # -1 on the n expert rows, +1 on the n learner rows of the R and V steps
        self.label_sign = torch.cat([-torch.ones(n, 1), torch.ones(n, 1)])[None].to(device)
        self._member_masks()

    @staticmethod
    def _refresh(*nets: StackedMLP) -> None:
        for net in nets:
            net.refresh()

    def _member_masks(self) -> None:
        """The per-member tensors that follow from ``members`` (rebuilt when the batch changes)."""
        device, members = self.device, self.members
        self.rows = torch.arange(len(members), device=device)[:, None]  # (K, 1): member k's rows
        self.use_ssf = torch.tensor([m.algo == "ours" for m in members], device=device)  # VARIANT: v = 1 else
        # VARIANT: Ours\int samples the policy's states from B_E
        self.from_expert = [m.algo == "ours_int" for m in members]
        self.sources = [(torch.tensor([k for k, e in enumerate(self.from_expert) if e == wanted], device=device),
                         wanted) for wanted in (True, False)]  # (members, from B_E?)
        self.obs_mean = torch.stack([norm.mean for norm in self.normalizers])  # (K, obs_dim)
        self.obs_std = torch.stack([norm.std for norm in self.normalizers])

    def keep(self, members: list[int]) -> None:
        """Go on with these members only (by index), in this order; the others leave the batch."""
        with torch.no_grad():
            for net, opt in ((self.policy, self.policy_opt), (self.reward_net, self.reward_opt),
                             (self.screening_net, self.screening_opt)):
                for p in net.parameters():
                    state = opt.state[p]
                    for name, t in state.items():
                        if t.shape == p.shape:
                            state[name] = t[members]
                    p.data, p.grad = p.data[members], None
            self.policy_avg = [a[members] for a in self.policy_avg]
        self._refresh(self.policy.net, self.reward_net, self.screening_net)
        self.buffer.keep(members)
        self.expert_states = self.expert_states[members]
        for name in ("members", "normalizers", "generators"):
            setattr(self, name, [getattr(self, name)[k] for k in members])
        self._member_masks()

    # Algorithm 1, line 8 ------------------------------------------------------------------------
    @torch.no_grad()
    def act(self, obs: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
        """The normalised states (K, obs_dim) and the policies' actions (K, act_dim) for raw ``obs``."""
        states = (torch.as_tensor(obs, dtype=torch.float32, device=self.device) - self.obs_mean) / self.obs_std
        return states, self.policy(states[:, None])[:, 0]

    def acting_policy(self, k: int) -> nn.Module:
        """Member k's raw observation -> action: its normaliser followed by its policy (what is saved),
        its products in the training's precision."""
        return nn.Sequential(self.normalizers[k], lowp_products(self.policy.member(k), self.products))

    @torch.no_grad()
    def averaged_policy(self, k: int, updates: int) -> nn.Module:
        """Member k's averaged policy after ``updates`` updates, acting as ``acting_policy``: the
        moving average of its weights, divided by 1 - decay^updates (the sum of the weights of the
        updates so far) so that it does not lean on the zeros it starts from."""
        if updates == 0:
            return self.acting_policy(k)
        correction = 1.0 - self.avg_decay ** updates
        averaged = self.policy.member(k, [a / correction for a in self.policy_avg])
        return nn.Sequential(self.normalizers[k], lowp_products(averaged, self.products))

    @torch.no_grad()
    def _average_policy(self) -> None:
        """avg <- decay avg + (1 - decay) theta, in operations that round alike in any lane."""
        for avg, p in zip(self.policy_avg, self.policy.parameters()):
            avg.mul_(self.avg_decay).add_(p * (1.0 - self.avg_decay))

    # Algorithm 1, lines 11, 12 and 16: every member's draws, from its own generator ----------------
    def draw(self, n: int) -> dict[str, torch.Tensor]:
        """Indices (K, n) of the expert pairs ``i_e``, learner pairs ``i_b`` and policy states ``i_k``,
        and the penalty's interpolation weights ``u`` (K, n, 1) if it is on: what a single run with
        member k's seed draws, in its order (``u`` once R's gradient is due, ``i_k`` once R and V
        have stepped; the order of draws within one generator is all that matters)."""
        n_e, device = len(self.expert_actions), self.device
        penalty = self.dpig.reward_grad_penalty > 0
        draws = {"i_e": [], "i_b": [], "u": [], "i_k": []}
        for gen, size, from_expert in zip(self.generators, self.buffer.sizes, self.from_expert):
            draws["i_e"].append(torch.randint(n_e, (n,), generator=gen, device=device))
            draws["i_b"].append(torch.randint(size, (n,), generator=gen, device=device))
            if penalty:
                draws["u"].append(torch.rand(n, 1, generator=gen, device=device))
            draws["i_k"].append(torch.randint(n_e if from_expert else size, (n,), generator=gen, device=device))
        return {name: torch.stack(values) for name, values in draws.items() if values}

    def policy_states(self, i_k: torch.Tensor) -> torch.Tensor:
        """The states s_k of the policy step, (K, n, obs_dim): rows ``i_k`` of each member's B_beta,
        or of its B_E for Ours\\int."""
        if not any(self.from_expert):
            return self.buffer.states[self.rows, i_k]
        if all(self.from_expert):
            return self.expert_states[self.rows, i_k]
        s_k = torch.empty(*i_k.shape, self.expert_states.shape[2], device=self.device)
        for members, from_expert in self.sources:
            source = self.expert_states if from_expert else self.buffer.states
            s_k[members] = source[members[:, None], i_k[members]]
        return s_k

    @torch.no_grad()
    def ssf_weight(self, states: torch.Tensor) -> torch.Tensor:
        """v(s) = 1 / (-log V(s) + eps), (K, n); 1 for Ours\\SSF and Ours\\int. A weight only: no
        gradient flows into the SSN."""
        ones = torch.ones(states.shape[:2], device=self.device)
        if not self.use_ssf.any():
            return ones
        neg_log_v = per_member(F.softplus, -self.screening_net.logit_forward(states)[-1].squeeze(-1))  # -log sigmoid
        return torch.where(self.use_ssf[:, None], 1.0 / (neg_log_v + self.dpig.ssf_eps), ones)

    def update(self) -> torch.Tensor:
        """One update of R, V and the policy of every member (Algorithm 1, lines 11-18).

        Returns a (K, 4) tensor: reward loss -K_r, screening loss -K_v, policy loss -K_mu, mean v.
        """
        n = self.dpig.batch_size
        draws = self.draw(n)
        # Lines 11-12: N expert pairs from B_E, N learner pairs from B_beta.
        i_e, i_b = draws["i_e"], draws["i_b"]
        s_e, a_e = self.expert_states[self.rows, i_e], self.expert_actions[i_e]
        s_b, a_b = self.buffer.states[self.rows, i_b], self.buffer.actions[self.rows, i_b]
        # Lines 13-15: ascend K_r (Eq. 9) and K_v (Eq. 10), one pass per net over expert and learner rows.
        x_e, x_b = torch.cat([s_e, a_e], 2), torch.cat([s_b, a_b], 2)
        reward_loss = self._discriminator_grads(self.reward_net, torch.cat([x_e, x_b], 1))
        if "u" in draws:  # beyond the paper
            self._add_grad_penalty(x_e, x_b, draws["u"])
        screening_loss = self._discriminator_grads(self.screening_net, torch.cat([s_e, s_b], 1))
        self.reward_opt.step()
        self.screening_opt.step()
        self._refresh(self.reward_net, self.screening_net)
        # Lines 16-18: DPIG with the updated R and V (Eq. 11).
        s_k = self.policy_states(draws["i_k"])
        v = self.ssf_weight(s_k)
        action = self.policy(s_k)
        policy_loss, grad_action = self._policy_loss_grad(s_k, action.detach(), v)
        self.policy_opt.zero_grad(set_to_none=True)
        action.backward(grad_action)  # the chain rule of line 18 into the policy's parameters
        self.policy_opt.step()
        self._refresh(self.policy.net)
        if self.avg_decay:
            self._average_policy()
        return torch.stack([reward_loss, screening_loss, policy_loss, v.mean(1)], 1)

    def _add_grad_penalty(self, x_e: torch.Tensor, x_b: torch.Tensor, u: torch.Tensor) -> None:
        """Add the gradient of ``reward_grad_penalty`` x the penalty (not part of -K_r) to R's .grad."""
        params = list(self.reward_net.parameters())
        penalty = self.dpig.reward_grad_penalty * reward_grad_penalty(self.reward_net, x_e, x_b, u).sum()
        for p, g in zip(params, torch.autograd.grad(penalty, params, materialize_grads=True)):
            p.grad.add_(g)

    @torch.no_grad()
    def _discriminator_grads(self, net: StackedMLP, x: torch.Tensor) -> torch.Tensor:
        """Write the gradient of -K (Eq. 9 or 10) into ``net``'s .grad; return -K per member, (K,).

        ``x``: (K, 2N, in) with the N expert rows first. With logits z, -K = mean_E softplus(-z) +
        mean_beta softplus(z) (log sigmoid(z) = -softplus(-z), log(1 - sigmoid(z)) = -softplus(z)),
        i.e. sum softplus(sign z) / N with sign = -1 on expert rows and +1 on learner rows, whose
        gradient is sign sigmoid(sign z) / N.
        """
        n, sign = x.shape[1] // 2, self.label_sign
        outputs = net.logit_forward(x)
        signed_logit = sign * outputs[-1]
        net.logit_backward(per_member(torch.sigmoid, signed_logit).mul_(sign).div_(n), outputs)
        return per_member(F.softplus, signed_logit).sum((1, 2)) / n

    @torch.no_grad()
    def _policy_loss_grad(self, s_k: torch.Tensor, action: torch.Tensor,
                          v: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """-K_mu = -mean v log R(s_k, a) at a = mu(s_k), (K,), and its gradient in a, (K, N, act_dim).

        Only the gradient in a is computed: R's parameters get none from this step.
        """
        outputs = self.reward_net.logit_forward(torch.cat([s_k, action], 2))
        logit = outputs[-1].squeeze(-1)
        loss = (v * per_member(F.softplus, -logit)).mean(1)  # -log sigmoid(z) = softplus(-z)
        grad_logit = per_member(torch.sigmoid, -logit).mul_(v).div_(-v.shape[1])  # d loss / dz
        return loss, self.reward_net.logit_backward(grad_logit[..., None], outputs, weight_grads=False,
                                                    input_cols=slice(s_k.shape[2], None))

    def member_state_dict(self, k: int) -> dict:
        """Member k's networks, optimisers and buffer, as a single run's checkpoint holds them."""
        return {"policy": self.policy.member(k).state_dict(), "reward_net": self.reward_net.member(k).state_dict(),
                "screening_net": self.screening_net.member(k).state_dict(),
                "policy_opt": optimizer_member(self.policy_opt, k),
                "reward_opt": optimizer_member(self.reward_opt, k),
                "screening_opt": optimizer_member(self.screening_opt, k),
                "buffer": self.buffer.member_state_dict(k), "policy_avg": [a[k].clone() for a in self.policy_avg]}

    @torch.no_grad()
    def load_member_state_dict(self, k: int, state: dict) -> None:
        for name in ("policy", "reward_net", "screening_net", "buffer"):
            getattr(self, name).load_member(k, state[name])
        for avg, saved in zip(self.policy_avg, state["policy_avg"], strict=True):
            avg[k] = saved
        for name in ("policy_opt", "reward_opt", "screening_opt"):
            load_optimizer_member(getattr(self, name), k, state[name])


def max_interactions(run: RunSettings[DpigSettings]) -> int:
    """The run's budget: ``max_interactions``, or M episodes of the task's full length."""
    dpig = run.method
    return dpig.max_interactions or dpig.episodes * get_task(run.task).max_episode_steps


def build_agent(settings: Sequence[RunSettings[DpigSettings]], dataset: Dataset) -> DPIG:
    """The fresh networks, optimisers and buffers of the runs ``settings`` (which may differ in algo,
    seed, dpig.obs_norm and budget only); a checkpoint's state loads into them. The replay buffers hold
    the longest member's run (or buffer_size)."""
    expert_states, expert_actions = dataset.states_actions()
    first = settings[0]
    dpig, common = first.method, first.common
    members = [Member(run.algo, run.seed, run.method.obs_norm) for run in settings]
    by_mode = {mode: input_stats(mode, dataset, common.episode_constant) for mode in {m.obs_norm for m in members}}
    stats = [by_mode[m.obs_norm] for m in members]
    return DPIG(dpig, members, first.task, expert_states, expert_actions,
                min(dpig.buffer_size, max(max_interactions(run) for run in settings)), torch.device(common.device),
                common.precision, stats=stats)
