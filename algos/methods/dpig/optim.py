"""The optimisers of the Ours family, over stacked (K, ...) parameters: PyTorch's RMSProp computed by
the fused Adam kernel, and TensorFlow 1's RMSProp; a member's part of an optimiser's state."""

from __future__ import annotations

import torch

from algos.methods.dpig.settings import DpigSettings

# Private torch kernels the update uses where this torch has them (chosen at import), each with a
# public fallback that computes the same step; tests/test_dpig_algorithm.py runs the update both ways.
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
    the 2x1000 nets; ``tests/test_dpig_algorithm.py`` checks that both give the same parameters.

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


def make_optimizer(params, dpig: DpigSettings) -> torch.optim.Optimizer:
    """The ``optimizer`` of the ``dpig`` section, with its learning rate, decay and epsilon."""
    return OPTIMIZERS[dpig.optimizer](params, lr=dpig.lr, alpha=dpig.rms_decay, eps=dpig.rms_eps)


def optimizer_member(opt: torch.optim.Optimizer, k: int) -> dict:
    """Member k's part of the state of ``opt`` (over a ``StackedMLP``'s parameters: weight, bias,
    weight, ...), as a state dict of its own optimiser would hold it."""
    params = opt.param_groups[0]["params"]
    member = lambda i, t: (t[k, 0] if i % 2 else t[k]).clone()  # noqa: E731  (a bias is (K, 1, out))
    state = {i: {name: member(i, t) if t.shape == p.shape else t.clone() for name, t in opt.state[p].items()}
             for i, p in enumerate(params)}
    return {"state": state, "param_groups": [{**opt.defaults, "params": list(range(len(params)))}]}


@torch.no_grad()
def load_optimizer_member(opt: torch.optim.Optimizer, k: int, saved: dict) -> None:
    """Load member k's part of ``opt``'s state: its per-parameter tensors (a step count is not one)."""
    for i, p in enumerate(opt.param_groups[0]["params"]):
        for name, t in opt.state[p].items():
            if t.shape == p.shape:
                t[k] = saved["state"][i][name].reshape(t[k].shape)
