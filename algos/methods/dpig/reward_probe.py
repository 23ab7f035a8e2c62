"""Does an Ours-family run's reward net R tell the expert's action from others, or only the expert's
states from the learner's? Read from an unfinished run's checkpoint (a finished run keeps its policy
only), on the expert data the run trains with:

    python -m algos probe-reward results/six_tasks/ant/ds4/ours/seed0

For every expert state s it scores R's logit at (s, a) for five actions a: the expert's, the policy's,
the centre of the action box, a uniform random action, and the expert's action at another expert
state. A reward net that looks at actions prefers the expert's action to the last three on most
states; one that has learned to separate the two buffers by their states alone gives every action a
similar logit there. A last row scores the policy's actions at the learner's latest states.

The policy's step (Eq. 11) weights a pair's gradient in a by d(-log R)/d logit = -(1 - R): the
column ``mean 1 - R`` of the policy's rows is how much of it each kind of state gives.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np
import torch
import yaml
from torch import nn

from algos.core.files import CHECKPOINT
from algos.core.settings import RunSettings
from algos.core.tasks import get_task
from algos.data.inputs import input_stats
from algos.data.run_data import run_dataset
from algos.harness.networks import DeterministicPolicy, ObsNormalizer, mlp
from algos.methods.dpig.settings import DpigSettings

PROBES = ("expert's action", "policy's action", "centre of the action box", "uniform random action",
          "another expert state's action")
LEARNER_ROW = "learner's latest states, policy's action"


class ProbeRow(NamedTuple):
    """One probe: R's mean logit at (s, a), the fraction of states with R > 0.5, the mean of 1 - R,
    the fraction of states where R prefers the expert's action (a strictly higher logit; NaN on the
    learner's states, which have no expert action), and the mean |a - expert's action| per coordinate."""

    probe: str
    logit_mean: float
    r_above_half: float
    one_minus_r: float
    expert_preferred: float
    action_gap: float


def probe_actions(reward_net: nn.Module, policy: nn.Module, states: torch.Tensor, actions: torch.Tensor,
                  low: np.ndarray, high: np.ndarray, seed: int = 0) -> list[ProbeRow]:
    """The rows of ``PROBES`` on expert ``states`` (n, obs_dim, as the networks take them) with the
    expert's ``actions`` (n, act_dim) in the box [low, high]; random actions and the permutation come
    from a generator seeded with ``seed``."""
    gen = torch.Generator().manual_seed(seed)
    low_t, high_t = torch.as_tensor(low, dtype=torch.float32), torch.as_tensor(high, dtype=torch.float32)
    candidates = (actions, policy(states), ((low_t + high_t) / 2).expand_as(actions),
                  low_t + (high_t - low_t) * torch.rand(actions.shape, generator=gen),
                  actions[torch.randperm(len(actions), generator=gen)])
    logits = [reward_net(torch.cat([states, a], 1)).squeeze(-1) for a in candidates]  # the expert's first
    return [ProbeRow(name, *_logit_stats(logit), (logits[0] > logit).float().mean().item(),
                     (a - actions).abs().mean().item())
            for name, a, logit in zip(PROBES, candidates, logits, strict=True)]


def _logit_stats(logit: torch.Tensor) -> tuple[float, float, float]:
    """Mean logit, fraction with R = sigmoid(logit) > 0.5, mean 1 - R."""
    return logit.mean().item(), (logit > 0).float().mean().item(), torch.sigmoid(-logit).mean().item()


class Snapshot(NamedTuple):
    """What the probe reads from an unfinished run: its settings, the checkpoint's last log row, its
    policy and reward net (float32) and the learner's buffered states (n, obs_dim, normalised)."""

    settings: RunSettings[DpigSettings]
    last_row: dict
    policy: nn.Module
    reward_net: nn.Module
    learner_states: torch.Tensor


