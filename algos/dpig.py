"""Ours (DPIG + state screening function) and its ablations Ours\\SSF and Ours\\int: Algorithm 1.

Three networks, named as in the paper:

- ``policy`` (DPN), mu_theta: state -> action, tanh scaled to the action bounds;
- ``reward_net`` (RN), R_omega(s, a) = sigmoid(logit), trained by Eq. (9);
- ``screening_net`` (SSN), V_eta(s) = sigmoid(logit), trained by Eq. (10); the SSF weight is
  v(s) = 1 / (-log V(s) + eps).

Per environment step: act a_t = mu(s_t), store (s_t, a_t) in B_beta, update R and V on N expert and N
learner pairs, then update the policy by DPIG, the gradient of Eq. (11):
mean_k v(s_k) * grad_a log R(s_k, a)|a=mu(s_k) * grad_theta mu(s_k).

The variants differ only where marked ``# VARIANT``: ``ours_nossf`` uses v = 1; ``ours_int`` draws the
policy's states s_k from B_E (and uses v = 1).

The trainer trains a batch of K runs ("members") at once, a single run being a batch of one. Members
share the task, dataset, widths and optimiser settings and may differ in seed, variant and
``obs_norm``. Every tensor has the members first: each layer's weights are stacked as (K, out, in),
so one ``torch.bmm`` computes a layer for all members, and one fused optimiser kernel steps a net of
all members. Each member keeps its own random streams, replay buffer, environment, run directory and
checkpoint, so member k computes what a single run with its seed computes.
"""

from __future__ import annotations

import copy
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from algos.common import (BoundedPolicy, DeterministicPolicy, ObsNormalizer, ReplayBuffer, RunLog,
                          PRODUCTS, evaluate, load_deterministic_policy, lowp_products, mlp, prr, rng_state,
                          save_deterministic_policy, set_rng_state)
from algos.datasets import Dataset
from algos.io import save_checkpoint
from algos.tasks import get_task, make_env

load_policy = load_deterministic_policy  # (run_dir, cfg) -> obs -> action of policy.pt
STAT_NAMES = ("reward_loss", "screening_loss", "policy_loss", "v_mean")  # the order of update()'s values
AVG_COLUMNS = ("return_mean_avg", "prr_avg")  # the averaged policy's evaluation (dpig.policy_avg_decay)


def extra_columns(d: dict) -> tuple[str, ...]:
    """The ``log.csv`` columns of a run with ``dpig`` section ``d`` after the common ones."""
    return (*(AVG_COLUMNS if d.get("policy_avg_decay") else ()), *STAT_NAMES)
AVERAGED_POLICY = "policy_avg.pt"
TRAIN_SEED_OFFSET = 10_000  # training episode e of seed k resets with seed k * 1_000_000 + offset + e


class TrainingDiverged(RuntimeError):
    """A NaN or inf in a loss or an action; the last good checkpoint is kept."""


class Member(NamedTuple):
    """What may differ between the runs of a batch."""

    algo: str  # ours | ours_nossf | ours_int
    seed: int
    obs_norm: str  # none | expert


# Private torch kernels the update uses where this torch has them (chosen at import), each with a
# public fallback that computes the same step; tests/test_dpig.py runs the update both ways.
FAST = {
    "fused_adam": getattr(torch, "_fused_adam_", None),  # RMSprop.step's one-pass kernel
    "foreach": all(hasattr(torch, f"_foreach_{op}") for op in ("mul_", "addcmul_", "add", "sqrt_", "addcdiv_")),
    "leaky_relu_backward": getattr(getattr(torch.ops.aten, "leaky_relu_backward", None), "grad_input", None),
}


