"""Aggregates across tasks: rliable's statistics, stratified intervals, and a byte-stable report."""

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from algos.analysis import aggregate, metrics


def test_iqm_is_the_mean_of_the_middle_half():
    assert metrics.iqm(np.array([[0.0, 1.0], [2.0, 3.0], [4.0, 100.0], [5.0, 6.0]])) == pytest.approx(3.5)


def test_probability_of_improvement_counts_pairs_and_ties_per_task():
    x = [np.array([1.0, 2.0, 3.0]), np.array([0.5, 0.5, 0.5])]
    y = [np.array([0.0, 0.0, 0.0]), np.array([0.5, 0.5, 1.0])]
    # task 1: every pair X > Y (1.0); task 2: 6 ties and 3 losses of 9 pairs (3 / 9)
    assert metrics.improvement(x, y) == pytest.approx((1.0 + 3 / 9) / 2)


def test_the_interval_resamples_runs_within_each_task():
    """Each task's runs alike (but tasks unlike): a stratified bootstrap has nothing to resample,
    where pooling the runs would; runs that differ give an interval around the point."""
    alike = np.array([[0.0, 1.0]] * 3)
    assert metrics.stratified_interval(alike, np.mean) == (0.5, pytest.approx(np.array([0.5, 0.5])))
    differ = np.array([[0.0, 1.0], [0.2, 0.8], [0.4, 0.9]])
    point, (low, high) = metrics.stratified_interval(differ, np.mean)
    assert point == pytest.approx(differ.mean()) and low < point < high
    pooled = stats.bootstrap((differ.ravel(),), np.mean, n_resamples=metrics.REPS, method="percentile",
                             rng=np.random.default_rng(metrics.SEED)).confidence_interval
    assert high - low < pooled.high - pooled.low  # the tasks' difference is not resampled


def _run(root, task, ds, algo, seed, prr, every=2000):
    out = root / "results" / "laptop" / task / f"ds{ds}" / algo / f"seed{seed}"
    out.mkdir(parents=True)
    pd.DataFrame({"interactions": [i * every for i in range(len(prr))], "prr": prr,
                  "cpu_time_s": [float(i) for i in range(len(prr))]}).to_csv(out / "log.csv", index=False)


def test_the_report_aggregates_each_column_and_names_the_tasks_a_method_skipped(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for seed in (0, 1, 2):
        for task in ("reacher", "hopper"):
            _run(tmp_path, task, 4, "ours", seed, [0.0, 0.5, 0.9 + 0.01 * seed])
            _run(tmp_path, task, 4, "bc", seed, [0.3 + 0.1 * seed], every=0)
        _run(tmp_path, "hopper", 4, "mgail", seed, [0.0, 0.1])
    _run(tmp_path, "reacher", 4, "gail", 0, [0.0, 0.2])  # one seed only: not aggregated
    aggregate.aggregate_report("laptop", tmp_path / "agg.md", tmp_path / "agg")
    text = (tmp_path / "agg.md").read_text()
    assert "## ds 4" in text and "## ds 25" not in text
    assert "| Ours | all | 0.91 [0.90, 0.92] |" in text
    assert "| MGAIL | hopper (not reacher) |" in text and "| GAIL |" not in text
    assert "| Ours | BC | reacher, hopper | 1.00 [1.00, 1.00] |" in text
    assert "| Ours | MGAIL | hopper |" in text
    first = [(tmp_path / f"agg.{ext}").read_bytes() for ext in ("png", "pdf")]
    aggregate.aggregate_report("laptop", tmp_path / "agg2.md", tmp_path / "agg")
    assert (tmp_path / "agg2.md").read_text() == text
    assert [(tmp_path / f"agg.{ext}").read_bytes() for ext in ("png", "pdf")] == first



def test_one_run_per_task_gives_the_point_as_its_interval():
    """The smoke preset has one seed: nothing to resample, so each interval is its point."""
    single = np.array([[0.2, 0.8]])
    assert metrics.stratified_interval(single, np.mean) == (0.5, pytest.approx(np.array([0.5, 0.5])))
    point, interval = metrics.improvement_interval(single, np.array([[0.1, 0.9]]))
    assert point == 0.5 and list(interval) == [0.5, 0.5]
