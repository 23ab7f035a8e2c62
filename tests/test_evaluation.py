"""The Ours family's evaluation steps the episodes of several policies together, one forward pass per
step (``stacked_actor``, ``rollout_stacked``): a policy's episodes do not depend on the policies
evaluated beside it, and they are the episodes that one-at-a-time evaluation (``rollout_episodes``,
the public-API path) plays, to float rounding."""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from algos.core.tasks import get_task
from algos.data.experts import rollout_episodes, rollout_stacked
from algos.harness.networks import DeterministicPolicy, ObsNormalizer, module_actor
from algos.methods.dpig import stacked_actor

SLOPE = 0.01


def _acting(seed: int, task: str = "reacher") -> nn.Sequential:
    spec = get_task(task)
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    normalizer = ObsNormalizer(rng.normal(size=spec.obs_dim) * 0.1, rng.uniform(0.5, 2.0, size=spec.obs_dim))
    policy = DeterministicPolicy(spec.obs_dim, spec.act_dim, [16, 16], SLOPE, spec.action_low, spec.action_high)
    return nn.Sequential(normalizer, policy).eval()


def test_a_policys_stacked_episodes_do_not_depend_on_the_policies_beside_it():
    alone = rollout_stacked("reacher", stacked_actor([_acting(0)], SLOPE), 1, 4, 900)[0]
    beside = rollout_stacked("reacher", stacked_actor([_acting(1), _acting(0), _acting(2)], SLOPE), 3, 4, 900)
    assert beside[1] == alone
    assert beside[0] != alone  # another policy plays other episodes


def test_stacked_episodes_are_one_at_a_time_episodes_to_rounding():
    """Reacher (smooth dynamics, a fixed 50-step horizon) and Hopper (episodes that end when it falls)."""
    for task in ("reacher", "hopper"):
        acting = _acting(3, task)
        stacked = rollout_stacked(task, stacked_actor([acting], SLOPE), 1, 3, 900)[0]
        single = rollout_episodes(task, module_actor(acting), 3, 900)
        assert [e.length for e in stacked] == [e.length for e in single]
        assert [e.terminated for e in stacked] == [e.terminated for e in single]
        np.testing.assert_allclose([e.ret for e in stacked], [e.ret for e in single], rtol=1e-4)