class RMSprop(torch.optim.Adam):
    """PyTorch's RMSProp step, computed by the fused Adam kernel (one pass over each tensor).

    RMSProp: s <- alpha s + (1 - alpha) g^2, theta <- theta - lr g / (sqrt(s) + eps). Adam with
    beta1 = 0 keeps m = g and the same s, and divides by the bias corrections 1 - beta1^t and
    sqrt(1 - beta2^t); with the step count t held at infinity both are exactly 1, and the kernel's
    step is RMSProp's. ``torch.optim.RMSprop`` (foreach) takes five passes and about twice the time on
    the 2x1000 nets; ``tests/test_dpig.py`` checks that both give the same parameters.

    The kernel is called directly (``Adam.step``'s bookkeeping costs ~0.1 ms per call, three calls
    per update). One parameter group; every parameter must have a gradient. The parameters are
    stacked, (K, ...); one call steps a net of all K members, each member's slice as a tensor of its
    own (``_members``).
    """

    def __init__(self, params, lr: float, alpha: float, eps: float):
        super().__init__(params, lr=lr, betas=(0.0, alpha), eps=eps, fused=True)
        for p in self.param_groups[0]["params"]:
            self.state[p] = {"step": torch.full((), float("inf"), device=p.device), "exp_avg": torch.zeros_like(p),
                             "exp_avg_sq": torch.zeros_like(p)}

    @torch.no_grad()
    def step(self, closure=None):
        (group,) = self.param_groups
        params, tensors = group["params"], {"param": [], "grad": [], "exp_avg": [], "exp_avg_sq": [], "step": []}
        for p in params:
            state, grad = self.state[p], p.grad.contiguous()  # the kernel reads memory in order, whatever the strides
            for name, t in (("param", p), ("grad", grad), ("exp_avg", state["exp_avg"]),
                            ("exp_avg_sq", state["exp_avg_sq"])):
                tensors[name] += _members(t)
            tensors["step"] += [state["step"]] * len(p)  # held at infinity: one count serves them all
        if FAST["fused_adam"] is None:  # public operations, one member's tensor at a time
            beta2, eps, lr = group["betas"][1], group["eps"], group["lr"]
            for p, g, s in zip(tensors["param"], tensors["grad"], tensors["exp_avg_sq"]):
                s.mul_(beta2).addcmul_(g, g, value=1.0 - beta2)
                p.addcdiv_(g, s.sqrt().add_(eps), value=-lr)
            return
        FAST["fused_adam"](tensors["param"], tensors["grad"], tensors["exp_avg"], tensors["exp_avg_sq"], [],
                           tensors["step"], lr=group["lr"], beta1=0.0, beta2=group["betas"][1], weight_decay=0.0,
                           eps=group["eps"], amsgrad=False, maximize=False)


def _members(t: torch.Tensor) -> list[torch.Tensor]:
    """The (K, ...) tensor ``t`` as K tensors, one per member (views).

    An elementwise kernel computes a tensor's last few elements, those past its last full vector,
    with scalar code that may round differently from its vector code; given one member at a time,
    it computes each member's elements as a single run's, whatever the batch.
    """
    return list(t.unbind(0))


class TFRMSprop(torch.optim.Optimizer):
    """TensorFlow 1's ``RMSPropOptimizer`` (momentum 0, not centred), which the paper's code used:
    ms <- decay ms + (1 - decay) g^2 with ms starting at 1, theta <- theta - lr g / sqrt(ms + eps).

    PyTorch's RMSProp starts the mean square at 0 and puts eps outside the root: its first step is
    lr g / sqrt((1 - decay) g^2) = 10 lr sign(g) for decay 0.99, TensorFlow's about lr g.
    """

    def __init__(self, params, lr: float, alpha: float, eps: float):
        super().__init__(params, {"lr": lr, "alpha": alpha, "eps": eps})
        for p in self.param_groups[0]["params"]:
            self.state[p]["ms"] = torch.ones_like(p)

    @torch.no_grad()
    def step(self, closure=None):
        (group,) = self.param_groups
        params = group["params"]
        grads, ms = [p.grad for p in params], [self.state[p]["ms"] for p in params]
        alpha, eps, lr = group["alpha"], group["eps"], group["lr"]
        if not FAST["foreach"]:  # the same operations, public, one tensor at a time
            for p, g, m in zip(params, grads, ms):
                m.mul_(alpha).addcmul_(g, g, value=1.0 - alpha)
                p.addcdiv_(g, m.add(eps).sqrt_(), value=-lr)
            return
        torch._foreach_mul_(ms, alpha)
        torch._foreach_addcmul_(ms, grads, grads, value=1.0 - alpha)
        denom = torch._foreach_add(ms, eps)
        torch._foreach_sqrt_(denom)
        torch._foreach_addcdiv_(params, grads, denom, value=-lr)


OPTIMIZERS = {"rmsprop": RMSprop, "rmsprop_tf": TFRMSprop}


def _rmsprop(params, cfg: dict) -> torch.optim.Optimizer:
    """The ``optimizer`` of a ``dpig`` section (configs written before the key existed used PyTorch's)."""
    kind = OPTIMIZERS[cfg.get("optimizer", "rmsprop")]
    return kind(params, lr=cfg["lr"], alpha=cfg["rms_decay"], eps=cfg["rms_eps"])


