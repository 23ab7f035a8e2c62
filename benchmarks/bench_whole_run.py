"""What a real Ours run pays per interaction, evaluation included, against the update's FLOP floor,
and where the time goes.

Trains ``ours`` on Hopper ds 4 with the ``six_tasks`` settings (the laptop widths: reward and
screening nets 2x256, policy 2x100; evaluation every 5,000 interactions on 10 episodes of the policy
and 10 of the averaged policy) for ``--interactions`` interactions, as a single run and as a batch of
3 seeds, in a temporary directory, and times every part of the run (process CPU time): the update,
the policies' acting, the training environments' steps and resets, the replay buffer, evaluation,
logging, checkpoints and the final policy, and the rest. The FLOP floor of one update is measured in
the same process (every matrix product of the update timed alone at its own shape:
``bench_dpig_update.floor_time``); a member-interaction is one environment step and one update.

The evaluation share of a run at the ``six_tasks`` settings is measured late in a run, where most of a
long run's interactions are: one evaluation (the 10 + 10 episodes) of the committed six_tasks Hopper
Ours policy (seed 0, mostly full-length episodes) against 5,000 member-interactions of the batch's
measured training cost.

    python -m benchmarks.bench_whole_run [--interactions 10000] [--threads 1]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections import defaultdict
from contextlib import contextmanager
from pathlib import Path

import torch

import algos.methods.dpig.batch as batch
from algos.core.config import run_config
from algos.core.files import run_dir, run_subdir
from algos.core.settings import RunSettings
from algos.data.run_data import run_dataset
from algos.harness.context import RunContext
from algos.harness.networks import load_acting, module_actor
from algos.methods.dpig import DPIG, build_agent
from algos.methods.dpig.replay import ReplayBuffer
from algos.run import run_batch, run_settings
from benchmarks.bench_dpig_update import floor_time, gemm_shapes

TASK, DS, PRESET = "hopper", 4, "six_tasks"
TRAINED = run_dir(PRESET, TASK, DS, "ours", 0)  # a policy with long episodes


def cpu_name() -> str:
    """The CPU's model name and the instruction sets that matter here (AVX2, AVX-512, AVX512-BF16, AMX)."""
    info = Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").exists() else ""
    model = next((line.split(":", 1)[1].strip() for line in info.splitlines() if line.startswith("model name")),
                 "unknown CPU")
    flags = set(next((line.split(":", 1)[1].split() for line in info.splitlines() if line.startswith("flags")), []))
    isa = [name for flag, name in (("avx2", "AVX2"), ("avx512f", "AVX-512"), ("avx512_bf16", "AVX512-BF16"),
                                   ("amx_tile", "AMX")) if flag in flags]
    return f"{model} ({', '.join(isa) or 'no AVX2'})"


class Timers:
    """Process CPU seconds per part, from wrappers put around the run's functions."""

    def __init__(self):
        self.seconds = defaultdict(float)
        self.depth = 0

    def wrap(self, part: str, fn):
        def timed(*args, **kwargs):
            if self.depth:  # a part inside another part counts as the outer one
                return fn(*args, **kwargs)
            self.depth += 1
            start = time.process_time()
            try:
                return fn(*args, **kwargs)
            finally:
                self.seconds[part] += time.process_time() - start
                self.depth -= 1
        return timed


class TimedEnv:
    """A training environment whose steps and resets are timed."""

    def __init__(self, env, timers: Timers):
        self.env = env
        self.step = timers.wrap("environment steps", env.step)
        self.reset = timers.wrap("environment steps", env.reset)

    def close(self):
        self.env.close()


@contextmanager
def instrumented(timers: Timers):
    """The run's parts timed for the duration of the block."""
    patches = [(DPIG, "update", "update"), (DPIG, "act", "acting"), (ReplayBuffer, "add", "replay buffer"),
               (batch, "evaluate_policies", "evaluation"), (RunContext, "log_row", "logging"),
               (RunContext, "checkpoint", "checkpoints and final policy"),
               (RunContext, "save_policy", "checkpoints and final policy")]
    saved = [(owner, name, getattr(owner, name)) for owner, name, _ in patches]
    make_env = batch.make_env
    try:
        for owner, name, part in patches:
            setattr(owner, name, timers.wrap(part, getattr(owner, name)))
        batch.make_env = lambda task: TimedEnv(make_env(task), timers)
        yield
    finally:
        for owner, name, original in saved:
            setattr(owner, name, original)
        batch.make_env = make_env