def load_snapshot(run_dir: Path) -> Snapshot:
    """The ``Snapshot`` of an unfinished Ours-family run (``config.yaml`` and ``checkpoint.pt``)."""
    run_dir = Path(run_dir)
    checkpoint = run_dir / CHECKPOINT
    if not checkpoint.exists():
        raise FileNotFoundError(f"{checkpoint}: no checkpoint; the probe reads an unfinished run's reward net "
                                "(a finished run keeps its policy only)")
    config = yaml.safe_load((run_dir / "config.yaml").read_text())
    if "dpig" not in config:
        raise ValueError(f"{run_dir / 'config.yaml'}: not an Ours-family run (no dpig section); "
                         f"algo {config.get('algo')!r}")
    settings = RunSettings.from_saved(config, DpigSettings)
    dpig, spec = settings.method, get_task(settings.task)
    state = torch.load(checkpoint, weights_only=False)
    agent = state["agent"]
    policy = DeterministicPolicy(spec.obs_dim, spec.act_dim, dpig.policy_hidden, dpig.leaky_slope,
                                 spec.action_low, spec.action_high)
    policy.load_state_dict(agent["policy"])
    reward_net = mlp(spec.obs_dim + spec.act_dim, dpig.reward_hidden, 1, dpig.leaky_slope)
    reward_net.load_state_dict(agent["reward_net"])
    buffer = agent["buffer"]
    return Snapshot(settings, state["rows"][-1], policy.eval(), reward_net.eval(), buffer["states"][:buffer["size"]])


@torch.no_grad()
def probe_run(run_dir: Path, recent: int = 20_000, seed: int = 0) -> tuple[Snapshot, list[ProbeRow]]:
    """The run's ``Snapshot``; ``probe_actions`` on the run's expert data, and the ``LEARNER_ROW`` on
    its ``recent`` latest buffered states (the buffer's newest rows; it is not yet full in any preset's
    run)."""
    snap = load_snapshot(run_dir)
    settings, policy, reward_net = snap.settings, snap.policy, snap.reward_net
    spec = get_task(settings.task)
    dataset = run_dataset(settings.to_config())
    expert_states, expert_actions = dataset.states_actions()
    normalise = ObsNormalizer(*input_stats(settings.method.obs_norm, dataset, settings.common.episode_constant))
    states = normalise(torch.as_tensor(expert_states, dtype=torch.float32))
    rows = probe_actions(reward_net, policy, states, torch.as_tensor(expert_actions, dtype=torch.float32),
                         spec.action_low, spec.action_high, seed)
    latest = snap.learner_states[-recent:]
    logit = reward_net(torch.cat([latest, policy(latest)], 1)).squeeze(-1)
    return snap, [*rows, ProbeRow(LEARNER_ROW, *_logit_stats(logit), float("nan"), float("nan"))]


def render(run_dir: Path, snap: Snapshot, rows: list[ProbeRow]) -> str:
    """The probe of ``run_dir`` as markdown: what was probed, then the rows as a table."""
    row, run = snap.last_row, snap.settings
    lines = [f"Reward-net probe of `{run_dir}` ({run.algo}, {run.task}, ds {run.ds}, seed {run.seed}): "
             f"its checkpoint at {row['interactions']:,} interactions (that row of its log: PRR {row['prr']:.3f}), "
             f"on its {len(snap.learner_states):,} buffered learner states and its expert data "
             f"(`python -m algos probe-reward {run_dir}`).", "",
             "| at | R's mean logit | states with R > 0.5 | mean 1 - R | states where R prefers the expert's "
             "action | mean abs(a - expert's a) |", "|---|---|---|---|---|---|"]
    for r in rows:
        cells = [f"{v:.3f}" if np.isfinite(v) else "-" for v in r[4:]]
        lines.append(f"| {r.probe} | {r.logit_mean:.2f} | {r.r_above_half:.3f} | {r.one_minus_r:.2g} | "
                     f"{' | '.join(cells)} |")
    return "\n".join(lines)