class StackedMLP(nn.Module):
    """K leaky-ReLU perceptrons of one shape (``mlp``), side by side: layer i's weight is (K, out, in),
    its bias (K, 1, out); inputs and outputs are (K, rows, features).

    ``forward`` goes through autograd (the policy, the gradient penalty). R and V use ``logit_forward``
    and ``logit_backward``, the same passes written by hand: the weight gradients are written into
    the parameters' ``.grad``, allocated once (autograd allocates them anew each step), activations
    and their backward are computed in place, and only the gradients a step needs are computed.
    ``tests/test_dpig.py`` checks both passes against autograd.
    """

    def __init__(self, nets: Sequence[nn.Sequential], leaky_slope: float, products: torch.dtype = torch.float32):
        super().__init__()
        linears = [[m for m in net if isinstance(m, nn.Linear)] for net in nets]
        stacked = []
        for i in range(len(linears[0])):
            stacked += [torch.stack([lin[i].weight.detach() for lin in linears]),
                        torch.stack([lin[i].bias.detach() for lin in linears])[:, None, :]]
        self.params = nn.ParameterList(stacked)  # weight 0, bias 0, weight 1, ...: an mlp's order
        self.layers = tuple(zip(self.params[0::2], self.params[1::2]))  # (weight, bias) per layer
        self.slope = leaky_slope
        self._template = (copy.deepcopy(nets[0]),)  # a tuple: not a submodule
        # bfloat16: R's and V's passes keep their activations and gradients in bfloat16 (products with
        # float32 accumulation), from bfloat16 copies of the float32 weights and biases made once per
        # optimiser step (refresh); their logits, and every parameter and its gradient, are float32
        self.products, self.lowp = products, []
        self.refresh()

    @torch.no_grad()
    def refresh(self) -> None:
        """Remake the bfloat16 copies of the weights after they changed (a step, a load, a new batch)."""
        self.lowp = ([(w.to(self.products), b.to(self.products)) for w, b in self.layers]
                     if self.products != torch.float32 else [])

    def _layer(self, i: int) -> tuple[torch.Tensor, torch.Tensor]:
        """Layer i's weight and bias as its passes take them."""
        return self.lowp[i] if self.lowp else self.layers[i]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        layers = self.layers
        for i, (weight, bias) in enumerate(layers):
            if self.lowp:  # through autograd with the bfloat16 copy (_LowpProduct)
                x = _LowpProduct.apply(x, weight, self.lowp[i][0]) + bias
            else:
                x = _bmm(x, weight.mT, bias)
            if i < len(layers) - 1:
                x = F.leaky_relu(x, self.slope)
        return x

    @torch.no_grad()
    def logit_forward(self, x: torch.Tensor) -> list[torch.Tensor]:
        """The input (K, rows, in) and each layer's output, in the passes' dtype; the last is the
        logit, (K, rows, 1), float32."""
        outputs, n = [x.to(self.products) if self.lowp else x], len(self.layers)
        for i in range(n):
            weight, bias = self._layer(i)
            y = _bmm(outputs[-1], weight.mT).add_(bias)  # no bias copy, as baddbmm makes
            outputs.append(F.leaky_relu_(y, self.slope) if i < n - 1 else y.to(self.layers[i][0].dtype))
        return outputs

    @torch.no_grad()
    def logit_backward(self, grad_logit: torch.Tensor, outputs: list[torch.Tensor], weight_grads: bool = True,
                       input_cols: slice | None = None) -> torch.Tensor | None:
        """Backpropagate ``grad_logit`` (K, rows, 1) through the pass that gave ``outputs``.

        :param weight_grads: overwrite each parameter's ``.grad`` with its gradient (float32).
        :param input_cols: return the gradient in these columns of the input, (K, rows, len), float32;
            else None.
        """
        grad = grad_logit.to(self.products) if self.lowp else grad_logit
        for i in range(len(self.layers) - 1, 0, -1):
            if weight_grads:
                self._write_grads(i, grad, outputs[i])
            grad = _bmm(grad, self._layer(i)[0])
            # outputs[i] = leaky_relu(y) has the sign of y, so the slope is read off the output
            _leaky_relu_backward_(grad, outputs[i], self.slope)
        if weight_grads:
            self._write_grads(0, grad, outputs[0])
        if input_cols is None:
            return None
        return _bmm(grad, self._layer(0)[0][:, :, input_cols]).to(self.layers[0][0].dtype)

    def _write_grads(self, i: int, grad_out: torch.Tensor, x: torch.Tensor) -> None:
        """Layer i's weight and bias gradients into their (float32) ``.grad``, from its output gradient
        and input."""
        weight, bias = self.layers[i]
        for p in (weight, bias):
            if p.grad is None:  # first use, or after a change of the batch (which drops .grad)
                p.grad = torch.empty_like(p)
        if self.lowp:
            weight.grad.copy_(_bmm(grad_out.mT, x))
            bias.grad.copy_(torch.sum(grad_out, 1, keepdim=True, dtype=torch.float32))
        else:
            _bmm(grad_out.mT, x, out=weight.grad)
            torch.sum(grad_out, 1, keepdim=True, out=bias.grad)

    def member(self, k: int, params: Sequence[torch.Tensor] | None = None) -> nn.Sequential:
        """Member k's perceptron as an ``mlp`` (a copy), with ``params`` (stacked as ``self.params``)
        instead of its own if given."""
        params = list(self.params) if params is None else params
        net = copy.deepcopy(self._template[0]).to(self.params[0])
        net.load_state_dict({f"{i // 2 * 2}.{'bias' if i % 2 else 'weight'}": p[k, 0] if i % 2 else p[k]
                             for i, p in enumerate(params)})
        return net

    @torch.no_grad()
    def load_member(self, k: int, state: dict) -> None:
        """Load an ``mlp``'s state dict into member k."""
        for i, (weight, bias) in enumerate(self.layers):
            weight[k] = state[f"{2 * i}.weight"]
            bias[k, 0] = state[f"{2 * i}.bias"]
        self.refresh()


