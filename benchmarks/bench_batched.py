"""Batched DPIG training: aggregate interactions per second of K runs trained as one batch
(``algos.methods.dpig.train_batch``) against the same runs trained one after another, measured side by side.

Interactions per second of training: environment steps plus updates (one of each per interaction),
evaluation and checkpoints excluded (the runs' own ``wall_time_s``). The runs are Hopper runs of the
preset's widths, their variants cycling through ours, ours_nossf and ours_int and their seeds
counting up, on synthetic expert data (the update's cost does not depend on the data's values). The
single runs are ``--singles`` of the batch's members (the first ones), each run alone: independent
runs, so their aggregate rate is their interactions over their summed training time. Each round
times the batch and then the single runs; the ratio is the median over rounds of each round's own
ratio (robust to a shared machine's drift), the rates are the best round's.

    python -m benchmarks.bench_batched [--ks 1,3,9] [--widths laptop,paper] [--threads 1]
        [--interactions 300] [--paper-interactions 100] [--singles 3] [--rounds 2] [--device cpu]
        [--precision float32|bfloat16|float32,bfloat16] [--breakdown]

``--breakdown`` also times, for each K, the three parts of a batch's training step apart: the
update of all members (the kernels), the policies' act (observations to the device, the forward,
actions back: the transfers), and K environments' steps on the CPU; their milliseconds per batch
step say what bounds the rate.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from algos.core.config import run_config
from algos.core.settings import RunSettings
from algos.core.tasks import get_task, make_env
from algos.data.datasets import Dataset, Trajectory
from algos.harness.context import float_mode
from algos.methods.dpig import build_agent, train_batch
from algos.run import run_settings
from benchmarks.bench_dpig_update import time_it

VARIANTS = ("ours", "ours_nossf", "ours_int")
TASK = "hopper"


def synthetic_dataset():
    """What ``train_batch`` reads of a dataset: 25 trajectories of 1,000 random state-action pairs (the
    update's cost does not depend on the data's values)."""
    spec, rng = get_task(TASK), np.random.default_rng(0)
    trajectories = tuple(Trajectory(rng.normal(size=(1001, spec.obs_dim)).astype(np.float32),
                                    np.tanh(rng.normal(size=(1000, spec.act_dim))).astype(np.float32),
                                    np.zeros(1000, np.float32), False, True) for _ in range(25))
    return Dataset(TASK, trajectories, {})


PERFORMANCE = {"random": {"mean": 0.0}, "expert": {"mean": 1.0}}


def configs(preset: str, k: int, interactions: int, device: str, precision: str = "float32") -> list[RunSettings]:
    overrides = [f"dpig.max_interactions={interactions}", f"common.eval_every={interactions}",
                 "common.eval_episodes=1", "dpig.checkpoint_every=1000000000", f"common.device={device}",
                 f"common.precision={precision}"]
    return [run_settings({**run_config(preset, VARIANTS[i % 3], TASK, 4, i // 3, overrides), "threads": 1})
            for i in range(k)]


def training_seconds(settings: list[RunSettings]) -> float:
    """Wall seconds of training of the runs ``settings`` as one batch (evaluation excluded)."""
    with tempfile.TemporaryDirectory() as tmp:
        dirs = [Path(tmp) / f"run{i}" for i in range(len(settings))]
        for d in dirs:
            d.mkdir()
        with float_mode(settings[0].common.flush_denormal):
            train_batch(settings, dirs, synthetic_dataset(), PERFORMANCE)
        return float(pd.read_csv(dirs[0] / "log.csv")["wall_time_s"].iloc[-1])


def measure(preset: str, k: int, interactions: int, singles: int, rounds: int, device: str,
            precision: str = "float32") -> dict:
    """The batch (in ``precision``) against float32 single runs, interleaved round by round."""
    settings = configs(preset, k, interactions, device, precision)
    alone = configs(preset, k, interactions, device)[:min(singles, k)]
    batch_rates, single_rates = [], []
    for _ in range(rounds):
        batch_rates.append(k * interactions / training_seconds(settings))
        single_rates.append(len(alone) * interactions / sum(training_seconds([run]) for run in alone))
    return {"batch": max(batch_rates), "single": max(single_rates),
            "ratio": statistics.median(b / s for b, s in zip(batch_rates, single_rates))}


def breakdown(preset: str, k: int, steps: int, device: str) -> dict:
    """Milliseconds per batch step of its parts: ``update`` (all K members' R, V and policy steps),
    ``act`` (K observations to the device, the policies, the actions back to NumPy) and ``env`` (K
    Hopper steps, resets included)."""
    settings = configs(preset, k, steps, device)
    agent = build_agent(settings, synthetic_dataset())
    spec = get_task(TASK)
    fill = min(1000, agent.buffer.states.shape[1])
    for _ in range(fill):  # a buffer to sample from
        agent.buffer.add(torch.randn(k, spec.obs_dim, device=device), torch.rand(k, spec.act_dim, device=device))
    obs = np.random.default_rng(0).normal(size=(k, spec.obs_dim)).astype(np.float32)
    envs = [make_env(TASK) for _ in range(k)]
    for i, env in enumerate(envs):
        env.reset(seed=i)
    zero = np.zeros(spec.act_dim, dtype=np.float32)

    def env_step() -> None:
        for env in envs:
            _, _, terminated, truncated, _ = env.step(zero)
            if terminated or truncated:
                env.reset()

    with float_mode(settings[0].common.flush_denormal):
        parts = {"update": time_it(agent.update, steps, device) * 1000,
                 "act": time_it(lambda: agent.act(obs)[1].cpu().numpy(), steps, device) * 1000,
                 "env": time_it(env_step, steps, "cpu") * 1000}
    for env in envs:
        env.close()
    return parts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ks", default="1,3,9", help="batch sizes K (27 as well: --ks 1,3,9,27)")
    parser.add_argument("--widths", default="laptop,paper", help="presets whose widths to use")
    parser.add_argument("--threads", default="1", help="torch thread counts (e.g. 1,2)")
    parser.add_argument("--interactions", type=int, default=300, help="interactions per run (laptop widths)")
    parser.add_argument("--paper-interactions", type=int, default=100, help="interactions per run (paper widths)")
    parser.add_argument("--singles", type=int, default=3, help="single runs timed per K (the batch's first members)")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--device", default="cpu", help="cpu or cuda (the environments stay on the CPU)")
    parser.add_argument("--precision", default="float32",
                        help="the batches' products: float32, bfloat16, or both (float32,bfloat16); the single "
                             "runs they are compared with are float32")
    parser.add_argument("--breakdown", action="store_true",
                        help="also time the update, act and environment steps of each K apart")
    args = parser.parse_args()
    ks = [int(k) for k in args.ks.split(",")]
    print(f"device {args.device}, torch {torch.__version__}, Hopper, {args.rounds} rounds; "
          f"interactions/s of training (env steps + updates, evaluation excluded)")
    precisions = args.precision.split(",")
    print(f"{'widths':<8}{'batch':>9}{'threads':>8}{'K':>5}{'batch int/s':>13}{'fp32 single int/s':>19}"
          f"{'x single':>10}")
    results = {}
    training_seconds(configs("smoke", 1, 20, args.device))  # warm-up: first calls, allocations
    for preset in args.widths.split(","):
        n = args.paper_interactions if preset == "paper" else args.interactions
        for threads in (int(t) for t in args.threads.split(",")):
            torch.set_num_threads(threads)
            for k in ks:
                for precision in precisions:
                    results[preset, threads, k, precision] = r = measure(preset, k, n, args.singles, args.rounds,
                                                                         args.device, precision)
                    print(f"{preset:<8}{precision:>9}{threads:>8}{k:>5}{r['batch']:>13.1f}{r['single']:>19.1f}"
                          f"{r['ratio']:>10.2f}", flush=True)
    print("(x single: median over rounds of the round's batch rate / single-run rate)")
    if args.breakdown:
        print("\nms per batch step: update (kernels), act (transfers and the policies), env (K CPU steps); "
              "the bound is K / their sum, in interactions/s")
        print(f"{'widths':<8}{'threads':>8}{'K':>5}{'update':>9}{'act':>8}{'env':>8}{'bound int/s':>13}")
        for preset in args.widths.split(","):
            n = args.paper_interactions if preset == "paper" else args.interactions
            for threads in (int(t) for t in args.threads.split(",")):
                torch.set_num_threads(threads)
                for k in ks:
                    b = breakdown(preset, k, n, args.device)
                    print(f"{preset:<8}{threads:>8}{k:>5}{b['update']:>9.2f}{b['act']:>8.2f}{b['env']:>8.2f}"
                          f"{k / sum(b.values()) * 1000:>13.1f}", flush=True)
    for (preset, threads, k), target in ((("laptop", 1, 9), 2.5), (("paper", 1, max(ks)), 1.0)):
        if (preset, threads, k, "float32") in results:
            ratio = results[preset, threads, k, "float32"]["ratio"]
            print(f"headline: {preset} widths, K = {k}, {threads} thread: {ratio:.2f}x the single runs' "
                  f"aggregate rate (target {target}x: {'met' if ratio >= target else 'not met'})")
    if ("laptop", 1, 9, "bfloat16") in results:
        ratio = results["laptop", 1, 9, "bfloat16"]["ratio"]
        print(f"bfloat16 batch over float32 single runs (laptop widths, K = 9, 1 thread): {ratio:.2f}x "
              f"(target 2.5x: {'met' if ratio >= 2.5 else 'not met'})")


if __name__ == "__main__":
    main()
