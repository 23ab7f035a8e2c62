"""The stacked networks of a batch: K perceptrons of one shape side by side, each layer one ``bmm``
for all members, with hand-written backward passes, and the kernels that keep a member's bits
independent of its batch (``_bmm``, ``per_member``)."""

from __future__ import annotations

import copy
from collections.abc import Sequence

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from algos.harness.networks import BoundedPolicy, DeterministicPolicy
from algos.methods.dpig.optim import FAST



class StackedMLP(nn.Module):
    """K leaky-ReLU perceptrons of one shape (``mlp``), side by side: layer i's weight is (K, out, in),
    its bias (K, 1, out); inputs and outputs are (K, rows, features).

    ``forward`` goes through autograd (the policy, the gradient penalty). R and V use ``logit_forward``
    and ``logit_backward``, the same passes written by hand: the weight gradients are written into
    the parameters' ``.grad``, allocated once (autograd allocates them anew each step), activations
    and their backward are computed in place, and only the gradients a step needs are computed.
    ``tests/test_dpig_gradients.py`` checks both passes against autograd.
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


def per_member(fn, x: torch.Tensor) -> torch.Tensor:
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


def stacked_actor(acting: Sequence[nn.Sequential], leaky_slope: float, products: torch.dtype = torch.float32):
    """(P, E, obs_dim) raw observations -> (P, E, act_dim) actions of P acting policies (each an
    ``ObsNormalizer`` and a ``DeterministicPolicy``, as ``DPIG.acting_policy``) in one pass on the CPU,
    NumPy in and out: evaluation steps the episodes of all of them together
    (``algos.data.experts.rollout_stacked``). Policy p's actions have the same bits whatever the
    other policies and P (``_bmm``, ``per_member``)."""
    mean = torch.stack([a[0].mean.cpu() for a in acting])[:, None]
    std = torch.stack([a[0].std.cpu() for a in acting])[:, None]
    net = StackedMLP([copy.deepcopy(a[1].net).cpu() for a in acting], leaky_slope, products)
    center, scale = acting[0][1].act_center.cpu(), acting[0][1].act_scale.cpu()

    @torch.no_grad()
    def act(obs: np.ndarray) -> np.ndarray:
        x = (torch.as_tensor(obs, dtype=torch.float32) - mean) / std
        return (center + scale * per_member(torch.tanh, net(x))).numpy()

    return act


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