class _LowpProduct(torch.autograd.Function):
    """x @ W^T for stacked x (K, rows, in) and W (K, out, in), computed from W's bfloat16 copy, with the
    gradients in x and in the float32 W (its products in bfloat16 as well)."""

    @staticmethod
    def forward(ctx, x: torch.Tensor, weight: torch.Tensor, lowp: torch.Tensor) -> torch.Tensor:
        x_lowp = x.to(lowp.dtype)
        ctx.save_for_backward(x_lowp, lowp)
        return _bmm(x_lowp, lowp.mT).float()

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        x_lowp, lowp = ctx.saved_tensors
        grad_lowp = grad.to(lowp.dtype)
        return _bmm(grad_lowp, lowp).float(), _bmm(grad_lowp.mT, x_lowp).float(), None


LANES = 64  # a multiple of every vector loop's width (AVX-512: 2 x 16 floats)


def _per_member(fn, x: torch.Tensor) -> torch.Tensor:
    """``fn(x)`` for an elementwise ``fn`` (sigmoid, softplus) of a (K, ...) tensor, member k's part
    with the same bits whatever K.

    Those kernels compute the elements past a tensor's last full vector with scalar code that rounds
    otherwise; unless each member's part is a multiple of ``LANES`` long, it is padded to one.
    """
    block = x[0].numel()
    if block % LANES == 0:
        return fn(x)
    padded = F.pad(x.reshape(len(x), block), (0, LANES - block % LANES))
    return fn(padded)[:, :block].reshape(x.shape)


def _bmm(a: torch.Tensor, b: torch.Tensor, bias: torch.Tensor | None = None,
         out: torch.Tensor | None = None) -> torch.Tensor:
    """``torch.bmm(a, b)`` (``+ bias`` as ``torch.baddbmm``; into ``out`` if given) whose member k has
    the same bits whatever the number of members K.

    On the CPU a batch of one matrix-vector product, (1, rows, in) x (1, in, 1) or (1, 1, rows) x
    (1, rows, in), takes another kernel than K >= 2 do (max difference 2e-5 on R's and V's last
    layer), so a run trained alone would drift from the same run trained in a batch; such a batch of
    one is computed as a batch of two copies.
    """
    if a.shape[0] == 1 and 1 in (a.shape[1], b.shape[2]):
        a, b = a.expand(2, -1, -1), b.expand(2, -1, -1)
        y = (torch.bmm(a, b) if bias is None else torch.baddbmm(bias.expand(2, -1, -1), a, b))[:1]
        return y if out is None else out.copy_(y)
    if bias is not None:
        return torch.baddbmm(bias, a, b, out=out)
    return torch.bmm(a, b, out=out)


def _leaky_relu_backward_(grad: torch.Tensor, output: torch.Tensor, slope: float) -> None:
    """grad <- grad * (1 where output > 0, else slope), in place: the leaky ReLU's backward, read off
    its output (which has the sign of its input)."""
    if FAST["leaky_relu_backward"] is None:
        torch.where(output > 0, grad, grad * slope, out=grad)
    else:
        FAST["leaky_relu_backward"](grad, output, slope, True, grad_input=grad)


class StackedPolicy(BoundedPolicy):
    """K DPNs of one shape: states (K, rows, obs_dim) -> actions (K, rows, act_dim)."""

    def __init__(self, policies: Sequence[DeterministicPolicy], leaky_slope: float, low: np.ndarray,
                 high: np.ndarray, products: torch.dtype = torch.float32):
        super().__init__(low, high)
        self.net = StackedMLP([p.net for p in policies], leaky_slope, products)
        self._template = (copy.deepcopy(policies[0]),)  # a tuple: not a submodule

    def forward(self, states: torch.Tensor) -> torch.Tensor:
        return self.squash(self.net(states))

    def member(self, k: int, params: Sequence[torch.Tensor] | None = None) -> DeterministicPolicy:
        """Member k's policy as a ``DeterministicPolicy`` (a copy), with ``params`` if given."""
        policy = copy.deepcopy(self._template[0]).to(self.act_scale)
        policy.net = self.net.member(k, params)
        return policy

    def load_member(self, k: int, state: dict) -> None:
        """Load a ``DeterministicPolicy``'s state dict into member k."""
        self.net.load_member(k, {key.removeprefix("net."): v for key, v in state.items() if key.startswith("net.")})