def whole_run(k: int, interactions: int, threads: int) -> tuple[float, dict[str, float]]:
    """(process CPU seconds, seconds per part) of a batch of ``k`` ``ours`` runs (seeds 0..k-1)."""
    timers = Timers()
    with tempfile.TemporaryDirectory() as tmp, instrumented(timers):
        start = time.process_time()
        run_batch([("ours", seed) for seed in range(k)], TASK, DS, PRESET,
                  [Path(tmp) / run_subdir("ours", seed) for seed in range(k)], threads,
                  [f"dpig.max_interactions={interactions}"])
        total = time.process_time() - start
    parts = dict(timers.seconds)
    parts["the rest (batch loop, set-up)"] = total - sum(parts.values())
    return total, parts


def update_floor(repeats: int = 30) -> float:
    """Seconds of one member's update at the six_tasks widths if every product ran at its own speed."""
    config = {**run_config(PRESET, "ours", TASK, DS, 0), "threads": 1}
    return floor_time(gemm_shapes(build_agent([run_settings(config)], run_dataset(config))), repeats, "cpu")


def evaluation_seconds(settings: RunSettings) -> dict[str, tuple[float, float]]:
    """Process CPU seconds of one six_tasks evaluation (10 episodes of the policy and 10 of the averaged
    policy; here the committed trained policy twice), and its episodes' mean length: stepped together
    as the Ours family evaluates (``stacked``), and one episode at a time (``one at a time``, the
    public-API path the other methods take)."""
    from algos.data.experts import rollout_episodes, rollout_stacked
    from algos.methods.dpig import stacked_actor

    acting, n, seed = load_acting(TRAINED, settings), settings.common.eval_episodes, settings.common.eval_seed
    ways = {"stacked": lambda: rollout_stacked(TASK, stacked_actor([acting, acting], settings.method.leaky_slope),
                                               2, n, seed),
            "one at a time": lambda: [rollout_episodes(TASK, module_actor(acting), n, seed) for _ in range(2)]}
    out = {}
    for name, play in ways.items():
        start = time.process_time()
        episodes = [e for policy in play() for e in policy]
        out[name] = (time.process_time() - start, sum(e.length for e in episodes) / len(episodes))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--interactions", type=int, default=10_000)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    print(f"CPU: {cpu_name()}; torch {torch.__version__}, {args.threads} thread(s)")
    print(f"ours on {TASK} ds {DS}, {PRESET} settings, {args.interactions:,} interactions per run, "
          f"evaluation every 5,000 (10 + 10 episodes)")
    floor = update_floor()
    print(f"the update's FLOP floor (laptop widths, one member): {floor * 1e3:.2f} ms")
    cost, rows = {}, {}
    for k, label in ((1, "single run"), (3, "batch of 3")):
        total, parts = whole_run(k, args.interactions, args.threads)
        cost[label] = total / (k * args.interactions)
        rows[label] = {part: seconds / (k * args.interactions) for part, seconds in parts.items()}
        rows[label]["whole run"] = cost[label]
    names = list(dict.fromkeys(name for parts in rows.values() for name in parts))
    print(f"\nwhere the time goes, ms per member-interaction (process CPU)\n{'part':<32}"
          + "".join(f"{label:>14}" for label in rows))
    for name in names:
        print(f"{name:<32}" + "".join(f"{parts.get(name, 0.0) * 1e3:14.3f}" for parts in rows.values()))
    evaluations = evaluation_seconds(run_settings({**run_config(PRESET, "ours", TASK, DS, 0), "threads": 1}))
    train_5k = 5000 * (rows["batch of 3"]["whole run"] - rows["batch of 3"].get("evaluation", 0.0))
    print(f"\none evaluation of the committed policy {TRAINED} (10 + 10 episodes, mean length "
          f"{evaluations['stacked'][1]:.0f}) against {train_5k:.1f} s of training between two evaluations "
          "(batch of 3, per member):")
    for name, (seconds, _) in evaluations.items():
        print(f"  {name:<14}{seconds:7.2f} s, {100 * seconds / (seconds + train_5k):5.1f}% of the run's CPU")
    eval_s = evaluations["stacked"][0]
    print(f"\nwhole-run cost per member-interaction (laptop widths, Hopper, batch of 3, evaluation included): "
          f"{cost['batch of 3'] * 1e3:.2f} ms; over the update's FLOP floor: {cost['batch of 3'] / floor:.2f}x")
    print(f"whole-run cost per interaction (laptop widths, Hopper, single run, evaluation included): "
          f"{cost['single run'] * 1e3:.2f} ms; over the update's FLOP floor: {cost['single run'] / floor:.2f}x")
    print(f"evaluation share of a run's CPU (six_tasks settings): {100 * eval_s / (eval_s + train_5k):.1f}%")


if __name__ == "__main__":
    main()
