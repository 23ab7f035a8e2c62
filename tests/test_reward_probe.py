"""The reward-net probe: what its columns mean on nets whose answer is known, and the runs it reads."""

import numpy as np
import pytest
import torch
from torch import nn

from algos.harness.networks import mlp
from algos.methods.dpig.reward_probe import LEARNER_ROW, PROBES, probe_actions, probe_run, render
from tests.dpig_helpers import killed_at_update, run_smoke

LOW, HIGH = np.full(2, -1.0), np.full(2, 1.0)


class PeakedReward(nn.Module):
    """logit(s, a) = 5 - 10 ||a - peak||^2 for 2-d actions, whatever the state."""

    def __init__(self, peak: torch.Tensor):
        super().__init__()
        self.peak = peak

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return (5.0 - 10.0 * (x[:, -2:] - self.peak).pow(2).sum(1))[:, None]


def _expert(n=500):
    gen = torch.Generator().manual_seed(1)
    return torch.randn(n, 3, generator=gen), torch.full((n, 2), 0.5)


def test_a_reward_net_blind_to_actions_scores_every_action_alike():
    states, actions = _expert()
    torch.manual_seed(0)
    reward_net = mlp(5, [16, 16], 1, 0.01)
    with torch.no_grad():
        reward_net[0].weight[:, 3:] = 0.0  # the action columns
    rows = probe_actions(reward_net, mlp(3, [8], 2, 0.01), states, actions, LOW, HIGH)
    assert [r.probe for r in rows] == list(PROBES)
    for r in rows:
        assert r.logit_mean == pytest.approx(rows[0].logit_mean, abs=1e-6)
        assert r.expert_preferred == 0.0  # never strictly higher


def test_a_reward_net_peaked_at_the_expert_action_prefers_it_to_every_other():
    states, actions = _expert()
    policy = nn.Sequential(nn.Linear(3, 2))  # any policy; its row is checked against its own actions
    rows = {r.probe: r for r in probe_actions(PeakedReward(actions[0]), policy, states, actions, LOW, HIGH)}
    expert, centre = rows["expert's action"], rows["centre of the action box"]
    assert expert.logit_mean == pytest.approx(5.0) and expert.r_above_half == 1.0 and expert.action_gap == 0.0
    assert centre.logit_mean == pytest.approx(0.0, abs=1e-6)  # ||0 - (0.5, 0.5)||^2 = 0.5
    assert centre.expert_preferred == 1.0 and centre.action_gap == pytest.approx(0.5)
    assert centre.one_minus_r == pytest.approx(0.5)
    assert rows["uniform random action"].expert_preferred > 0.99
    assert rows["another expert state's action"].expert_preferred == 0.0  # every state's action is the same
    with torch.no_grad():
        gap = (policy(states) - actions).abs().mean().item()
    assert rows["policy's action"].action_gap == pytest.approx(gap)


def test_the_probe_reads_an_unfinished_runs_checkpoint_and_refuses_a_finished_run(experts_root, tmp_path,
                                                                                   monkeypatch):
    killed_at_update(monkeypatch, 230, lambda: run_smoke(experts_root, tmp_path, "killed"))
    snap, rows = probe_run(tmp_path / "killed", recent=50)
    assert snap.last_row["interactions"] == 200 and len(snap.learner_states) == 200  # the checkpoint's
    assert [r.probe for r in rows] == [*PROBES, LEARNER_ROW]
    assert all(np.isfinite(r.logit_mean) for r in rows) and np.isnan(rows[-1].expert_preferred)
    text = render(tmp_path / "killed", snap, rows)
    assert "at 200 interactions" in text and text.count("\n| ") == len(rows) + 1
    finished = run_smoke(experts_root, tmp_path, "finished")
    with pytest.raises(FileNotFoundError, match=r"checkpoint\.pt.*finished run keeps its policy only"):
        probe_run(finished)