def reward_grad_penalty(reward_net: StackedMLP, x_expert: torch.Tensor, x_learner: torch.Tensor,
                        u: torch.Tensor) -> torch.Tensor:
    """Per member, mean (||grad_x logit R(x)|| - 1)^2 at the interpolates x = u x_E + (1 - u) x_beta
    (beyond the paper: DAC's and WGAN-GP's penalty, on R's logit), (K,). ``x_*``: (K, N, obs_dim +
    act_dim); ``u``: (K, N, 1). Member k's value depends on member k's parameters only."""
    x = (u * x_expert + (1.0 - u) * x_learner).requires_grad_(True)
    (grad_x,) = torch.autograd.grad(reward_net(x).sum(), x, create_graph=True)
    return (grad_x.norm(dim=2) - 1.0).pow(2).mean(1)


def _optimizer_member(opt: torch.optim.Optimizer, k: int) -> dict:
    """Member k's part of the state of ``opt`` (over a ``StackedMLP``'s parameters: weight, bias,
    weight, ...), as a state dict of its own optimiser would hold it."""
    params = opt.param_groups[0]["params"]
    member = lambda i, t: (t[k, 0] if i % 2 else t[k]).clone()  # noqa: E731  (a bias is (K, 1, out))
    state = {i: {name: member(i, t) if t.shape == p.shape else t.clone() for name, t in opt.state[p].items()}
             for i, p in enumerate(params)}
    return {"state": state, "param_groups": [{**opt.defaults, "params": list(range(len(params)))}]}


@torch.no_grad()
def _load_optimizer_member(opt: torch.optim.Optimizer, k: int, saved: dict) -> None:
    """Load member k's part of ``opt``'s state: its per-parameter tensors (a step count is not one)."""
    for i, p in enumerate(opt.param_groups[0]["params"]):
        for name, t in opt.state[p].items():
            if t.shape == p.shape:
                t[k] = saved["state"][i][name].reshape(t[k].shape)


