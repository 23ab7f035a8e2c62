import json
import zipfile

import numpy as np
import pytest

from algos.core.errors import DatasetError
from algos.core.files import dataset_file
from algos.core.performance import MODEL_FILE, PERF_FILE, STATS_FILE, ExpertFileError, read_performance
from algos.data.datasets import _npz_bytes, load_dataset, sample_dataset
from algos.data.experts import LOG_FILE, load_expert


def test_tiny_training_writes_every_expert_file(experts_root):
    out = experts_root / "reacher"
    for name in (MODEL_FILE, STATS_FILE, LOG_FILE, PERF_FILE, "train_config.yaml"):
        assert (out / name).is_file(), name
    assert not (out / "checkpoint").exists()
    rows = (out / LOG_FILE).read_text().splitlines()
    assert rows[0].startswith("timesteps,episodes,ep_return_mean")
    assert [int(r.split(",")[0]) for r in rows[1:]] == [512, 1024]
    perf = read_performance(out)
    assert perf["expert"]["n"] == 2 and perf["random"]["n"] == 2
    assert perf["expert_mode"] == "deterministic"


def test_a_stale_performance_file_is_refused(experts_root, tmp_path):
    import shutil

    expert = shutil.copytree(experts_root / "reacher", tmp_path / "reacher")
    read_performance(expert)
    (expert / STATS_FILE).write_bytes((expert / STATS_FILE).read_bytes() + b"retrained")
    with pytest.raises(ExpertFileError, match="not computed for the expert files beside it"):
        read_performance(expert)


def test_model_selection_keeps_the_best_chunk(experts_root):
    from algos.data.experts import SELECTION_FILE, expert_settings, rollout_returns

    rows = [r.split(",") for r in (experts_root / "reacher" / SELECTION_FILE).read_text().splitlines()[1:]]
    assert [int(t) for t, _ in rows] == [512, 1024]
    settings = expert_settings("reacher")
    expert = load_expert(experts_root / "reacher")
    score = np.mean(rollout_returns("reacher", expert.act, 5, settings["select_seed"]))
    assert score == pytest.approx(max(float(r) for _, r in rows), abs=1e-3)


def test_expert_save_load_gives_identical_actions(experts_root):
    a, b = load_expert(experts_root / "hopper"), load_expert(experts_root / "hopper")
    obs = np.random.default_rng(0).normal(size=(32, 11))
    np.testing.assert_array_equal(a.act(obs), b.act(obs))
    direct, _ = a.model.predict(a.normalize(obs), deterministic=True)
    np.testing.assert_array_equal(a.act(obs), np.clip(direct, -1, 1))


def test_missing_expert_files_are_named(tmp_path):
    with pytest.raises(ExpertFileError, match="model.zip is missing"):
        load_expert(tmp_path)
    with pytest.raises(ExpertFileError, match="performance.json is missing"):
        read_performance(tmp_path)
    (tmp_path / PERF_FILE).write_text("{not json")
    with pytest.raises(ExpertFileError, match="not a valid performance file"):
        read_performance(tmp_path)


def test_dataset_round_trip_and_nesting(experts_root):
    path = experts_root / "hopper" / "demos.npz"
    raw = np.load(path)
    full = load_dataset(path, "hopper", 4)
    assert len(full) == 4
    for i, traj in enumerate(full.trajectories):
        assert traj.obs.shape == (raw["lengths"][i] + 1, 11) and traj.acts.shape == (raw["lengths"][i], 3)
        assert traj.ret == pytest.approx(raw["returns"][i])
        assert traj.terminated == raw["terminated"][i] and traj.truncated == raw["truncated"][i]
    first_two = load_dataset(path, "hopper", 2)
    for a, b in zip(first_two.trajectories, full.trajectories[:2]):
        np.testing.assert_array_equal(a.obs, b.obs)
    states, actions = full.states_actions()
    assert states.shape == (raw["lengths"].sum(), 11) and actions.shape == (raw["lengths"].sum(), 3)
    assert full.meta["task"] == "hopper" and full.meta["seeds"] == [300, 303]
    assert len(full.meta["expert_sha256"]) == 64


def test_dataset_sampling_is_seeded_and_byte_identical(experts_root, tmp_path):
    expert = experts_root / "reacher"
    a = sample_dataset("reacher", expert, tmp_path / "a.npz", 3, seed=300)
    b = sample_dataset("reacher", expert, tmp_path / "b.npz", 3, seed=300)
    c = sample_dataset("reacher", expert, tmp_path / "c.npz", 3, seed=301)
    assert a.read_bytes() == b.read_bytes()
    assert a.read_bytes() != c.read_bytes()
    # the 3-trajectory file is the first 3 of the 25-trajectory one (same seeds)
    big = load_dataset(expert / "demos.npz", "reacher", 3)
    small = load_dataset(a, "reacher", 3)
    for x, y in zip(big.trajectories, small.trajectories):
        np.testing.assert_array_equal(x.acts, y.acts)


def _rewrite(src, dst, **changes):
    arrays = dict(np.load(src))
    for key, value in changes.items():
        if value is None:
            del arrays[key]
        else:
            arrays[key] = value
    dst.write_bytes(_npz_bytes(arrays))
    return dst


