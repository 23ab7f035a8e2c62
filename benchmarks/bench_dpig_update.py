"""DPIG update speed: updates/s at the paper's and the laptop preset's widths, against the FLOP floor.

For each width it prints the FLOPs of one update counted from the layer sizes, the floor time (every
matrix product of the update timed on its own, at its own shape, in this run), the measured time of
``DPIG.update``, the plain literal Algorithm 1 of
``tests/plain_dpig.py``, utilisation = floor / measured, and the speed-up over the plain update.
The row "all nets 2x8" is the same update with tiny nets: its time is the fixed cost of one update
(Python, operator dispatch, sampling), whatever the widths.
Then (CPU, one thread), at the paper's widths, where the time of one update goes (torch.profiler's self CPU time):
the matrix products as they run inside the update, the optimiser kernels, and everything else.

With ``--precision float32,bfloat16``, for the paper's and the laptop's widths, float32 and bfloat16
products side by side in interleaved rounds: ms per update, the bfloat16 floor (every product of one
update timed alone with bfloat16 operands), the utilisation of that floor, where a bfloat16 update's
time goes, and the headline ``bfloat16 over float32 (paper widths, 1 thread): N.NNx``.

    python -m benchmarks.bench_dpig_update [--threads 1] [--device cpu] [--repeats 30] [--rounds 5]
        [--precision float32|float32,bfloat16]
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace

import numpy as np
import torch

from algos.core.config import run_config
from algos.core.settings import build_section
from algos.data.inputs import standardisation
from algos.methods.dpig import DPIG, DpigSettings, Member
from tests.plain_dpig import plain_copy, plain_update


def make_agent(preset: str, task: str, device: str, hidden: list[int] | None = None,
               precision: str = "float32") -> DPIG:
    """``ours`` with ``preset``'s settings (or every net ``hidden`` wide) and full buffers."""
    dpig = build_section(DpigSettings, run_config(preset, "ours", task, 4, 0)["dpig"], "dpig")
    if hidden:
        widths = tuple(hidden)
        dpig = replace(dpig, policy_hidden=widths, reward_hidden=widths, screening_hidden=widths)
    rng = np.random.default_rng(0)
    from algos.core.tasks import get_task

    spec = get_task(task)
    states = rng.normal(size=(4000, spec.obs_dim)).astype(np.float32)
    actions = np.tanh(rng.normal(size=(4000, spec.act_dim))).astype(np.float32)
    agent = DPIG(dpig, [Member("ours", 0, dpig.obs_norm)], task, states, actions, 10000, torch.device(device),
                 precision, stats=[standardisation(dpig.obs_norm, states)])
    for s in rng.normal(size=(5000, spec.obs_dim)).astype(np.float32):
        agent.buffer.add(torch.as_tensor(s, device=device)[None], torch.zeros(1, spec.act_dim, device=device))
    return agent


def gemm_shapes(agent: DPIG) -> list[tuple[int, int, int]]:
    """(m, k, n) of every matrix product one update does (m x k times k x n)."""
    n = agent.dpig.batch_size
    shapes = []

    def net(layers, rows, weight_grads, input_grad_first):
        linears = [m for m in layers.modules() if isinstance(m, torch.nn.Linear)]
        for i, lin in enumerate(linears):
            fan_in, fan_out = lin.in_features, lin.out_features
            shapes.append((rows, fan_in, fan_out))  # forward
            if weight_grads:
                shapes.append((fan_in, rows, fan_out))  # grad of the weight: x^T @ grad_out
            if i > 0 or input_grad_first:
                shapes.append((rows, fan_out, fan_in))  # grad of the input: grad_out @ W

    reward_net, screening_net = agent.reward_net.member(0), agent.screening_net.member(0)
    net(reward_net, 2 * n, True, False)  # Eq. (9) step over expert + learner rows
    net(screening_net, 2 * n, True, False)  # Eq. (10) step
    net(reward_net, n, False, True)  # policy step: R forward and grad w.r.t. the action
    net(screening_net, n, False, False)  # v(s_k), forward only
    net(agent.policy.member(0).net, n, True, False)  # policy forward and backward
    return shapes


