"""Whole-run throughput of ``ours``: interactions per second including environment steps and
evaluation, so that a preset can be sized. Runs one short run in a temporary directory.

    python -m benchmarks.bench_run_throughput [--task hopper] [--preset laptop] [--interactions 3000]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import pandas as pd

from algos.run import run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="hopper")
    parser.add_argument("--preset", default="laptop")
    parser.add_argument("--interactions", type=int, default=3000)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        out = run("ours", args.task, 4, 0, args.preset, Path(tmp) / "run", threads=args.threads,
                  overrides=[f"dpig.max_interactions={args.interactions}",
                             f"common.eval_every={max(args.interactions // 3, 1)}"])
        wall = time.perf_counter() - t0
        log = pd.read_csv(out / "log.csv")
    train_wall = log["wall_time_s"].iloc[-1]
    print(f"{args.preset} preset, {args.task}, {args.interactions} interactions, {args.threads} thread(s)")
    print(f"training only: {args.interactions / train_wall:8.1f} interactions/s")
    print(f"whole run    : {args.interactions / wall:8.1f} interactions/s (with {len(log)} evaluations)")
    print(f"\nheadline: {args.interactions / wall:.1f} interactions/s, so 10k interactions take "
          f"{1e4 / (args.interactions / wall) / 60:.1f} min")


if __name__ == "__main__":
    main()