class DPIG:
    """The networks, buffers and optimisers of a batch of runs, and the update of Algorithm 1
    (lines 11-18) for all of them at once.

    :param cfg: the ``dpig`` section the members share (its ``obs_norm`` is each member's own).
    :param members: each run's variant, seed and ``obs_norm``; member k's networks start as a single
        run's with its seed (``torch.manual_seed(seed)``, then policy, R, V) and it draws from its own
        ``torch.Generator`` seeded with its seed.
    :param expert_states: B_E's states, raw, (n_E, obs_dim).
    :param expert_actions: B_E's actions, (n_E, act_dim).
    :param capacity: replay buffer size (the config's buffer_size, or fewer if the run is shorter).
    :param precision: the matrix products' (``common.precision``): float32, or bfloat16 operands with
        float32 accumulation (weights, optimiser state, losses and the rest stay float32).
    """

    def __init__(self, cfg: dict, members: Sequence[Member], task: str, expert_states: np.ndarray,
                 expert_actions: np.ndarray, capacity: int, device: torch.device, precision: str = "float32"):
        spec = get_task(task)
        self.cfg, self.members, self.device = cfg, list(members), device
        self.products = PRODUCTS[precision]
        slope = cfg["leaky_slope"]
        policies, reward_nets, screening_nets = [], [], []
        for m in self.members:
            torch.manual_seed(m.seed)
            policies.append(DeterministicPolicy(spec.obs_dim, spec.act_dim, cfg["policy_hidden"], slope,
                                                spec.action_low, spec.action_high))
            reward_nets.append(mlp(spec.obs_dim + spec.act_dim, cfg["reward_hidden"], 1, slope))
            screening_nets.append(mlp(spec.obs_dim, cfg["screening_hidden"], 1, slope))
        self.policy = StackedPolicy(policies, slope, spec.action_low, spec.action_high, self.products).to(device)
        self.reward_net = StackedMLP(reward_nets, slope, self.products).to(device)
        self.screening_net = StackedMLP(screening_nets, slope, self.products).to(device)
        self._refresh(self.policy.net, self.reward_net, self.screening_net)
        self.policy_opt = _rmsprop(self.policy.parameters(), cfg)
        self.reward_opt = _rmsprop(self.reward_net.parameters(), cfg)
        self.screening_opt = _rmsprop(self.screening_net.parameters(), cfg)
        self.normalizers = [ObsNormalizer.from_config(m.obs_norm, expert_states).to(device) for m in self.members]
        raw = torch.as_tensor(expert_states, device=device)
        with torch.no_grad():  # each member's B_E, in its own input scaling, (K, n_E, obs_dim)
            self.expert_states = torch.stack([norm(raw) for norm in self.normalizers])
        self.expert_actions = torch.as_tensor(expert_actions, device=device)
        self.buffer = ReplayBuffer(len(self.members), capacity, spec.obs_dim, spec.act_dim, device)
        # beyond the paper: an exponential moving average of the policy's weights, evaluated, never acted on
        self.avg_decay = cfg.get("policy_avg_decay")
        self.policy_avg = [torch.zeros_like(p) for p in self.policy.parameters()] if self.avg_decay else []
        self.generators = []
        for m in self.members:
            self.generators.append(torch.Generator(device=device))
            self.generators[-1].manual_seed(m.seed)
        n = cfg["batch_size"]  # -1 on the n expert rows, +1 on the n learner rows of the R and V steps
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
        penalty = self.cfg.get("reward_grad_penalty", 0.0) > 0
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
        neg_log_v = _per_member(F.softplus, -self.screening_net.logit_forward(states)[-1].squeeze(-1))  # -log sigmoid
        return torch.where(self.use_ssf[:, None], 1.0 / (neg_log_v + self.cfg["ssf_eps"]), ones)

    def update(self) -> torch.Tensor:
        """One update of R, V and the policy of every member (Algorithm 1, lines 11-18).

        Returns a (K, 4) tensor: reward loss -K_r, screening loss -K_v, policy loss -K_mu, mean v.
        """
        n = self.cfg["batch_size"]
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
        penalty = self.cfg["reward_grad_penalty"] * reward_grad_penalty(self.reward_net, x_e, x_b, u).sum()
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
        net.logit_backward(_per_member(torch.sigmoid, signed_logit).mul_(sign).div_(n), outputs)
        return _per_member(F.softplus, signed_logit).sum((1, 2)) / n

    @torch.no_grad()
    def _policy_loss_grad(self, s_k: torch.Tensor, action: torch.Tensor,
                          v: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """-K_mu = -mean v log R(s_k, a) at a = mu(s_k), (K,), and its gradient in a, (K, N, act_dim).

        Only the gradient in a is computed: R's parameters get none from this step.
        """
        outputs = self.reward_net.logit_forward(torch.cat([s_k, action], 2))
        logit = outputs[-1].squeeze(-1)
        loss = (v * _per_member(F.softplus, -logit)).mean(1)  # -log sigmoid(z) = softplus(-z)
        grad_logit = _per_member(torch.sigmoid, -logit).mul_(v).div_(-v.shape[1])  # d loss / dz
        return loss, self.reward_net.logit_backward(grad_logit[..., None], outputs, weight_grads=False,
                                                    input_cols=slice(s_k.shape[2], None))

    def member_state_dict(self, k: int) -> dict:
        """Member k's networks, optimisers and buffer, as a single run's checkpoint holds them."""
        return {"policy": self.policy.member(k).state_dict(), "reward_net": self.reward_net.member(k).state_dict(),
                "screening_net": self.screening_net.member(k).state_dict(),
                "policy_opt": _optimizer_member(self.policy_opt, k),
                "reward_opt": _optimizer_member(self.reward_opt, k),
                "screening_opt": _optimizer_member(self.screening_opt, k),
                "buffer": self.buffer.member_state_dict(k), "policy_avg": [a[k].clone() for a in self.policy_avg]}

    @torch.no_grad()
    def load_member_state_dict(self, k: int, state: dict) -> None:
        for name in ("policy", "reward_net", "screening_net", "buffer"):
            getattr(self, name).load_member(k, state[name])
        for avg, saved in zip(self.policy_avg, state["policy_avg"], strict=True):
            avg[k] = saved
        for name in ("policy_opt", "reward_opt", "screening_opt"):
            _load_optimizer_member(getattr(self, name), k, state[name])


def max_interactions(cfg: dict) -> int:
    """The run's budget: ``max_interactions``, or M episodes of the task's full length."""
    d = cfg["dpig"]
    return d["max_interactions"] or d["episodes"] * get_task(cfg["task"]).max_episode_steps


def build_agent(cfgs: Sequence[dict], dataset: Dataset) -> DPIG:
    """The fresh networks, optimisers and buffers of the runs ``cfgs`` (run configs that may differ
    in algo, seed and dpig.obs_norm only); a checkpoint's state loads into them."""
    expert_states, expert_actions = dataset.states_actions()
    cfg = cfgs[0]
    d = cfg["dpig"]
    members = [Member(c["algo"], c["seed"], c["dpig"]["obs_norm"]) for c in cfgs]
    return DPIG(d, members, cfg["task"], expert_states, expert_actions,
                min(d["buffer_size"], max_interactions(cfg)), torch.device(cfg["device"]),
                cfg.get("precision", "float32"))


class SharedClock:
    """Training time of a batch: each stretch of the process's CPU time is shared equally among the
    members training in it, and its wall time counts in full for each. Time between ``charge`` and
    ``start`` (evaluation, checkpoints) is not counted."""

    def start(self) -> None:
        self._cpu0, self._wall0 = time.process_time(), time.perf_counter()

    def charge(self, runs: Sequence[MemberRun]) -> None:
        """Count the time since ``start`` to ``runs``, the members that trained in it."""
        cpu, wall = time.process_time() - self._cpu0, time.perf_counter() - self._wall0
        for r in runs:
            r.cpu_s += cpu / len(runs)
            r.wall_s += wall


@dataclass
class MemberRun:
    """What belongs to one member's run besides its slice of the batch: its config, directory,
    environment, NumPy stream, counters, log and time."""

    cfg: dict
    run_dir: Path
    performance: dict
    np_rng: np.random.Generator
    counters: dict = field(default_factory=lambda: {"interactions": 0, "episodes": 0, "updates": 0})
    stats_n: int = 0
    cpu_s: float = 0.0
    wall_s: float = 0.0
    env: object = None
    obs: np.ndarray | None = None  # None: the next step starts an episode
    last_log: dict = field(default_factory=dict)
    last_ckpt: int = 0
    log: RunLog | None = None

    @property
    def tag(self) -> str:
        c = self.cfg
        return f"{c['algo']} {c['task']} ds{c['ds']} seed{c['seed']}"

    @property
    def ckpt_path(self) -> Path:
        return self.run_dir / "checkpoint.pt"

    def done(self) -> bool:
        return (self.counters["episodes"] >= self.cfg["dpig"]["episodes"]
                or self.counters["interactions"] >= max_interactions(self.cfg))

    def diverged(self, what: str) -> str:
        return (f"{self.tag}: non-finite {what} at interaction {self.counters['interactions']} "
                f"(update {self.counters['updates']}); last good checkpoint {self.ckpt_path}")


def train_batch(cfgs: Sequence[dict], run_dirs: Sequence[Path], dataset: Dataset, performance: dict) -> None:
    """Run Algorithm 1 for the runs ``cfgs`` at once, each into its run directory, each resuming from
    its own checkpoint if it has one.

    A member that diverges (a NaN or inf in a loss or an action) stops, its last good checkpoint
    kept; the others go on, and ``TrainingDiverged`` naming each stopped member is raised once they
    have finished.
    """
    d, task = cfgs[0]["dpig"], cfgs[0]["task"]
    spec, device = get_task(task), torch.device(cfgs[0]["device"])
    agent = build_agent(cfgs, dataset)
    runs = [MemberRun(cfg, Path(out), performance, np.random.default_rng(cfg["seed"]))
            for cfg, out in zip(cfgs, run_dirs)]
    stats_sum = torch.zeros(len(runs), len(STAT_NAMES), device=device)
    for k, r in enumerate(runs):
        r.log = RunLog(r.run_dir, extra_columns(d))
        if r.ckpt_path.exists():
            ckpt = torch.load(r.ckpt_path, weights_only=False)
            agent.load_member_state_dict(k, ckpt["agent"])
            set_rng_state(ckpt["rng"], r.np_rng, agent.generators[k])
            r.counters, stats_sum[k], r.stats_n = ckpt["counters"], ckpt["stats_sum"].to(device), ckpt["stats_n"]
            r.log = RunLog(r.run_dir, extra_columns(d), ckpt["rows"])
            r.cpu_s, r.wall_s = ckpt["clock"]
            print(f"[{r.tag}] resuming at {r.counters['interactions']} interactions")
        r.last_log = {"updates": r.counters["updates"], "wall": r.wall_s}
        r.last_ckpt = r.counters["interactions"]
    clock, errors = SharedClock(), []

    def log_row(k: int, r: MemberRun) -> None:
        returns = evaluate(task, agent.acting_policy(k), r.cfg["eval_episodes"], r.cfg["eval_seed"], device)
        means = (stats_sum[k] / r.stats_n).tolist() if r.stats_n else [float("nan")] * len(STAT_NAMES)
        row = {**r.counters, "cpu_time_s": round(r.cpu_s, 3), "wall_time_s": round(r.wall_s, 3),
               "return_mean": float(np.mean(returns)), "return_std": float(np.std(returns)),
               "prr": prr(float(np.mean(returns)), performance), **dict(zip(STAT_NAMES, means))}
        if agent.avg_decay:  # the same episodes as the policy's
            returns = evaluate(task, agent.averaged_policy(k, r.counters["updates"]), r.cfg["eval_episodes"],
                               r.cfg["eval_seed"], device)
            row.update(return_mean_avg=float(np.mean(returns)), prr_avg=prr(float(np.mean(returns)), performance))
        rate = (r.counters["updates"] - r.last_log["updates"]) / max(r.wall_s - r.last_log["wall"], 1e-9)
        r.last_log = {"updates": r.counters["updates"], "wall": r.wall_s}
        r.log.append(row, r.tag, rate)
        stats_sum[k], r.stats_n = 0.0, 0

    def checkpoint(k: int, r: MemberRun) -> None:
        save_checkpoint({"agent": agent.member_state_dict(k), "rng": rng_state(r.np_rng, agent.generators[k]),
                         "counters": dict(r.counters), "stats_sum": stats_sum[k].cpu(), "stats_n": r.stats_n,
                         "rows": r.log.rows, "clock": (r.cpu_s, r.wall_s)}, r.ckpt_path)
        r.last_ckpt = r.counters["interactions"]

    def finish(k: int, r: MemberRun) -> None:
        if r.log.rows[-1]["interactions"] != r.counters["interactions"]:
            log_row(k, r)
        save_deterministic_policy(r.run_dir / "policy.pt", agent.acting_policy(k), d["policy_hidden"],
                                  d["leaky_slope"])
        if agent.avg_decay:
            save_deterministic_policy(r.run_dir / AVERAGED_POLICY, agent.averaged_policy(k, r.counters["updates"]),
                                      d["policy_hidden"], d["leaky_slope"])
        r.log.finish()
        r.ckpt_path.unlink(missing_ok=True)

    def leave(gone: dict[int, str]) -> None:
        """Take the members ``gone`` (index -> why) out of the batch; a reason is an error."""
        nonlocal runs, stats_sum
        for k, why in gone.items():
            if runs[k].env is not None:
                runs[k].env.close()
            if why:
                errors.append(why)
                print(f"[{runs[k].tag}] stopped: {why}", file=sys.stderr, flush=True)
        if gone:
            keep = [k for k in range(len(runs)) if k not in gone]
            if keep:
                agent.keep(keep)
            runs, stats_sum = [runs[k] for k in keep], stats_sum[keep]

    for k, r in enumerate(runs):
        if not r.log.rows:
            log_row(k, r)
    for k, r in enumerate(runs):
        if r.done():  # killed after its last checkpoint, before it finished
            finish(k, r)
    leave({k: "" for k, r in enumerate(runs) if r.done()})
    for r in runs:
        r.env = make_env(task)
    clock.start()
    while runs:
        for r in runs:
            if r.obs is None:
                r.obs, _ = r.env.reset(seed=r.cfg["seed"] * 1_000_000 + TRAIN_SEED_OFFSET + r.counters["episodes"])
        states, actions = agent.act(np.stack([r.obs for r in runs]))
        if d["action_noise"] > 0:
            noise = np.stack([r.np_rng.normal(0.0, d["action_noise"], size=spec.act_dim) for r in runs])
            actions = torch.clamp(actions + torch.as_tensor(noise.astype(np.float32), device=device),
                                  -spec.action_bound, spec.action_bound)
        actions_np = actions.cpu().numpy()
        bad = {k: r.diverged("action") for k, r in enumerate(runs) if not np.isfinite(actions_np[k]).all()}
        if bad:
            clock.charge(runs)
            keep = [k for k in range(len(runs)) if k not in bad]
            states, actions, actions_np = states[keep], actions[keep], actions_np[keep]
            leave(bad)
            clock.start()
            if not runs:
                break
        ended = []
        for k, r in enumerate(runs):
            r.obs, _, terminated, truncated, _ = r.env.step(actions_np[k])
            ended.append(terminated or truncated)
            r.counters["interactions"] += 1
            r.counters["episodes"] += ended[k]
            if ended[k]:
                r.obs = None
        agent.buffer.add(states, actions)  # Algorithm 1, line 10: the pair (s_t, a_t)
        stats = agent.update()
        stats_sum += stats
        for r in runs:
            r.counters["updates"] += 1
            r.stats_n += 1
        bad = {}
        if not torch.isfinite(stats).all():
            for k, finite in enumerate(torch.isfinite(stats).tolist()):
                if not all(finite):
                    bad[k] = runs[k].diverged(", ".join(n for n, f in zip(STAT_NAMES, finite) if not f))
        due_ckpt = [ended[k] and r.counters["interactions"] - r.last_ckpt >= d["checkpoint_every"]
                    for k, r in enumerate(runs)]
        due_log = [r.counters["interactions"] % r.cfg["eval_every"] == 0 for r in runs]
        if not (bad or any(due_ckpt) or any(due_log) or any(r.done() for r in runs)):
            continue
        clock.charge(runs)  # evaluation and checkpoints are not training
        for k, r in enumerate(runs):
            if k in bad:
                continue
            if due_log[k]:
                log_row(k, r)
            if due_ckpt[k]:
                checkpoint(k, r)
            if r.done():
                finish(k, r)
        leave({**{k: "" for k, r in enumerate(runs) if r.done() and k not in bad}, **bad})
        clock.start()
    if errors:
        raise TrainingDiverged("; ".join(errors))