def time_it(fn, repeats: int, device: str) -> float:
    """Mean seconds per call of ``fn`` over ``repeats`` calls (after 3 warm-up calls)."""
    for _ in range(3):
        fn()
    if device == "cuda":
        torch.cuda.synchronize()
    t0 = time.perf_counter()
    for _ in range(repeats):
        fn()
    if device == "cuda":
        torch.cuda.synchronize()
    return (time.perf_counter() - t0) / repeats


def floor_time(shapes, repeats: int, device: str, dtype: torch.dtype = torch.float32) -> float:
    """The sum over the update's products of each product's own measured time (operands in ``dtype``)."""
    total = 0.0
    for m, k, n in shapes:
        a, b = torch.randn(m, k, device=device, dtype=dtype), torch.randn(k, n, device=device, dtype=dtype)
        total += time_it(lambda a=a, b=b: a @ b, repeats, device)
    return total


def measure(agent: DPIG, rounds: int, repeats: int, device: str) -> dict[str, float]:
    """Floor, fast and plain seconds per update (each the best of ``rounds`` interleaved rounds),
    and utilisation and speed-up over plain: the median over rounds of each round's own ratio.

    The ratios are taken within a round (a few seconds), so they hold on a machine whose speed
    drifts from minute to minute, as a shared VM's does.
    """
    shapes, plain_agent = gemm_shapes(agent), plain_copy(agent)
    times = [(floor_time(shapes, repeats, device), time_it(agent.update, repeats, device),
              time_it(lambda: plain_update(plain_agent), repeats, device)) for _ in range(rounds)]
    floor, fast, plain = (min(column) for column in zip(*times))
    return {"floor": floor, "fast": fast, "plain": plain,
            "util": statistics.median(f / x for f, x, _ in times),
            "x_plain": statistics.median(p / x for _, x, p in times)}


PRODUCTS = ("aten::mm", "aten::addmm", "aten::bmm", "aten::baddbmm")
CASTS = ("aten::to", "aten::_to_copy", "aten::copy_")  # bfloat16: the operands' casts
OPTIMISER = ("aten::_fused_adam_",)


def breakdown(agent: DPIG, updates: int) -> dict[str, float]:
    """Self CPU seconds per update of the matrix products, the optimiser kernels and the rest.

    The profiler adds its own per-operation cost, which lands in "everything else"; the
    ``profiled total`` row shows how much.
    """
    from torch.profiler import ProfilerActivity, profile

    for _ in range(3):
        agent.update()
    with profile(activities=[ProfilerActivity.CPU]) as prof:
        for _ in range(updates):
            agent.update()
    self_s = {e.key: e.self_cpu_time_total / 1e6 / updates for e in prof.key_averages()}
    products = sum(t for k, t in self_s.items() if k in PRODUCTS)
    optimiser = sum(t for k, t in self_s.items() if k in OPTIMISER)
    casts = sum(t for k, t in self_s.items() if k in CASTS)
    total = sum(self_s.values())
    return {"matrix products (in the update)": products, "optimiser kernels": optimiser,
            "casts and copies": casts, "everything else": total - products - optimiser - casts,
            "profiled total": total}


