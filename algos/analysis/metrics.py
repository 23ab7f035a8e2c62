"""The numbers the reports compute from run logs: times and interactions to a PRR level, and the
statistics of aggregates (Agarwal et al., NeurIPS 2021: rliable's, on SciPy; ``algos.analysis.aggregate`` says
why). No torch and no plotting: the claims, tables, study and aggregates all read these."""

from __future__ import annotations

from collections import Counter

from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from scipy import stats

from algos.core.machine import NOT_RECORDED
from algos.core.settings import batch_sizes

REPS = 2000  # bootstrap replications
SEED = 0  # of the bootstraps' random generator


def time_to_expert(log: pd.DataFrame) -> tuple[float, str, float]:
    """CPU time at which PRR first reaches 1.0 (criterion a), else at its highest PRR (criterion b);
    evaluations after the start only (the one before any training has taken no time)."""
    log = log[log.interactions > 0]
    reached = log[log.prr >= 1.0]
    if not reached.empty:
        row = reached.iloc[0]
        return float(row.cpu_time_s), "a", float(row.prr)
    row = log.loc[log.prr.idxmax()]
    return float(row.cpu_time_s), "b", float(row.prr)


def mean_time_to_expert(logs: list[pd.DataFrame]) -> tuple[float, str, float]:
    """``time_to_expert`` over seeds: the mean CPU time, the criteria the seeds used ("a", "b" or
    "ab"), and the mean PRR at those times."""
    times = [time_to_expert(log) for log in logs]
    return (float(np.mean([t for t, _, _ in times])), "".join(sorted({c for _, c, _ in times})),
            float(np.mean([p for _, _, p in times])))


def cpu_time_kind(run_dirs: list[str]) -> str:
    """What the runs' ``cpu_time_s`` is: a single run's own, or a batch member's share (the batch's CPU
    time / K, from ``batch`` in its config.yaml, every stretch of a resumed run: ``batch_sizes``), which
    is not what one run alone costs."""
    sizes = {k for d in run_dirs for k in batch_sizes(yaml.safe_load((Path(d) / "config.yaml").read_text()))}
    shares = ", ".join(f"K={k}" for k in sorted(sizes - {1}))
    if not shares:
        return "single runs"
    return f"batch shares ({shares})" if 1 not in sizes else f"mixed: single runs, batch shares ({shares})"


def cpu_kinds(run_dirs: list[str]) -> str:
    """The kinds of CPU the runs trained on (``machines`` in their config.yaml, "A then B" for a run
    resumed on another), each with its number of runs: "AMD EPYC, AVX2 (2); not recorded (1)". CPU
    times compare only between runs of one kind."""
    counts = Counter(" then ".join(yaml.safe_load((Path(d) / "config.yaml").read_text()).get("machines")
                                   or [NOT_RECORDED]) for d in run_dirs)
    return "; ".join(f"{kind} ({n})" for kind, n in sorted(counts.items()))


def interactions_to(log: pd.DataFrame, level: float) -> float:
    """Interactions at the first evaluation with PRR >= ``level`` (after the start); inf if none."""
    hit = log[(log.prr >= level) & (log.interactions > 0)]
    return float(hit.interactions.iloc[0]) if not hit.empty else float("inf")


def median_ci(values: list[float]) -> tuple[float, float, float]:
    """Median and its 95% bootstrap interval (``stratified_interval``, one task); inf where a run never
    reached the level."""
    med = float(np.median(values))
    if len(values) < 2 or not np.isfinite(values).all():
        return med, med, med
    _, (low, high) = stratified_interval(np.asarray(values, dtype=float)[:, None], np.median)
    return med, float(low), float(high)


def iqm(scores: np.ndarray, axis=None) -> np.ndarray:
    """Interquartile mean (the mean of the middle 50%) of ``scores``, over all of it or along ``axis``."""
    return stats.trim_mean(scores, proportiontocut=0.25, axis=axis)


def _pooled(statistic):
    """A statistic of the runs x tasks matrix as SciPy's vectorised bootstrap calls it: one sample
    (runs) per task, each with the resamples on a leading axis; the runs of all tasks pooled."""
    return lambda *tasks, axis: statistic(np.concatenate(tasks, axis=axis), axis)


def stratified_interval(matrix: np.ndarray, statistic) -> tuple[float, np.ndarray]:
    """``statistic(values, axis)`` of all values of the runs x tasks ``matrix`` and its 95%
    percentile interval from a bootstrap that resamples the runs of each task on their own."""
    point = float(statistic(matrix.ravel(), None))
    if len(matrix) < 2 or (matrix == matrix[0]).all():  # one run per task, or all alike: nothing to resample
        return point, np.array([point, point])
    result = stats.bootstrap(tuple(matrix.T), _pooled(statistic), n_resamples=REPS, vectorized=True,
                             method="percentile", rng=np.random.default_rng(SEED))
    return point, np.array([result.confidence_interval.low, result.confidence_interval.high])


def improvement(x: list[np.ndarray], y: list[np.ndarray], axis=-1) -> np.ndarray:
    """P(X > Y): per task (``x[t]``, ``y[t]``: its runs of X and of Y), the Mann-Whitney U of X's runs
    against Y's over the number of pairs (ties count half), averaged over the tasks."""
    per_task = [stats.mannwhitneyu(a, b, alternative="greater", axis=axis).statistic / (a.shape[axis] * b.shape[axis])
                for a, b in zip(x, y)]
    return np.mean(per_task, axis=0)


def improvement_interval(mx: np.ndarray, my: np.ndarray) -> tuple[float, np.ndarray]:
    """``improvement`` of the runs x tasks matrices and its interval (each task's runs of each method
    resampled on their own)."""
    n = mx.shape[1]
    point = float(improvement(list(mx.T), list(my.T)))
    if min(len(mx), len(my)) < 2 or np.array_equal(mx, my):  # nothing to resample
        return point, np.array([point, point])
    result = stats.bootstrap((*mx.T, *my.T), lambda *c, axis: improvement(c[:n], c[n:], axis), n_resamples=REPS,
                             vectorized=True, method="percentile", rng=np.random.default_rng(SEED))
    return point, np.array([result.confidence_interval.low, result.confidence_interval.high])


