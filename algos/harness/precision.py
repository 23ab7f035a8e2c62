"""``common.precision``: which products run in bfloat16, and whether the hardware multiplies bfloat16
natively (emulated, bfloat16 would be slower than float32)."""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from algos.core.machine import read_cpuinfo


BF16_FLAGS = {"x86_64": ("avx512_bf16", "amx_bf16"), "aarch64": ("bf16",)}  # /proc/cpuinfo flags


def bfloat16_missing(device: str, cpuinfo: str | None = None) -> str | None:
    """None where ``device`` multiplies bfloat16 matrices natively, else what it lacks, in words.

    CPU: an x86 CPU needs AVX512_BF16 or AMX-BF16, an Arm CPU the BF16 extension (the flags of
    ``/proc/cpuinfo``, or ``cpuinfo``'s text); CUDA: compute capability 8 or newer.
    """
    if device == "cuda":
        return None if torch.cuda.is_bf16_supported(including_emulation=False) else "this GPU has none (compute capability below 8)"
    import platform

    machine = platform.machine()
    cpuinfo = read_cpuinfo() if cpuinfo is None else cpuinfo
    flags = set(cpuinfo.replace(":", " ").split())
    wanted = BF16_FLAGS.get(machine, BF16_FLAGS["x86_64"])
    if flags & set(wanted):
        return None
    return f"this CPU ({machine}) has none of the instruction sets {' or '.join(w.upper() for w in wanted)}"


PRODUCTS = {"float32": torch.float32, "bfloat16": torch.bfloat16}  # common.precision -> the products' dtype


class LowpLinear(nn.Linear):
    """A linear layer whose product takes bfloat16 (or another dtype's) operands and gives float32,
    the bias added in float32: how a ``common.precision: bfloat16`` run's policy acts."""

    products: torch.dtype = torch.bfloat16

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return F.linear(x.to(self.products), self.weight.to(self.products)).float() + self.bias


def lowp_products(module: nn.Module, products: torch.dtype) -> nn.Module:
    """``module`` with its linear layers' products in ``products`` (unchanged for float32)."""
    if products == torch.float32:
        return module
    for layer in module.modules():
        if type(layer) is nn.Linear:
            layer.__class__ = LowpLinear
            layer.products = products
    return module
