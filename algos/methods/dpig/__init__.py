"""Ours (DPIG + state screening function) and its ablations Ours\\SSF and Ours\\int: Algorithm 1.

Three networks, named as in the paper:

- ``policy`` (DPN), mu_theta: state -> action, tanh scaled to the action bounds;
- ``reward_net`` (RN), R_omega(s, a) = sigmoid(logit), trained by Eq. (9);
- ``screening_net`` (SSN), V_eta(s) = sigmoid(logit), trained by Eq. (10); the SSF weight is
  v(s) = 1 / (-log V(s) + eps).

Per environment step: act a_t = mu(s_t), store (s_t, a_t) in B_beta, update R and V on N expert and N
learner pairs, then update the policy by DPIG, the gradient of Eq. (11):
mean_k v(s_k) * grad_a log R(s_k, a)|a=mu(s_k) * grad_theta mu(s_k).

The variants differ only where marked ``# VARIANT``: ``ours_nossf`` uses v = 1; ``ours_int`` draws the
policy's states s_k from B_E (and uses v = 1).

The trainer trains a batch of K runs ("members") at once, a single run being a batch of one. Members
share the task, dataset, widths and optimiser settings and may differ in seed, variant and
``obs_norm``. Every tensor has the members first: each layer's weights are stacked as (K, out, in),
so one ``torch.bmm`` computes a layer for all members, and one fused optimiser kernel steps a net of
all members. Each member keeps its own random streams, replay buffer, environment, run directory and
checkpoint, so member k computes what a single run with its seed computes.
"""

from pathlib import Path

from algos.core.errors import ConfigError
from algos.core.settings import RunSettings
from algos.data.experts import Episode, rollout_stacked
from algos.harness.networks import load_acting, load_deterministic_policy
from algos.harness.precision import PRODUCTS
from algos.methods.dpig.algorithm import DPIG, STAT_NAMES, Member, build_agent, max_interactions
from algos.methods.dpig.batch import AVERAGED_POLICY, MemberRun, extra_columns, train_batch
from algos.methods.dpig.optim import FAST, RMSprop, TFRMSprop
from algos.methods.dpig.settings import DpigSettings
from algos.methods.dpig.stacked import StackedMLP, StackedPolicy, stacked_actor

Settings = DpigSettings  # the dpig section's settings, which the run dispatcher builds (algos/run.py)
load_policy = load_deterministic_policy  # (run_dir, settings) -> obs -> action of policy.pt


def check_bfloat16(run: RunSettings[DpigSettings]) -> None:
    """Refuse ``common.precision: bfloat16`` with settings the trainer computes in float32 only."""
    if run.method.reward_grad_penalty > 0:
        raise ConfigError("common.precision: bfloat16 with dpig.reward_grad_penalty > 0: the penalty's double "
                          "backward is float32 only; use --set common.precision=float32")


def rollout_policy(run_dir: Path, run: RunSettings[DpigSettings], episodes: int, seed: int) -> list[Episode]:
    """Episodes of the run's ``policy.pt`` stepped together, as its training evaluated it (so a run's
    last log row is replayed exactly on the kind of CPU that trained it)."""
    act = stacked_actor([load_acting(run_dir, run)], run.method.leaky_slope, PRODUCTS[run.common.precision])
    return rollout_stacked(run.task, act, 1, episodes, seed)[0]


__all__ = ["AVERAGED_POLICY", "DPIG", "FAST", "STAT_NAMES", "DpigSettings", "Member", "MemberRun", "RMSprop",
           "Settings", "StackedMLP", "StackedPolicy", "TFRMSprop", "build_agent", "check_bfloat16", "extra_columns",
           "load_policy", "max_interactions", "rollout_policy", "stacked_actor", "train_batch"]
