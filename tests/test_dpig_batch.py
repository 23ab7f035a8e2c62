"""A batch of Ours-family runs in one process: each member computes what its single run computes, keeps
its own state, checkpoint and CPU time, resumes, stops alone on a NaN, and leaves at its own budget."""

import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
import yaml

from algos.core.config import run_config
from algos.core.errors import ConfigError, TrainingDiverged
from algos.harness.networks import mlp
from algos.methods.dpig import DPIG, MemberRun
from algos.run import run, run_batch, run_settings
from tests.dpig_helpers import (BATCH, TINY, VARIANTS, counters_of, killed_at_update, log_of, make_agent, run_smoke,
                                run_smoke_batch)


@pytest.mark.parametrize("settings", [{}, {"optimizer": "rmsprop_tf"}, {"reward_grad_penalty": 10.0}],
                         ids=["rmsprop", "rmsprop_tf", "grad_penalty"])
def test_a_batch_equals_its_runs_one_at_a_time(settings):
    """Members of different seeds, variants and obs_norm, trained as one batch, end where each
    trained alone ends: all parameters within 1e-5 after 200 updates, in float32 (the batched and the
    single products differ in the last bits at most; 5e-7 here), and the same losses."""
    batch = make_agent(members=VARIANTS, **settings)
    singles = [make_agent(m.algo, m.seed, obs_norm=m.obs_norm, **settings) for m in VARIANTS]
    for _ in range(200):
        stats = batch.update()
        single_stats = torch.cat([single.update() for single in singles])
    torch.testing.assert_close(stats, single_stats, rtol=1e-4, atol=1e-6)
    for k, single in enumerate(singles):
        for name in ("policy", "reward_net", "screening_net"):
            for a, b in zip(getattr(batch, name).parameters(), getattr(single, name).parameters()):
                torch.testing.assert_close(a[k], b[0], rtol=0, atol=1e-5)
    assert not torch.allclose(batch.policy.net.params[0][0], batch.policy.net.params[0][1])  # members differ


def test_a_members_state_is_a_single_runs_state():
    """A member's part of a batch checkpoint has a single run's format (state dicts of an ``mlp``, a
    ``DeterministicPolicy`` and their optimisers), and a batch of one resumed from it goes on as the
    member does (in either direction, so single runs and batches resume from each other)."""
    from algos.harness.networks import DeterministicPolicy

    batch = make_agent(members=VARIANTS)
    for _ in range(5):
        batch.update()
    state = batch.member_state_dict(1)
    mlp(14, TINY["reward_hidden"], 1, 0.01).load_state_dict(state["reward_net"])
    mlp(11, TINY["screening_hidden"], 1, 0.01).load_state_dict(state["screening_net"])
    low, high = np.full(3, -1.0), np.full(3, 1.0)
    DeterministicPolicy(11, 3, TINY["policy_hidden"], 0.01, low, high).load_state_dict(state["policy"])
    assert set(state["reward_opt"]["state"]) == set(range(6)) and state["buffer"]["size"] == 100
    single = make_agent(VARIANTS[1].algo, VARIANTS[1].seed, obs_norm=VARIANTS[1].obs_norm)
    single.load_member_state_dict(0, state)
    single.generators[0].set_state(batch.generators[1].get_state())
    for _ in range(5):
        batch.update(), single.update()
    for name in ("policy", "reward_net", "screening_net"):
        for a, b in zip(getattr(batch, name).parameters(), getattr(single, name).parameters()):
            torch.testing.assert_close(a[1], b[0], rtol=0, atol=1e-6)


def test_a_members_checkpoint_holds_its_own_rows_not_the_batchs_storage():
    """torch.save writes a view's whole storage: a member's buffer saved as a slice of the batch's
    (K, capacity, dim) tensor made each member's checkpoint of an Ant batch of 9 1.2 GB. Every tensor of a
    member's state owns exactly its own bytes."""
    batch = make_agent(members=VARIANTS)
    for _ in range(3):
        batch.update()

    def tensors(tree):
        if isinstance(tree, torch.Tensor):
            yield tree
        elif isinstance(tree, dict):
            for value in tree.values():
                yield from tensors(value)
        elif isinstance(tree, (list, tuple)):
            for value in tree:
                yield from tensors(value)

    state = tensors(batch.member_state_dict(1))
    assert all(t.untyped_storage().nbytes() == t.numel() * t.element_size() for t in state)


