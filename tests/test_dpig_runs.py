"""A single Ours-family run: its directory and log, its float mode, determinism, kill and resume, a NaN's
clear error, and the resumes that are refused (other settings, another dataset)."""

import hashlib
import shutil

import pandas as pd
import pytest
import torch
import yaml

from algos.core.config import run_config
from algos.core.errors import ConfigError, TrainingDiverged
from algos.core.machine import cpu_kind, machines_after
from algos.data.datasets import sample_dataset
from algos.methods.dpig import DPIG
from algos.run import run
from tests.dpig_helpers import killed_at_update, log_of, run_smoke


def test_run_directory_and_log_columns(experts_root, tmp_path):
    out = run_smoke(experts_root, tmp_path, "a")
    assert {p.name for p in out.iterdir()} == {"config.yaml", "log.csv", "policy.pt", "policy_avg.pt"}
    log = pd.read_csv(out / "log.csv")
    assert list(log.columns[:10]) == ["interactions", "episodes", "updates", "cpu_time_s", "wall_time_s",
                                      "return_mean", "return_std", "prr", "return_mean_avg", "prr_avg"]
    assert {"reward_loss", "screening_loss", "policy_loss", "v_mean"} <= set(log.columns)
    assert log["interactions"].tolist() == [0, 100, 200, 300]
    assert (log["updates"] == log["interactions"]).all()
    assert log["episodes"].tolist() == [0, 2, 4, 6]  # Reacher episodes are 50 steps
    assert log["cpu_time_s"].is_monotonic_increasing


def _flushes_denormals() -> bool:
    return (torch.tensor([1e-39]) * 1.0).item() == 0.0  # 1e-39 is below float32's smallest normal


@pytest.mark.parametrize("flush", [True, False])
def test_training_and_evaluation_use_the_run_float_mode(experts_root, tmp_path, monkeypatch, flush):
    import algos.methods.dpig
    import algos.run
    from algos.data.experts import Episode

    out = run_smoke(experts_root, tmp_path, "a", extra=[f"common.flush_denormal={str(flush).lower()}"])
    assert yaml.safe_load((out / "config.yaml").read_text())["flush_denormal"] is flush
    seen = []
    monkeypatch.setattr(algos.methods.dpig, "train_batch", lambda *args: seen.append(_flushes_denormals()))
    run_smoke(experts_root, tmp_path, "b", extra=[f"common.flush_denormal={str(flush).lower()}"])
    monkeypatch.setattr(algos.methods.dpig, "rollout_stacked",
                        lambda *args: seen.append(_flushes_denormals()) or [[Episode(0.0, 1, False, 0.0)]])
    algos.run.evaluate_run(out)
    assert seen == [flush, flush] and not _flushes_denormals()


def test_same_seed_gives_identical_log(experts_root, tmp_path):
    a, b = run_smoke(experts_root, tmp_path, "a"), run_smoke(experts_root, tmp_path, "b")
    pd.testing.assert_frame_equal(log_of(a), log_of(b))
    c = run_smoke(experts_root, tmp_path, "c", seed=1)
    assert not log_of(a)["return_mean"].equals(log_of(c)["return_mean"])


def test_kill_and_resume_gives_the_same_log(experts_root, tmp_path, monkeypatch):
    whole = run_smoke(experts_root, tmp_path, "whole", algo="ours_nossf")
    # killed after the checkpoint at 200 interactions
    killed_at_update(monkeypatch, 230, lambda: run_smoke(experts_root, tmp_path, "killed", algo="ours_nossf"))
    killed = tmp_path / "killed"
    assert (killed / "checkpoint.pt").exists() and not (killed / "log.csv").exists()
    (killed / "progress.csv").rename(killed / "partial_log.csv")  # the stop's committed evaluations
    run_smoke(experts_root, tmp_path, "killed", algo="ours_nossf")
    pd.testing.assert_frame_equal(log_of(whole), log_of(killed))
    assert not (killed / "checkpoint.pt").exists() and not (killed / "partial_log.csv").exists()
    mtime = (killed / "log.csv").stat().st_mtime_ns
    run_smoke(experts_root, tmp_path, "killed", algo="ours_nossf")  # a finished run rerun does nothing
    assert (killed / "log.csv").stat().st_mtime_ns == mtime


def test_nan_in_a_batch_stops_with_a_clear_error(experts_root, tmp_path, monkeypatch):
    original = DPIG.update

    def poisoned(self):
        if self.buffer.sizes[0] == 120:
            self.expert_states[:] = float("nan")
        return original(self)

    monkeypatch.setattr(DPIG, "update", poisoned)
    with pytest.raises(TrainingDiverged, match=r"non-finite reward_loss.*at interaction 120") as err:
        run_smoke(experts_root, tmp_path, "nan")
    assert "checkpoint.pt" in str(err.value)
    assert (tmp_path / "nan" / "checkpoint.pt").exists()  # the last good checkpoint (100) is kept
    assert (tmp_path / "nan" / "progress.csv").exists()


