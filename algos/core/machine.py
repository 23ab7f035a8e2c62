"""The kind of CPU a run trains on, as its ``config.yaml`` records it (``machines``): CPU times, and the
bytes of what a run computes, compare only between runs on one kind of CPU."""

from __future__ import annotations

import platform
from pathlib import Path

# the widest vector instruction set of an x86 CPU's /proc/cpuinfo flags, widest first
VECTOR_SETS = (("amx_bf16", "AMX"), ("avx512_bf16", "AVX-512 with BF16"), ("avx512f", "AVX-512"), ("avx2", "AVX2"))


def read_cpuinfo() -> str:
    """``/proc/cpuinfo``'s text, or "" where there is none."""
    try:
        return Path("/proc/cpuinfo").read_text()
    except OSError:
        return ""


def _field(cpuinfo: str, name: str) -> str | None:
    for line in cpuinfo.splitlines():
        key, _, value = line.partition(":")
        if key.strip() == name:
            return value.strip()
    return None


def cpu_kind(cpuinfo: str | None = None) -> str:
    """This CPU in words: its model name and its widest vector instruction set, e.g. "AMD EPYC, AVX2"
    (``cpuinfo``: a ``/proc/cpuinfo`` text, default this machine's)."""
    cpuinfo = read_cpuinfo() if cpuinfo is None else cpuinfo
    model = _field(cpuinfo, "model name") or platform.processor() or platform.machine() or "unknown CPU"
    flags = set((_field(cpuinfo, "flags") or "").split())
    widest = next((name for flag, name in VECTOR_SETS if flag in flags), None)
    return f"{model}, {widest}" if widest else model


NOT_RECORDED = "not recorded"  # the CPU of a run's part trained before machines were recorded


def machines_after(recorded: list[str] | None, now: str) -> list[str]:
    """The kinds of CPU a run has trained on, in order, once it trains on ``now``: ``recorded`` (the
    ``machines`` of the run it resumes; None for a fresh run, or ``[NOT_RECORDED]`` for one resumed from
    before they were recorded) and ``now``, each stretch once."""
    recorded = list(recorded or [])
    return recorded if recorded and recorded[-1] == now else [*recorded, now]