def test_a_members_run_does_not_depend_on_its_batch(experts_root, tmp_path):
    """A run trained alone, in a batch of 3 and in a batch of 9 (``run --algo a,b,c --seed 0,1,2``)
    writes the same log.csv, timing aside, and the same policy.pt and policy_avg.pt, bit for bit, for
    each Ours-family method: what a rerun of one missing member of a cell computes."""
    from algos.cli import main

    everyone = [(a, s) for a in ("ours", "ours_nossf", "ours_int") for s in (0, 1, 2)]
    common = ["--task", "reacher", "--ds", "4", "--preset", "smoke", "--experts", str(experts_root),
              "--set", "dpig.max_interactions=300", "--set", "common.eval_every=100"]
    assert main(["run", "--algo", "ours,ours_nossf,ours_int", "--seed", "0,1,2", "--out", str(tmp_path / "nine"),
                 *common]) == 0
    run_smoke_batch(experts_root, tmp_path, "three", extra=["dpig.checkpoint_every=10000"])
    for algo, seed in BATCH:
        alone = run_smoke(experts_root, tmp_path, f"{algo}{seed}", algo=algo, seed=seed, extra=["dpig.checkpoint_every=10000"])
        for batch in (tmp_path / "three" / algo / f"seed{seed}", tmp_path / "nine" / algo / f"seed{seed}"):
            pd.testing.assert_frame_equal(log_of(batch), log_of(alone), check_exact=True)
            for name in ("policy.pt", "policy_avg.pt"):
                a, b = (torch.load(d / name, weights_only=False)["policy"] for d in (batch, alone))
                assert all(torch.equal(a[key], b[key]) for key in a), f"{batch / name}"
        cfg = yaml.safe_load((tmp_path / "nine" / algo / f"seed{seed}" / "config.yaml").read_text())
        assert cfg["batch"] == {"size": 9, "members": [f"{a} seed{s}" for a, s in everyone], "sizes": [9]}
        assert yaml.safe_load((alone / "config.yaml").read_text())["batch"]["size"] == 1
    logs = [log_of(tmp_path / "nine" / a / f"seed{s}") for a, s in everyone]
    assert not logs[0]["return_mean"].equals(logs[1]["return_mean"])  # the members are different runs


def test_run_directories_of_a_batch_follow_the_out_template():
    from algos.cli import member_dirs
    from algos.core.errors import ConfigError

    members = [("ours", 0), ("ours", 1), ("ours_int", 0)]
    assert member_dirs(Path("r/{algo}-wide/seed{seed}"), members) == [
        Path("r/ours-wide/seed0"), Path("r/ours-wide/seed1"), Path("r/ours_int-wide/seed0")]
    assert member_dirs(Path("r"), members)[2] == Path("r/ours_int/seed0")
    assert member_dirs(Path("r/one"), [("ours", 3)]) == [Path("r/one")]
    with pytest.raises(ConfigError, match="must name {algo} and {seed}"):
        member_dirs(Path("r/{algo}"), members)
    with pytest.raises(ConfigError, match="only {algo} and {seed}"):
        member_dirs(Path("r/{task}/{seed}"), members)


def test_a_batch_charges_each_member_its_share_of_the_cpu_time():
    from algos.harness.context import RunContext
    from algos.methods.dpig.batch import start_clocks, stop_clocks

    settings = run_settings({**run_config("smoke", "ours", "reacher", 4, 0), "threads": 1})
    runs = [MemberRun(RunContext(settings, Path(tmp), {}, ()), None) for tmp in ("a", "b", "c")]
    cpu0 = time.process_time()
    start_clocks(runs[:2])  # c does not train in this stretch
    sum(i * i for i in range(300_000))
    stop_clocks(runs[:2])
    spent = time.process_time() - cpu0
    cpu = [r.ctx.clock.cpu_s for r in runs]
    assert cpu[0] == pytest.approx(cpu[1], rel=0.05) and cpu[2] == 0.0
    assert cpu[0] == pytest.approx(spent / 2, rel=0.2) and runs[0].ctx.clock.wall_s > cpu[0]


def test_kill_and_resume_of_a_batch_gives_the_same_logs(experts_root, tmp_path, monkeypatch):
    """A batch of 3 killed after its checkpoints, its first member resumed alone and the other two as a
    batch of 2: each log is the uninterrupted batch's, and each config.yaml records the K of every
    process it trained in (``batch.sizes``), which Table 1's CPU-time label reads."""
    from algos.analysis.metrics import cpu_time_kind

    whole = run_smoke_batch(experts_root, tmp_path, "whole")
    # killed after the checkpoints at 200 interactions (a batch update is one call for all members)
    killed_at_update(monkeypatch, 230, lambda: run_smoke_batch(experts_root, tmp_path, "killed"))
    killed = [tmp_path / "killed" / a / f"seed{s}" for a, s in BATCH]
    assert all((d / "checkpoint.pt").exists() and not (d / "log.csv").exists() for d in killed)
    (algo, seed), rest = BATCH[0], BATCH[1:]
    run_smoke(experts_root, tmp_path, f"killed/{algo}/seed{seed}", algo=algo, seed=seed)
    run_smoke_batch(experts_root, tmp_path, "killed", members=rest)
    for a, b in zip(whole, killed):
        pd.testing.assert_frame_equal(log_of(a), log_of(b))
        assert not (b / "checkpoint.pt").exists()
    sizes = [yaml.safe_load((d / "config.yaml").read_text())["batch"]["sizes"] for d in (*whole, *killed)]
    assert sizes == [[3]] * 3 + [[3, 1], [3, 2], [3, 2]]
    assert cpu_time_kind([str(d) for d in whole]) == "batch shares (K=3)"
    assert cpu_time_kind([str(d) for d in killed]) == "mixed: single runs, batch shares (K=2, K=3)"


