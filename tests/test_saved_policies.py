"""Each method's saved final policy reproduces the last row of its run's log.csv."""

import pytest

from algos.run import evaluate_run, run

SMOKE = {"ours": [], "bc": [], "gail": ["gail.iterations=2", "gail.steps_per_iter=256", "common.eval_every=256"],
         "mgail": ["mgail.iterations=2"]}


@pytest.mark.parametrize("algo", sorted(SMOKE))
def test_saved_policy_reproduces_the_last_logged_return(algo, experts_root, tmp_path):
    out = run(algo, "reacher", 4, 0, "smoke", tmp_path / algo, overrides=SMOKE[algo], experts_root=experts_root)
    result = evaluate_run(out)
    assert result["return_mean"] == result["logged_return_mean"]
    other = evaluate_run(out, episodes=2, seed=123)  # other seeds: other episodes
    assert other["return_mean"] != result["return_mean"] and len(other["returns"]) == 2


def test_unfinished_run_directory_is_a_clear_error(tmp_path):
    (tmp_path / "config.yaml").write_text("algo: ours\n")
    with pytest.raises(FileNotFoundError, match="not a finished run directory: no log.csv, policy.pt"):
        evaluate_run(tmp_path)


COMMITTED = ["results/laptop/reacher/ds4/ours/seed0", "results/laptop/reacher/ds4/ours_nossf/seed0",
             "results/laptop/reacher/ds4/ours_int/seed0", "results/laptop/reacher/ds4/bc/seed0",
             "results/laptop/reacher/ds4/gail/seed0", "results/laptop/hopper/ds4/mgail/seed0",
             "results/dac/reacher/ds4/dac/seed0", "results/six_tasks/reacher/ds4/bc_stochastic/seed0"]


@pytest.mark.parametrize("run_dir", COMMITTED)
def test_a_committed_runs_policy_reproduces_its_last_logged_return(run_dir):
    """The committed runs stay valid as the code moves: each method's saved policy, loaded by today's
    code from its config.yaml and policy.pt, scores the last row of its log.csv: exactly on the kind of
    CPU that trained it, to float rounding on another (Reacher's and this Hopper run's short episodes
    keep that within 1e-6 of the return; docs/reference.md)."""
    result = evaluate_run(run_dir)
    assert result["return_mean"] == pytest.approx(result["logged_return_mean"], rel=1e-6)


def test_an_episode_knows_whether_the_task_or_the_time_limit_ended_it():
    """evaluate-run reports episode lengths and falls: Hopper pushed hard one way falls (terminated)
    long before its 1000-step limit; Reacher never terminates and stops at its 50 steps."""
    import numpy as np

    from algos.data.experts import rollout_episodes

    (hopper,) = rollout_episodes("hopper", lambda obs: np.ones(3, dtype=np.float32), 1, 0)
    assert hopper.terminated and 0 < hopper.length < 1000 and hopper.at_bound == 1.0
    (reacher,) = rollout_episodes("reacher", lambda obs: np.zeros(2, dtype=np.float32), 1, 0)
    assert not reacher.terminated and reacher.length == 50 and reacher.at_bound == 0.0


def test_the_fraction_of_actions_at_a_bound_counts_each_coordinate_within_1_percent_of_the_range():
    import numpy as np

    from algos.data.experts import at_bound_fraction

    low, high = np.array([-1.0, 0.0]), np.array([1.0, 10.0])
    actions = np.array([[-0.99, 9.95], [0.97, 0.05], [0.0, 5.0], [1.0, 0.2]])
    assert at_bound_fraction(actions, low, high) == 4 / 8  # -0.99, 9.95, 0.05, 1.0
