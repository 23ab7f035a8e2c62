"""Expert datasets as Minari datasets: export, a bitwise round trip, and training on an import."""

import json

import numpy as np
import pandas as pd
import pytest
import yaml

from algos.core.errors import DatasetError
from algos.core.performance import expert_hash
from algos.data.minari_io import export_minari, load_minari
from algos.run import run

NAME = "dpig-repro/reacher/expert-v0"


@pytest.fixture
def exported(experts_root, tmp_path, monkeypatch):
    root = tmp_path / "minari"
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(root))
    assert export_minari("reacher", root, experts_root=experts_root) == NAME
    return root


def test_the_export_holds_every_step_of_the_npz_bit_for_bit(experts_root, exported):
    import minari

    data = np.load(experts_root / "reacher" / "demos.npz")
    dataset = minari.load_dataset(NAME)
    assert dataset.total_episodes == len(data["lengths"]) == 25
    starts = np.r_[0, np.cumsum(data["lengths"])]
    for i, episode in enumerate(dataset.iterate_episodes()):
        a, b = starts[i], starts[i + 1]
        np.testing.assert_array_equal(episode.observations, data["obs"][a + i:b + i + 1], strict=True)
        np.testing.assert_array_equal(episode.actions, data["acts"][a:b], strict=True)
        np.testing.assert_array_equal(episode.rewards, data["rews"][a:b], strict=True)
        ends = np.zeros(b - a, dtype=bool)
        np.testing.assert_array_equal(episode.terminations, np.r_[ends[:-1], data["terminated"][i]], strict=True)
        np.testing.assert_array_equal(episode.truncations, np.r_[ends[:-1], data["truncated"][i]], strict=True)
    meta = dataset.storage.metadata
    assert dataset.spec.env_spec.id == "Reacher-v5" and meta["ref_max_score"] > meta["ref_min_score"]
    provenance = json.loads(meta["dpig_repro"])
    assert provenance["expert_sha256"] == expert_hash(experts_root / "reacher")
    assert provenance["policy_mode"] == "deterministic" and provenance["seeds"] == [300, 324]


def test_a_run_on_the_import_equals_the_run_on_the_npz(experts_root, exported, tmp_path):
    """Ours trained on the Minari copy of a dataset writes the log of Ours trained on the .npz (the
    same trajectories); its config.yaml names the dataset and its hash."""
    settings = ["dpig.max_interactions=200", "common.eval_every=100"]
    from_npz = run("ours", "reacher", 4, 0, "smoke", tmp_path / "npz", overrides=settings, experts_root=experts_root)
    from_minari = run("ours", "reacher", 4, 0, "smoke", tmp_path / "minari_run", experts_root=experts_root,
                      overrides=[*settings, f"common.demos=minari:{NAME}"])
    logs = [pd.read_csv(d / "log.csv").drop(columns=["cpu_time_s", "wall_time_s"]) for d in (from_npz, from_minari)]
    pd.testing.assert_frame_equal(*logs, check_exact=True)
    cfg = yaml.safe_load((from_minari / "config.yaml").read_text())
    assert cfg["demos"] == f"minari:{NAME}" and len(cfg["demos_sha256"]) == 64


def test_a_dataset_of_another_task_or_too_few_episodes_is_refused(exported):
    with pytest.raises(DatasetError, match=r"does not fit task hopper: environment Reacher-v5 \(the task's: "
                                           r"Hopper-v5\); observation shape \(10,\) \(the task's: \(11,\)\)"):
        load_minari(NAME, "hopper", 4)
    with pytest.raises(DatasetError, match="asked for 26 trajectories, it holds 25"):
        load_minari(NAME, "reacher", 26)
    with pytest.raises(DatasetError, match="not in the local root"):
        load_minari("dpig-repro/reacher/none-v0", "reacher", 4)