def test_nan_in_one_member_stops_that_member_only(experts_root, tmp_path, monkeypatch):
    """A NaN in member 1's expert data stops member 1 (the error names it, the interaction and the
    quantity; its last good checkpoint is kept); members 0 and 2 finish as in a batch without it."""
    whole = run_smoke_batch(experts_root, tmp_path, "whole")
    original = DPIG.update

    def poisoned(self):
        if self.buffer.sizes[0] == 120 and len(self.members) == 3:
            self.expert_states[1] = float("nan")
        return original(self)

    monkeypatch.setattr(DPIG, "update", poisoned)
    with pytest.raises(TrainingDiverged, match=r"^ours_nossf reacher ds4 seed1: non-finite reward_loss, "
                                               r"screening_loss.* at interaction 120 .*checkpoint.pt$"):
        run_smoke_batch(experts_root, tmp_path, "nan")
    nan = [tmp_path / "nan" / a / f"seed{s}" for a, s in BATCH]
    assert (nan[1] / "checkpoint.pt").exists() and (nan[1] / "progress.csv").exists()
    assert not (nan[1] / "log.csv").exists()
    for k in (0, 2):
        assert (nan[k] / "policy.pt").exists() and not (nan[k] / "checkpoint.pt").exists()
        pd.testing.assert_frame_equal(counters_of(nan[k]), counters_of(whole[k]))
        pd.testing.assert_frame_equal(log_of(nan[k]), log_of(whole[k]), check_exact=False, rtol=1e-4, atol=1e-4)
    # Snakemake deletes a failed job's outputs: the rerun restores the finished members' logs from
    # their kept copies and trains only member 1, from its checkpoint.
    finished = {k: (nan[k] / "log.csv").read_bytes() for k in (0, 2)}
    for k in (0, 2):
        (nan[k] / "log.csv").unlink()
    monkeypatch.setattr(DPIG, "update", original)
    trained = []
    monkeypatch.setattr("algos.methods.dpig.batch.MemberRun.done", lambda self, _done=MemberRun.done: (
        trained.append(self.settings.seed) or _done(self)))
    run_smoke_batch(experts_root, tmp_path, "nan")
    assert set(trained) == {1}
    for k in (0, 2):
        assert (nan[k] / "log.csv").read_bytes() == finished[k] and not (nan[k] / "log.kept.csv").exists()
    assert (nan[1] / "log.csv").is_file()


def test_a_batch_of_runs_that_differ_in_other_settings_is_refused(experts_root, tmp_path):
    with pytest.raises(ConfigError, match=r"differ only in algo, seed, dpig.obs_norm, dpig.max_interactions, "
                                          r"dpig.episodes; ours seed0 and "
                                          r"ours seed1 differ in dpig.lr"):
        run_batch([("ours", 0), ("ours", 1)], "reacher", 4, "smoke", experts_root=experts_root,
                  member_overrides=[[], ["dpig.lr=0.5"]])
    with pytest.raises(ConfigError, match=r"only the methods config/methods.yaml marks batched \(ours, ours_nossf, ours_int\) .* not bc"):
        run_batch([("ours", 0), ("bc", 0)], "reacher", 4, "smoke", experts_root=experts_root)
    with pytest.raises(ConfigError, match="lists a run twice"):
        run_batch([("ours", 0), ("ours", 0)], "reacher", 4, "smoke", experts_root=experts_root)
    outs = run_batch([("ours", 0), ("ours", 1)], "reacher", 4, "smoke", [tmp_path / "n0", tmp_path / "n1"],
                     overrides=["dpig.max_interactions=100"], experts_root=experts_root,
                     member_overrides=[[], ["dpig.obs_norm=none"]])  # obs_norm may differ
    assert [yaml.safe_load((d / "config.yaml").read_text())["dpig"]["obs_norm"] for d in outs] == ["expert", "none"]
    assert all((d / "log.csv").exists() for d in outs)


def test_a_member_with_a_shorter_budget_leaves_its_batch_as_its_single_run_ends(experts_root, tmp_path):
    """Members of a batch may have their own max_interactions: the shorter one's log equals its single
    run's, and the other trains on to its own budget."""
    common = ["dpig.checkpoint_every=10000", "common.eval_every=50"]
    short, long = run_batch([("ours", 0), ("ours_int", 0)], "reacher", 4, "smoke",
                            [tmp_path / "b" / "ours", tmp_path / "b" / "ours_int"], overrides=common,
                            experts_root=experts_root,
                            member_overrides=[["dpig.max_interactions=100"], ["dpig.max_interactions=250"]])
    alone = run("ours", "reacher", 4, 0, "smoke", tmp_path / "alone", overrides=[*common, "dpig.max_interactions=100"],
                experts_root=experts_root)
    pd.testing.assert_frame_equal(log_of(short), log_of(alone))
    assert log_of(long)["interactions"].iloc[-1] == 250