def test_missing_inputs_and_changed_config_are_clear_errors(experts_root, tmp_path):
    from algos.core.errors import ConfigError
    from algos.core.performance import ExpertFileError

    with pytest.raises(ExpertFileError, match="performance.json is missing"):
        run("ours", "reacher", 4, 0, "smoke", tmp_path / "x", experts_root=tmp_path / "nowhere")
    run_smoke(experts_root, tmp_path, "y", extra=["dpig.max_interactions=100"])
    (tmp_path / "y" / "log.csv").unlink()
    with pytest.raises(ConfigError, match="differing keys: \\['dpig'\\]"):
        run_smoke(experts_root, tmp_path, "y", extra=["dpig.lr=0.5"])


def test_a_resume_under_another_rule_for_per_episode_coordinates_is_refused_only_where_it_changes_inputs(
        experts_root, tmp_path):
    """Reacher's goal is constant within each trajectory, so common.episode_constant changes its inputs
    and a resume under another value is refused; Hopper has no such coordinate, and resumes."""
    from algos.core.errors import ConfigError

    for task, refused in (("reacher", True), ("hopper", False)):
        out = run("ours", task, 4, 0, "smoke", tmp_path / task, overrides=["dpig.max_interactions=100"],
                  experts_root=experts_root)
        (out / "log.csv").unlink()
        again = lambda: run("ours", task, 4, 0, "smoke", out, experts_root=experts_root,  # noqa: E731
                            overrides=["dpig.max_interactions=100", "common.episode_constant=reset"])
        if refused:
            with pytest.raises(ConfigError, match=r"differing keys: \['episode_constant'\]"):
                again()
        else:
            again()
            assert yaml.safe_load((out / "config.yaml").read_text())["episode_constant"] == "reset"


def test_a_resume_on_another_dataset_is_refused(experts_root, tmp_path):
    """A run records its dataset's sha256; resumed after the dataset was sampled again with other bytes
    (as on another kind of CPU) it stops with an error naming the recorded hash; a config.yaml written
    before the hash was recorded resumes."""
    root = tmp_path / "experts"
    shutil.copytree(experts_root / "reacher", root / "reacher")
    demos, short = root / "reacher" / "demos.npz", ["dpig.max_interactions=100"]
    out = run_smoke(root, tmp_path, "r", extra=short)
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    assert cfg["demos_sha256"] == hashlib.sha256(demos.read_bytes()).hexdigest()
    (out / "log.csv").unlink()
    sample_dataset("reacher", root / "reacher", demos, 25, seed=301)
    with pytest.raises(ConfigError, match=f"started on another dataset \\(demos_sha256 {cfg['demos_sha256']}\\)"):
        run_smoke(root, tmp_path, "r", extra=short)
    del cfg["demos_sha256"]
    (out / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    run_smoke(root, tmp_path, "r", extra=short)
    assert (out / "log.csv").is_file()


def test_a_run_records_the_kinds_of_cpu_it_trained_on(experts_root, tmp_path, monkeypatch):
    """config.yaml's machines: this CPU for a fresh run; a run resumed from its checkpoint on another
    kind of CPU keeps the first and adds the second, one resumed from before machines were recorded
    starts its list with "not recorded"; a run that never checkpointed starts afresh, on one CPU."""
    import algos.harness.run as harness

    out = tmp_path / "r"
    config, other = out / "config.yaml", "Other CPU, AVX2"
    killed_at_update(monkeypatch, 120, lambda: run_smoke(experts_root, tmp_path, "r"))  # checkpointed at 100
    assert yaml.safe_load(config.read_text())["machines"] == [cpu_kind()]
    with monkeypatch.context() as m:
        m.setattr(harness, "cpu_kind", lambda: other)
        killed_at_update(m, 20, lambda: run_smoke(experts_root, tmp_path, "r"))
    assert yaml.safe_load(config.read_text())["machines"] == [cpu_kind(), other]
    cfg = yaml.safe_load(config.read_text())
    del cfg["machines"]
    config.write_text(yaml.safe_dump(cfg, sort_keys=False))
    run_smoke(experts_root, tmp_path, "r")
    assert yaml.safe_load(config.read_text())["machines"] == ["not recorded", cpu_kind()]
    (out / "log.csv").unlink()
    run_smoke(experts_root, tmp_path, "r")  # no checkpoint left: trained again from the start
    assert yaml.safe_load(config.read_text())["machines"] == [cpu_kind()]


def test_a_cpu_is_named_by_its_model_and_widest_vector_set():
    flags = "fpu sse2 avx avx2 avx512f avx512bw"
    assert cpu_kind(f"model name\t: AMD EPYC\nflags\t\t: {flags}\n") == "AMD EPYC, AVX-512"
    assert cpu_kind(f"model name : Intel Xeon\nflags : {flags} avx512_bf16 amx_bf16 amx_tile\n") == "Intel Xeon, AMX"
    assert cpu_kind("model name : AMD EPYC\nflags : sse2 avx avx2\n") == "AMD EPYC, AVX2"
    assert machines_after(["A, AVX2"], "A, AVX2") == ["A, AVX2"]
    assert machines_after(["A, AVX2"], "B, AMX") == ["A, AVX2", "B, AMX"]


def test_run_config_records_the_variant(experts_root):
    cfg = run_config("smoke", "ours_int", "reacher", 4, 0)
    assert cfg["algo"] == "ours_int" and cfg["dpig"]["obs_norm"] == "expert"

