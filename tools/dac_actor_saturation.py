"""Is an unfinished DAC run's actor saturated? From its checkpoint.pt: the largest observation the
actor has seen, its pre-tanh outputs on the replay buffer's latest states, and the share of action
coordinates within 0.01 of a bound (a tanh actor there has next to no gradient).

    python tools/dac_actor_saturation.py results/six_tasks/humanoid/ds80/dac/seed2 [--recent 5000]
"""

from __future__ import annotations

import argparse
import io
import pickle
from pathlib import Path

import numpy as np
import torch

from algos.methods.dac import DACTD3


def latest_states(state: dict, recent: int) -> np.ndarray:
    """The replay buffer's latest ``recent`` observations (n, obs_dim + 1), as the actor sees them
    (standardised as the run's obs_norm says, the absorbing indicator last), absorbing states left out."""
    buffer = pickle.loads(state["replay_buffer"])
    size = buffer.buffer_size if buffer.full else buffer.pos
    obs = buffer.observations[max(0, size - recent):size, 0]
    return obs[obs[:, -1] == 0]


def actor_outputs(state: dict, obs: np.ndarray) -> torch.Tensor:
    """The TD3 actor's pre-tanh outputs (n, act_dim) at ``obs``: SB3's saved model loaded, its actor's
    ``mu`` without the tanh it ends with."""
    model = DACTD3.load(io.BytesIO(state["model"]), device="cpu")
    with torch.no_grad():
        return model.policy.actor.mu[:-1](torch.as_tensor(obs, dtype=torch.float32))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a DAC run directory with its checkpoint.pt")
    parser.add_argument("--recent", type=int, default=5000, help="how many of the buffer's latest states")
    args = parser.parse_args()
    path = args.run / "checkpoint.pt"
    if not path.is_file():
        raise SystemExit(f"{path} is missing: the probe reads an unfinished run's checkpoint")
    state = torch.load(path, map_location="cpu", weights_only=False)
    obs = latest_states(state, args.recent)
    pre = actor_outputs(state, obs)
    print(f"{args.run}: checkpoint at {state['rows'][-1]['interactions']:,} interactions, "
          f"{len(obs)} of the buffer's latest {args.recent} states")
    print(f"largest |observation| the actor sees: {np.abs(obs[:, :-1]).max():.1f}; median over states of "
          f"the largest coordinate: {np.median(np.abs(obs[:, :-1]).max(1)):.1f}")
    print(f"actor pre-tanh output: mean |x| {pre.abs().mean():.2f}; action coordinates within 0.01 of a bound "
          f"(|tanh x| > 0.99): {(pre.tanh().abs() > 0.99).float().mean():.1%}")


if __name__ == "__main__":
    main()
