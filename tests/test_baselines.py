"""BC and GAIL: the reward the generator sees, the discriminator, interactions, determinism, resume."""

import numpy as np
import pandas as pd
import pytest
import torch

from algos.harness.context import TIMING_COLUMNS
from algos.methods.gail import Discriminator, DiscriminatorReward, discriminator_loss
from algos.run import run

GAIL_SMOKE = ["gail.iterations=3", "gail.steps_per_iter=256", "common.eval_every=256"]


def _log(path):
    return pd.read_csv(path / "log.csv").drop(columns=list(TIMING_COLUMNS))


def _vec(seed):
    from stable_baselines3.common.env_util import make_vec_env

    return make_vec_env("Reacher-v5", n_envs=1, seed=seed)


def test_generator_reward_is_minus_log_one_minus_d_and_true_reward_is_kept():
    torch.manual_seed(0)
    disc = Discriminator(10, 2, [16, 16])
    mean, std = np.linspace(-1, 1, 10), np.linspace(0.5, 2, 10)
    wrapped, raw = DiscriminatorReward(_vec(3), disc, mean, std), _vec(3)
    obs, raw_obs = wrapped.reset(), raw.reset()
    np.testing.assert_allclose(obs, (raw_obs - mean) / std, rtol=1e-6)
    rng = np.random.default_rng(0)
    for _ in range(120):  # crosses episode ends (Reacher: 50 steps)
        action = rng.uniform(-1, 1, size=(1, 2)).astype(np.float32)
        with torch.no_grad():
            d = torch.sigmoid(disc(torch.as_tensor(obs, dtype=torch.float32), torch.as_tensor(action)))
        expected = -torch.log(1 - d).numpy()
        obs, reward, done, info = wrapped.step(action)
        raw_obs, raw_reward, raw_done, _ = raw.step(action)
        np.testing.assert_allclose(reward, expected, rtol=1e-5)
        assert info[0]["true_reward"] == pytest.approx(float(raw_reward[0]))
        assert done[0] == raw_done[0]
        np.testing.assert_allclose(obs, (raw_obs - mean) / std, rtol=1e-5)


def test_discriminator_loss_falls_on_separable_data():
    torch.manual_seed(0)
    disc = Discriminator(4, 2, [32, 32])
    opt = torch.optim.Adam(disc.parameters(), lr=0.01)
    expert = (torch.randn(200, 4) + 2, torch.randn(200, 2))
    gen = (torch.randn(200, 4) - 2, torch.randn(200, 2))
    first, _ = discriminator_loss(disc, expert, gen, 0.001)
    for _ in range(100):
        loss, stats = discriminator_loss(disc, expert, gen, 0.001)
        opt.zero_grad()
        loss.backward()
        opt.step()
    assert float(loss.detach()) < 0.1 * float(first.detach())
    assert stats["disc_expert_acc"] == 1.0 and stats["disc_gen_acc"] == 1.0


def test_gail_log_counts_generator_steps_and_is_seeded(experts_root, tmp_path):
    a = run("gail", "reacher", 4, 0, "smoke", tmp_path / "a", overrides=GAIL_SMOKE, experts_root=experts_root)
    log = pd.read_csv(a / "log.csv")
    assert log["interactions"].tolist() == [0, 256, 512, 768]
    assert log["iteration"].tolist() == [0, 1, 2, 3]
    assert log["episodes"].tolist() == [0, 5, 10, 15]  # 50-step episodes
    assert log.loc[1:, "true_ep_return"].notna().all()
    b = run("gail", "reacher", 4, 0, "smoke", tmp_path / "b", overrides=GAIL_SMOKE, experts_root=experts_root)
    pd.testing.assert_frame_equal(_log(a), _log(b))


def test_gail_kill_and_resume_neither_repeats_nor_loses_rows(experts_root, tmp_path, monkeypatch):
    from sb3_contrib import TRPO

    original, calls = TRPO.train, {"n": 0}

    def dying_train(self):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return original(self)

    monkeypatch.setattr(TRPO, "train", dying_train)
    with pytest.raises(KeyboardInterrupt):
        run("gail", "reacher", 4, 0, "smoke", tmp_path / "g", overrides=GAIL_SMOKE, experts_root=experts_root)
    assert (tmp_path / "g" / "checkpoint.pt").exists()
    monkeypatch.setattr(TRPO, "train", original)
    run("gail", "reacher", 4, 0, "smoke", tmp_path / "g", overrides=GAIL_SMOKE, experts_root=experts_root)
    log = pd.read_csv(tmp_path / "g" / "log.csv")
    assert log["interactions"].tolist() == [0, 256, 512, 768]
    assert log["iteration"].tolist() == [0, 1, 2, 3]
    assert not (tmp_path / "g" / "checkpoint.pt").exists()


