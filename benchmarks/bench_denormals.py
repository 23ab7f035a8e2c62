"""Denormal floats: DPIG updates from a real run's checkpoint with and without flushing them to zero.

Float32 values below 1.2e-38 (denormals) make CPU arithmetic many times slower. DPIG produces them
once R and V separate expert and learner data well (the gradients of their saturated sigmoids), so a
fresh agent (as in ``bench_dpig_update``) does not show the cost; a checkpoint of a real run does.
Runs therefore set ``torch.set_flush_denormal`` from the preset's ``common.flush_denormal`` (true in
every preset, as TensorFlow's CPU thread pools do by default). Give the ``checkpoint.pt`` that a
paper-width run writes while it trains, for example after 5,000 interactions of

    python -m algos run --algo ours --task hopper --ds 4 --preset paper --set dpig.checkpoint_every=5000 ...
    python -m benchmarks.bench_denormals --checkpoint results/.../checkpoint.pt
"""

from __future__ import annotations

import argparse
from pathlib import Path

import torch
import yaml

from algos.data.run_data import run_dataset
from algos.harness.context import float_mode
from algos.methods.dpig import build_agent
from algos.run import saved_settings
from benchmarks.bench_dpig_update import time_it


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--checkpoint", required=True, type=Path,
                        help="a DPIG run's checkpoint.pt (its config.yaml beside it)")
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--rounds", type=int, default=3, help="interleaved rounds; the best is kept")
    args = parser.parse_args()
    torch.set_num_threads(1)
    config = {**yaml.safe_load((args.checkpoint.parent / "config.yaml").read_text()), "device": "cpu"}
    settings = saved_settings(config)
    agent = build_agent([settings], run_dataset(config))
    state = torch.load(args.checkpoint, weights_only=False)
    print(f"{args.checkpoint} ({settings.algo} {settings.task} ds{settings.ds}): "
          f"{state['counters']['interactions']} interactions, torch threads 1")
    times = {False: [], True: []}
    for _ in range(args.rounds):
        for flush in (False, True):
            agent.load_member_state_dict(0, state["agent"])  # every block starts from the checkpoint's state
            with float_mode(flush):
                times[flush].append(time_it(agent.update, args.repeats, "cpu"))
    keep, flush = min(times[False]), min(times[True])
    print(f"denormals kept   : {keep * 1e3:8.2f} ms per update")
    print(f"denormals flushed: {flush * 1e3:8.2f} ms per update")
    print(f"\nheadline: flushing denormals makes the update {keep / flush:.2f}x faster")


if __name__ == "__main__":
    main()
