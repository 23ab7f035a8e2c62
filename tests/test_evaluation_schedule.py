"""How often a run is evaluated does not change how it trains: evaluation episodes run on fresh
environments seeded by ``eval_seed`` and draw from none of the training's random streams, so two runs
of one seed, one evaluated twice as often as the other, log the same returns wherever both evaluate
and save the same final policy. Runs of presets that differ only in their evaluation schedule (``dac``
every 10k, ``six_tasks`` every 5k) are then the same runs, compared point for point."""

import numpy as np
import pandas as pd
import pytest
import torch

from algos.harness.run import run

# (algo, task, ds, overrides shared by both runs, (often, seldom) evaluation overrides)
RUNS = {
    "ours": ("reacher", 4, ["dpig.max_interactions=300"], ("common.eval_every=50", "common.eval_every=100")),
    "bc": ("reacher", 25, ["bc.max_epochs=40", "bc.patience=100"], ("bc.eval_every_epochs=5", "bc.eval_every_epochs=10")),
    "gail": ("reacher", 4, ["gail.iterations=4", "gail.steps_per_iter=256"],
             ("common.eval_every=256", "common.eval_every=512")),
    "mgail": ("hopper", 4, ["mgail.iterations=4"], ("common.eval_every=100", "common.eval_every=200")),
    "dac": ("hopper", 4, ["dac.max_interactions=400"], ("common.eval_every=100", "common.eval_every=200")),
}


def _assert_same(a, b, where="policy.pt"):
    """Nested dicts, lists, arrays and tensors of two saved policies are equal, bit for bit."""
    if isinstance(a, torch.Tensor):
        assert torch.equal(a, b), where
    elif isinstance(a, np.ndarray):
        assert np.array_equal(a, b), where
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for key in a:
            _assert_same(a[key], b[key], f"{where}[{key!r}]")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            _assert_same(x, y, f"{where}[{i}]")
    else:
        assert a == b, where


@pytest.mark.parametrize("algo", list(RUNS))
def test_evaluating_twice_as_often_changes_no_shared_evaluation_and_not_the_policy(algo, experts_root, tmp_path):
    task, ds, shared, (often, seldom) = RUNS[algo]
    dirs = [run(algo, task, ds, 0, "smoke", tmp_path / name, overrides=[*shared, schedule], experts_root=experts_root)
            for name, schedule in (("often", often), ("seldom", seldom))]
    logs = [pd.read_csv(d / "log.csv") for d in dirs]
    step = "epoch" if algo == "bc" else "interactions"
    assert len(logs[0]) > len(logs[1]) >= 3  # the often-evaluated run has evaluations the other lacks
    shared = logs[0][logs[0][step].isin(logs[1][step])]  # BC's last row repeats its last epoch: the kept policy
    assert shared[step].tolist() == logs[1][step].tolist()  # every evaluation of the seldom one, in order
    assert shared["return_mean"].tolist() == logs[1]["return_mean"].tolist()
    _assert_same(*(torch.load(d / "policy.pt", weights_only=False) for d in dirs))