BC = ["bc.max_epochs=200", "bc.patience=5", "bc.eval_every_epochs=5"]


def test_bc_validation_loss_falls_early_stopping_stops_and_no_interactions(experts_root, tmp_path):
    out = run("bc", "reacher", 25, 0, "smoke", tmp_path / "bc", overrides=BC, experts_root=experts_root)
    log = pd.read_csv(out / "log.csv")
    assert (log["interactions"] == 0).all() and (log["episodes"] == 0).all()
    assert log["val_loss"].iloc[-1] < 0.5 * log["val_loss"].iloc[0]
    assert log["epoch"].iloc[-1] < 200  # stopped early
    assert log["val_loss"].iloc[-1] == pytest.approx(log["best_val_loss"].iloc[-1])  # the best is kept
    again = run("bc", "reacher", 25, 0, "smoke", tmp_path / "bc2", overrides=BC, experts_root=experts_root)
    pd.testing.assert_frame_equal(_log(out), _log(again))


def test_bc_split_is_70_30_and_disjoint():
    from algos.methods.bc import split

    train, val = split(1000, 0.3, np.random.default_rng(0))
    assert len(train) == 700 and len(val) == 300 and not set(train) & set(val)


def test_training_clock_leaves_out_the_time_it_stands_still():
    import time

    from algos.harness.context import TrainingClock

    def busy(seconds: float) -> None:
        t0 = time.process_time()
        while time.process_time() - t0 < seconds:
            pass

    clock = TrainingClock()
    busy(0.05)  # before start
    assert clock.read() == (0.0, 0.0) and not clock.running
    clock.start()
    busy(0.05)
    time.sleep(0.01)  # wall time without CPU time: busy alone leaves wall and CPU within the clocks' jitter
    clock.stop()
    busy(0.05)  # stopped
    cpu, wall = clock.read()
    assert 0.05 <= cpu < 0.07 and wall >= cpu


def test_a_coordinate_constant_in_the_expert_data_is_centred_not_scaled():
    """Ant's expert data holds 54 contact-force coordinates that are exactly 0; standardised by a floored
    std, a learner's contact of 0.5 would reach the networks as 5e5. Such a coordinate keeps std 1."""
    import numpy as np

    from algos.data.inputs import standardisation

    states = np.array([[1.0, 0.0, 2.0], [3.0, 0.0, 2.0 + 1e-9], [5.0, 0.0, 2.0]])
    mean, std = standardisation("expert", states)
    assert np.allclose(mean, states.mean(0)) and std[0] == states[:, 0].std()
    assert std[1] == std[2] == 1.0
    assert (np.array([3.0, 0.5, 2.0]) - mean)[1] / std[1] == 0.5
    assert np.array_equal(standardisation("none", states)[1], np.ones(3))
    mean, std = standardisation("expert_masked", states)  # dropped: whatever the learner's contact, 0
    assert np.array_equal((np.array([3.0, 0.5, 2.5]) - mean) / std, [0.0, 0.0, 0.0])


def test_a_constant_coordinate_is_found_by_equality_not_by_its_float32_std():
    """Humanoid's body masses: 74,989 equal float32 values have a float32 std of 4e-4 (the rounding of
    their float32 mean), far above the std threshold; they are still constant, centred on their value."""
    import numpy as np

    from algos.data.inputs import CONSTANT_STD, standardisation

    rng = np.random.default_rng(0)
    states = np.stack([rng.normal(size=74_989), np.full(74_989, 1.2295402)], 1).astype(np.float32)
    assert states.std(0)[1] > 100 * CONSTANT_STD  # summed row by row, as standardisation sums
    mean, std = standardisation("expert", states)
    assert std[1] == 1.0 and mean[1] == states[0, 1]
    assert std[0] == states.std(0)[0] and mean[0] == states.mean(0)[0]