@pytest.mark.parametrize("change, message", [
    (lambda a: {"acts": None}, "required array 'acts' is missing"),
    (lambda a: {"obs": a["obs"][:, :5]}, "'obs' has shape"),
    (lambda a: {"acts": a["acts"].astype(np.float64)}, "'acts' has dtype float64"),
    (lambda a: {"rews": np.where(np.arange(len(a["rews"])) == 3, np.nan, a["rews"])}, "non-finite"),
    (lambda a: {"meta": np.array(json.dumps({"task": "ant"}))}, "dataset of task 'ant', asked for 'hopper'"),
])
def test_loader_validation_errors_name_the_file(experts_root, tmp_path, change, message):
    src = experts_root / "hopper" / "demos.npz"
    bad = _rewrite(src, tmp_path / "bad.npz", **change(np.load(src)))
    with pytest.raises(DatasetError, match=message) as err:
        load_dataset(bad, "hopper", 4)
    assert str(bad) in str(err.value)


def test_loader_refuses_missing_corrupt_and_too_many(experts_root, tmp_path):
    with pytest.raises(DatasetError, match="missing; sample it"):
        load_dataset(tmp_path / "none.npz", "hopper", 4)
    corrupt = tmp_path / "corrupt.npz"
    corrupt.write_bytes((experts_root / "hopper" / "demos.npz").read_bytes()[:200])
    with pytest.raises(DatasetError, match="not a readable dataset"):
        load_dataset(corrupt, "hopper", 4)
    with pytest.raises(DatasetError, match="asked for 5 trajectories, the file holds 4"):
        load_dataset(experts_root / "hopper" / "demos.npz", "hopper", 5)
    assert zipfile.is_zipfile(experts_root / "hopper" / "demos.npz")


def test_same_seed_trains_the_same_expert(experts_root, tmp_path):
    from tests.conftest import TINY_TRPO
    from algos.data.experts import expert_settings, train_expert

    out = train_expert("reacher", tmp_path / "again", expert_settings("reacher", **TINY_TRPO), seed=0)
    obs = np.random.default_rng(1).normal(size=(16, 10))
    np.testing.assert_array_equal(load_expert(out).act(obs), load_expert(experts_root / "reacher").act(obs))
    other = train_expert("reacher", tmp_path / "other", expert_settings("reacher", **TINY_TRPO), seed=1)
    assert not np.array_equal(load_expert(other).act(obs), load_expert(out).act(obs))


def test_killed_expert_training_resumes_from_its_last_chunk(tmp_path, monkeypatch):
    from sb3_contrib import TRPO

    from algos.data import experts
    from algos.data.experts import SELECTION_FILE, expert_settings, train_expert
    from tests.conftest import TINY_TRPO

    original, calls = TRPO.learn, {"n": 0}

    def dying_learn(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        return original(self, *args, **kwargs)

    monkeypatch.setattr(TRPO, "learn", dying_learn)
    settings = expert_settings("reacher", **TINY_TRPO)
    with pytest.raises(KeyboardInterrupt):
        train_expert("reacher", tmp_path / "e", settings)
    assert (tmp_path / "e" / "checkpoint" / MODEL_FILE).exists() and not (tmp_path / "e" / MODEL_FILE).exists()
    monkeypatch.setattr(TRPO, "learn", original)
    train_expert("reacher", tmp_path / "e", settings)
    rows = (tmp_path / "e" / LOG_FILE).read_text().splitlines()[1:]
    assert [int(r.split(",")[0]) for r in rows] == [512, 1024]
    assert load_expert(tmp_path / "e").model.num_timesteps == 1024
    # A raised budget extends the finished expert, and the kept chunk still competes with the new
    # ones: scores that fall with every call make the kept chunk (scored first) the best.
    kept = load_expert(tmp_path / "e").model.num_timesteps
    falling = iter(range(100))
    monkeypatch.setattr(experts, "rollout_returns", lambda *args, **kwargs: [-float(next(falling))])
    train_expert("reacher", tmp_path / "e", {**settings, "total_timesteps": 2048})
    rows = [r.split(",") for r in (tmp_path / "e" / SELECTION_FILE).read_text().splitlines()[1:]]
    assert [int(t) for t, _ in rows] == sorted({512, kept, 1536, 2048})
    assert load_expert(tmp_path / "e").model.num_timesteps == kept


def test_stochastic_demos_are_seeded_and_the_loader_checks_the_mode(experts_root, tmp_path):
    expert = experts_root / "hopper"
    a = sample_dataset("hopper", expert, tmp_path / "a.npz", 2, seed=300, deterministic=False)
    b = sample_dataset("hopper", expert, tmp_path / "b.npz", 2, seed=300, deterministic=False)
    assert a.read_bytes() == b.read_bytes()
    stochastic = load_dataset(a, "hopper", 2, "stochastic")
    deterministic = load_dataset(expert / "demos.npz", "hopper", 2)
    assert stochastic.meta["policy_mode"] == "stochastic"
    assert not np.array_equal(stochastic.trajectories[0].acts[:5], deterministic.trajectories[0].acts[:5])
    with pytest.raises(DatasetError, match="'stochastic' expert policy, but the run's config asks for "
                                           "common.demos: deterministic"):
        load_dataset(a, "hopper", 2)
    with pytest.raises(DatasetError, match="'deterministic' expert policy.*common.demos: stochastic"):
        load_dataset(expert / "demos.npz", "hopper", 2, "stochastic")
    assert dataset_file(expert, "stochastic").name == "demos_stochastic.npz"
    with pytest.raises(DatasetError, match="demos mode 'noisy'"):
        dataset_file(expert, "noisy")
