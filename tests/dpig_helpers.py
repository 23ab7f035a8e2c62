"""What the DPIG tests share: a tiny batch on synthetic Hopper data (``make_agent``), and smoke runs on
Reacher, single (``run_smoke``) and batched (``run_smoke_batch``), with their logs."""

import numpy as np
import pandas as pd
import pytest
import torch

from algos.core.settings import build_section
from algos.data.inputs import standardisation
from algos.harness.context import TIMING_COLUMNS
from algos.methods.dpig import DPIG, DpigSettings, Member
from algos.run import run, run_batch


TINY = {"policy_hidden": [8, 8], "reward_hidden": [16, 16], "screening_hidden": [16, 16],
        "leaky_slope": 0.01, "optimizer": "rmsprop", "lr": 1e-3, "rms_decay": 0.99, "rms_eps": 1e-10,
        "batch_size": 16, "buffer_size": 1000, "ssf_eps": 1e-2, "action_noise": 0.0, "obs_norm": "none",
        "reward_grad_penalty": 0.0, "episodes": 2000, "max_interactions": None, "checkpoint_every": 100}


def make_agent(algo="ours", seed=0, members=None, **dpig):
    """A DPIG batch (one ``algo``/``seed`` member unless ``members`` are given) on synthetic Hopper
    data, the same whatever the seeds: expert states shifted by +2, and 100 learner states in each
    member's buffer with its own policy's actions."""
    rng = np.random.default_rng(0)
    expert_s = rng.normal(size=(200, 11)).astype(np.float32) + 2.0
    expert_a = np.tanh(rng.normal(size=(200, 3))).astype(np.float32)
    members = members or [Member(algo, seed, dpig.get("obs_norm", "none"))]
    agent = DPIG(build_section(DpigSettings, {**TINY, **dpig}, "dpig"), members, "hopper", expert_s, expert_a, 1000,
                 torch.device("cpu"), stats=[standardisation(m.obs_norm, expert_s) for m in members])
    for s in rng.normal(size=(100, 11)).astype(np.float32):  # learner states far from the expert's
        agent.buffer.add(*agent.act(np.stack([s] * len(members))))
    return agent


VARIANTS = [Member("ours", 0, "none"), Member("ours_nossf", 1, "expert"), Member("ours_int", 2, "none")]


def run_smoke(experts_root, tmp_path, name, algo="ours", seed=0, extra=()):
    return run(algo, "reacher", 4, seed, "smoke", tmp_path / name, overrides=["dpig.max_interactions=300",
               "dpig.checkpoint_every=50", "common.eval_every=100", *extra], experts_root=experts_root)


def log_of(path):
    return pd.read_csv(path / "log.csv").drop(columns=list(TIMING_COLUMNS))


def killed_at_update(monkeypatch, update: int, train) -> None:
    """Run ``train()`` until it is stopped (KeyboardInterrupt, as a kill) at its ``update``-th update."""
    calls, original = {"n": 0}, DPIG.update

    def dying_update(self):
        calls["n"] += 1
        if calls["n"] == update:
            raise KeyboardInterrupt
        return original(self)

    monkeypatch.setattr(DPIG, "update", dying_update)
    with pytest.raises(KeyboardInterrupt):
        train()
    monkeypatch.setattr(DPIG, "update", original)


BATCH = [("ours", 0), ("ours_nossf", 1), ("ours_int", 2)]


def run_smoke_batch(experts_root, tmp_path, name, members=BATCH, extra=()):
    return run_batch(members, "reacher", 4, "smoke", [tmp_path / name / a / f"seed{s}" for a, s in members],
                     overrides=["dpig.max_interactions=300", "dpig.checkpoint_every=50", "common.eval_every=100",
                                *extra], experts_root=experts_root)


def counters_of(path):
    return pd.read_csv(path / "log.csv")[["interactions", "episodes", "updates"]]

