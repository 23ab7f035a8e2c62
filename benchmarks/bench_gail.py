"""GAIL overhead: environment steps per second of GAIL against bare sb3-contrib TRPO, same run.

Both use the same TRPO settings, policy, batch and environment (the preset's ``gail`` section); GAIL
adds the discriminator reward wrapper and the discriminator's training between iterations. Iterations
alternate between the two to share the machine's state fairly.

    python -m benchmarks.bench_gail [--task hopper] [--preset laptop] [--iterations 3] [--steps 5000]
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np
import torch
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import Logger

from algos.core.config import run_config
from algos.core.settings import build_section
from algos.core.tasks import get_task
from algos.methods.gail import Discriminator, DiscriminatorReward, GailSettings, TrainDiscriminator, make_generator


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="hopper")
    parser.add_argument("--preset", default="laptop")
    parser.add_argument("--iterations", type=int, default=3)
    parser.add_argument("--steps", type=int, default=None, help="pairs per iteration (default: the preset's)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    gail = build_section(GailSettings, run_config(args.preset, "gail", args.task, 4, 0)["gail"], "gail")
    if args.steps:
        gail = replace(gail, steps_per_iter=args.steps)
    spec = get_task(args.task)
    rng = np.random.default_rng(0)
    expert = (torch.as_tensor(rng.normal(size=(500, spec.obs_dim)), dtype=torch.float32),
              torch.as_tensor(rng.uniform(-1, 1, size=(500, spec.act_dim)), dtype=torch.float32))
    disc = Discriminator(spec.obs_dim, spec.act_dim, gail.disc_hidden)
    callback = TrainDiscriminator(disc, torch.optim.Adam(disc.parameters(), lr=gail.disc_lr), expert,
                                  gail.disc_steps, gail.disc_entropy)
    mean, std = np.zeros(spec.obs_dim), np.ones(spec.obs_dim)
    models = {"bare TRPO": (make_generator(gail, make_vec_env(spec.env_id, n_envs=1, seed=0), 0), None),
              "GAIL": (make_generator(gail, DiscriminatorReward(make_vec_env(spec.env_id, n_envs=1, seed=0),
                                                               disc, mean, std), 0), callback)}
    seconds = {name: 0.0 for name in models}
    for name, (model, _) in models.items():
        model.set_logger(Logger(folder=None, output_formats=[]))
    for _ in range(args.iterations):
        for name, (model, cb) in models.items():
            t0 = time.perf_counter()
            model.learn(gail.steps_per_iter, reset_num_timesteps=False, callback=cb)
            seconds[name] += time.perf_counter() - t0
    print(f"task {spec.env_id}, {gail.steps_per_iter} pairs per iteration, {args.iterations} iterations each")
    rates = {name: models[name][0].num_timesteps / seconds[name] for name in models}
    for name, rate in rates.items():
        print(f"{name:<10} {rate:8.1f} env steps/s")
    print(f"\nheadline: GAIL runs at {rates['GAIL'] / rates['bare TRPO']:.1%} of bare TRPO's steps/s "
          f"({1 - rates['GAIL'] / rates['bare TRPO']:.1%} fewer)")


if __name__ == "__main__":
    main()
