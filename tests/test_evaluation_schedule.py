"""How often a run is evaluated does not change how it trains: evaluation episodes run on fresh
environments seeded by ``eval_seed`` and draw from none of the training's random streams, so two runs
of one seed, one evaluated twice as often as the other, log the same returns wherever both evaluate
and save the same final policy. Runs of presets that differ only in their evaluation schedule (``dac``
every 10k, ``six_tasks`` every 5k) are then the same runs, compared point for point."""

import pandas as pd
import pytest
import torch

from algos.run import run

# (algo, task, ds, overrides shared by both runs, (often, seldom) evaluation overrides)
RUNS = {
    "ours": ("reacher", 4, ["dpig.max_interactions=300"], ("common.eval_every=50", "common.eval_every=100")),
    "bc": ("reacher", 25, ["bc.max_epochs=40", "bc.patience=100"], ("bc.eval_every_epochs=5", "bc.eval_every_epochs=10")),
    "gail": ("reacher", 4, ["gail.iterations=4", "gail.steps_per_iter=256"],
             ("common.eval_every=256", "common.eval_every=512")),
    "mgail": ("hopper", 4, ["mgail.iterations=4"], ("common.eval_every=100", "common.eval_every=200")),
    "dac": ("hopper", 4, ["dac.max_interactions=400"], ("common.eval_every=100", "common.eval_every=200")),
}


@pytest.mark.parametrize("algo", list(RUNS))
def test_evaluating_twice_as_often_changes_no_shared_evaluation_and_not_the_policy(algo, experts_root, tmp_path):
    task, ds, shared, (often, seldom) = RUNS[algo]
    dirs = [run(algo, task, ds, 0, "smoke", tmp_path / name, overrides=[*shared, schedule], experts_root=experts_root)
            for name, schedule in (("often", often), ("seldom", seldom))]
    logs = [pd.read_csv(d / "log.csv") for d in dirs]
    step = "epoch" if algo == "bc" else "interactions"
    assert len(logs[0]) > len(logs[1]) >= 3  # the often-evaluated run has evaluations the other lacks
    at_shared = logs[0][logs[0][step].isin(logs[1][step])]  # BC's last row repeats its last epoch: the kept policy
    assert at_shared[step].tolist() == logs[1][step].tolist()  # every evaluation of the seldom one, in order
    assert at_shared["return_mean"].tolist() == logs[1]["return_mean"].tolist()
    policies = [torch.load(d / "policy.pt", weights_only=False) for d in dirs]
    torch.testing.assert_close(*policies, rtol=0, atol=0)  # nested dicts, lists, arrays, tensors: bit for bit
