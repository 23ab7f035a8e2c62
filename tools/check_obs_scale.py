"""How `obs_norm: expert` scales a task's states: the expert data's constant coordinates, and what a
uniformly random policy's states become when standardised with a floored std and as `standardisation` does
(constant coordinates centred only).

    python tools/check_obs_scale.py --task ant --ds 4 --episodes 100
"""

from __future__ import annotations

import argparse

import numpy as np

from algos.core.files import dataset_file
from algos.core.tasks import make_env
from algos.data.datasets import load_dataset
from algos.data.inputs import constant_coordinates, standardisation


def random_states(task: str, episodes: int, seed: int) -> np.ndarray:
    """States (n, obs_dim) of ``episodes`` episodes of uniform random actions (action space seeded with
    ``seed``, episode i reset with seed + i)."""
    env = make_env(task)
    env.action_space.seed(seed)
    states = []
    for i in range(episodes):
        obs, _ = env.reset(seed=seed + i)
        done = False
        while not done:
            obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
            states.append(obs)
            done = terminated or truncated
    return np.array(states)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", required=True)
    parser.add_argument("--ds", type=int, required=True)
    parser.add_argument("--demos", default="deterministic", choices=["deterministic", "stochastic"])
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    expert = load_dataset(dataset_file(f"experts/{args.task}", args.demos), args.task, args.ds,
                          args.demos).states_actions()[0]
    constant = constant_coordinates(expert)
    print(f"{args.task} ds {args.ds} ({args.demos}): {constant.sum()} of {constant.size} coordinates "
          f"constant in the expert data")
    states = random_states(args.task, args.episodes, args.seed)
    mean, std = standardisation("expert", expert)
    moved = np.abs(states[:, constant] - mean[constant])
    print(f"random policy: {args.episodes} episodes, {len(states)} states; {(moved > 0).any(1).sum()} states move "
          f"a constant coordinate (by up to {moved.max(initial=0.0):.3g})")
    for name, scale in (("std floored at 1e-6", np.maximum(expert.std(0), 1e-6)), ("standardisation", std)):
        z = np.abs((states - mean) / scale)
        worst = int(z.max(0).argmax())
        print(f"  standardised, {name}: max |z| {z.max():.3g} (coordinate {worst}, expert std "
              f"{expert.std(0)[worst]:.3g}), 99th percentile of a state's max |z| {np.percentile(z.max(1), 99):.3g}")


if __name__ == "__main__":
    main()