def compare_precisions(rounds: int, repeats: int, device: str, threads: int) -> None:
    """float32 against bfloat16 updates, interleaved, at the paper's and the laptop's widths."""
    print(f"\n{'widths':<22}{'fp32 ms':>9}{'bf16 ms':>9}{'bf16 floor':>11}{'bf16 util':>10}{'bf16/fp32':>10}")
    agents = {}
    for preset, label in (("paper", "paper (RN/SSN 2x1000)"), ("laptop", "laptop (RN/SSN 2x256)")):
        fp32, bf16 = (make_agent(preset, "hopper", device, precision=p) for p in ("float32", "bfloat16"))
        agents[preset] = bf16
        shapes = gemm_shapes(fp32)
        rows = [(time_it(fp32.update, repeats, device), time_it(bf16.update, repeats, device),
                 floor_time(shapes, repeats, device, torch.bfloat16)) for _ in range(rounds)]
        t32, t16, floor = (min(c) for c in zip(*rows))
        speedup = statistics.median(a / b for a, b, _ in rows)
        util = statistics.median(f / b for _, b, f in rows)
        print(f"{label:<22}{t32 * 1e3:9.2f}{t16 * 1e3:9.2f}{floor * 1e3:11.2f}{util:10.2f}{speedup:9.2f}x")
        if preset == "paper":
            headline = speedup
    print("(ms: best round; util and the ratio: median over rounds of each round's own)")
    if device == "cpu" and threads == 1:
        print("\nwhere one bfloat16 update's time goes at the paper's widths (profiled)")
        for name, seconds in breakdown(agents["paper"], 4 * repeats).items():
            print(f"  {name:<34}{seconds * 1e3:8.2f} ms")
    print(f"\nbfloat16 over float32 (paper widths, {threads} thread{'s' * (threads > 1)}): {headline:.2f}x")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--repeats", type=int, default=30, help="calls per timed block")
    parser.add_argument("--rounds", type=int, default=5, help="interleaved rounds: best time, median ratio")
    parser.add_argument("--precision", default="float32",
                        help="float32, or float32,bfloat16 to time bfloat16 products beside float32 ones")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    print(f"device {args.device}, torch threads {args.threads}, torch {torch.__version__}")
    print(f"{'widths':<22}{'GFLOP':>7}{'floor ms':>10}{'GFLOP/s':>9}{'fast ms':>9}{'plain ms':>10}"
          f"{'util':>7}{'x plain':>9}{'updates/s':>11}")
    agents, times = {}, {}
    for preset, label, hidden in (("paper", "paper (RN/SSN 2x1000)", None),
                                  ("laptop", "laptop (RN/SSN 2x256)", None),
                                  ("tiny", "all nets 2x8", [8, 8])):
        agents[preset] = agent = make_agent("paper" if hidden else preset, "hopper", args.device, hidden)
        flops = sum(2.0 * m * k * n for m, k, n in gemm_shapes(agent))
        times[preset] = t = measure(agent, args.rounds, args.repeats, args.device)
        print(f"{label:<22}{flops / 1e9:7.3f}{t['floor'] * 1e3:10.2f}{flops / t['floor'] / 1e9:9.1f}"
              f"{t['fast'] * 1e3:9.2f}{t['plain'] * 1e3:10.2f}{t['util']:7.2f}{t['x_plain']:9.2f}"
              f"{1 / t['fast']:11.1f}")
    print("(ms: best round; util and x plain: median over rounds of each round's ratio)")
    paper = times["paper"]
    if args.device == "cpu" and args.threads == 1:  # the profiler sums CPU time over threads
        parts = breakdown(agents["paper"], 4 * args.repeats)
        print(f"\nwhere one update's time goes at the paper's widths (profiled; unprofiled "
              f"{paper['fast'] * 1e3:.2f} ms)")
        for name, seconds in parts.items():
            print(f"  {name:<34}{seconds * 1e3:8.2f} ms")
        products = parts["matrix products (in the update)"]
        print(f"  {'in-update products / their floor':<34}{products / paper['floor']:8.2f}")
        print(f"  {'an update of 2x8 nets (fixed cost)':<34}{times['tiny']['fast'] * 1e3:8.2f} ms")
    print(f"\nheadline (paper widths): utilisation {paper['util']:.0%} of the FLOP floor, "
          f"{paper['x_plain']:.2f}x the plain Algorithm 1, {1 / paper['fast']:.1f} updates/s")
    if "bfloat16" in args.precision.split(","):
        compare_precisions(args.rounds, args.repeats, args.device, args.threads)


if __name__ == "__main__":
    main()
