"""Aggregates across tasks, the statistics Agarwal et al. (NeurIPS 2021) recommend.

For each method of a preset with more than one task, over all its tasks and seeds at one dataset
column (the i-th ds of every task: ds 4 with Humanoid's 80, or ds 25 with Humanoid's 240):

- the interquartile mean (IQM), median and mean of the final PRR, with 95% stratified bootstrap
  intervals (runs resampled within each task);
- the IQM of PRR against interactions (the aggregate sample-efficiency curve) with its interval;
- the performance profile of the final PRR: the fraction of runs above each PRR level tau;
- the probability of improvement of Ours over each other method, and of DAC over Ours.

The statistics are those of google-research's ``rliable``, computed with SciPy: its last release
(1.2.0) needs ``arch`` < 8, which does not import beside pandas 3 (the project's pin), and arch 8
changed the argument rliable seeds it with. A stratified bootstrap is ``scipy.stats.bootstrap`` with
one sample per task (each resampled on its own); the IQM is ``scipy.stats.trim_mean`` (25% cut at
each end, rliable's ``aggregate_iqm``); the probability of improvement is the Mann-Whitney U statistic
over the product of the run counts, averaged over tasks (rliable's ``probability_of_improvement``).

A method that did not run every task of the preset with every seed is aggregated over the tasks it
did run with every seed, and the report names them. Bootstraps use a fixed seed, so the same runs
give the same bytes.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from algos.analysis.metrics import REPS, SEED, improvement_interval, iqm, stratified_interval
from algos.core.config import load_preset
from algos.core.files import atomic_write_text

CURVE_POINTS = 25  # interactions at which the sample-efficiency curve is evaluated (log-spaced)
TAUS = np.linspace(-0.25, 1.25, 61)  # PRR levels of the performance profile
METRICS = ("IQM", "median", "mean")


METRIC_FUNCTIONS = (iqm, np.median, np.mean)


def _intervals(matrices: list[np.ndarray], statistic) -> tuple[np.ndarray, np.ndarray]:
    """``stratified_interval`` of each matrix: the points and the (2, len) intervals."""
    found = [stratified_interval(m, statistic) for m in matrices]
    return np.array([p for p, _ in found]), np.stack([i for _, i in found], axis=1)


class Scores(NamedTuple):
    """One method's runs at one dataset column."""

    tasks: list[str]  # the columns of ``final``
    final: np.ndarray  # (runs, tasks): each run's final PRR
    curves: np.ndarray | None  # (runs, tasks, CURVE_POINTS) PRR at the curve's points; None for BC
    left_out: list[str]  # tasks of the preset the method did not run with every seed


def curve_points(runs: pd.DataFrame) -> np.ndarray:
    """Log-spaced interactions from the first evaluation after 0 to the largest budget of ``runs``."""
    online = runs[runs.interactions > 0].interactions
    return np.geomspace(online.min(), online.max(), CURVE_POINTS)


def _curve(log: pd.DataFrame, points: np.ndarray) -> np.ndarray:
    """A run's PRR at ``points``: interpolated between its evaluations, its last one held after its
    budget (a run stops where its preset's budget says, not where its task's curve would end)."""
    return np.interp(points, log.interactions, log.prr)


def method_scores(runs: pd.DataFrame, tasks: list[str], seeds: list[int], points: np.ndarray) -> Scores:
    """``runs`` of one method at one dataset column (``load_runs``' frame): the tasks it ran with every
    seed in ``seeds``."""
    kept = [t for t in tasks if set(runs[runs.task == t].seed) >= set(seeds)]
    logs = {(t, s): g.sort_values("interactions") for (t, s), g in runs.groupby(["task", "seed"])}
    final = np.array([[logs[t, s].prr.iloc[-1] for t in kept] for s in seeds])
    offline = (runs.interactions == 0).all()
    curves = None if offline else np.array([[_curve(logs[t, s], points) for t in kept] for s in seeds])
    return Scores(kept, final, curves, [t for t in tasks if t not in kept])


class Aggregate(NamedTuple):
    """Every aggregate of one dataset column of a preset."""

    column: str  # e.g. "ds 4 (humanoid 80)"
    scores: dict[str, Scores]  # by method
    final: dict[str, tuple[np.ndarray, np.ndarray]]  # method -> (IQM, median, mean), (2, 3) interval
    points: np.ndarray
    curve: dict[str, tuple[np.ndarray, np.ndarray]]  # method -> IQM at points, (2, points) interval
    profile: dict[str, tuple[np.ndarray, np.ndarray]]  # method -> fraction above TAUS, (2, taus) interval
    improvement: dict[str, tuple[float, np.ndarray, list[str]]]  # "X,Y" -> P(X > Y), interval, tasks


def aggregate_column(preset: str, column: int, runs: pd.DataFrame) -> Aggregate | None:
    """The aggregates of ``preset``'s ``column``-th dataset size of every task, from its finished
    ``runs`` (``load_runs``' frame); None where no method has a task with every seed."""
    cfg = load_preset(preset)
    tasks = [t for t in cfg["tasks"] if column < len(cfg["ds"][t])]
    ds = {t: cfg["ds"][t][column] for t in tasks}
    runs = runs[runs.apply(lambda r: r.task in ds and r.ds == ds[r.task], axis=1)] if len(runs) else runs
    if runs.empty or not (runs.interactions > 0).any():
        return None
    points = curve_points(runs)
    scores = {}
    for algo in cfg["algos"]:
        s = method_scores(runs[runs.algo == algo], tasks, cfg["seeds"], points)
        if s.tasks:
            scores[algo] = s
    if not scores:
        return None
    final = {}
    for a, s in scores.items():
        found = [stratified_interval(s.final, f) for f in METRIC_FUNCTIONS]
        final[a] = (np.array([p for p, _ in found]), np.stack([i for _, i in found], axis=1))
    curve = {a: _intervals([s.curves[:, :, i] for i in range(len(points))], iqm)
             for a, s in scores.items() if s.curves is not None}
    profile = {a: _intervals([(s.final > tau).astype(float) for tau in TAUS], np.mean) for a, s in scores.items()}
    better = {}
    pairs = [("ours", other) for other in scores if other != "ours"] + [("dac", "ours")] * ("dac" in scores)
    for x, y in pairs:
        if x not in scores or y not in scores:
            continue
        both = [t for t in scores[x].tasks if t in scores[y].tasks]
        if both:
            mx, my = (s.final[:, [s.tasks.index(t) for t in both]] for s in (scores[x], scores[y]))
            better[f"{x},{y}"] = (*improvement_interval(mx, my), both)
    label = f"ds {ds[tasks[0]]}" + "".join(f" ({t} {ds[t]})" for t in tasks if ds[t] != ds[tasks[0]])
    return Aggregate(label, scores, final, points, curve, profile, better)


def aggregates(preset: str) -> list[Aggregate]:
    """One ``Aggregate`` per dataset column of ``preset`` that has runs."""
    from algos.analysis.runs import load_runs

    cfg = load_preset(preset)
    runs = load_runs(preset)
    found = (aggregate_column(preset, i, runs) for i in range(max(len(v) for v in cfg["ds"].values())))
    return [a for a in found if a is not None]


def _interval(value: float, interval) -> str:
    return f"{value:.2f} [{interval[0]:.2f}, {interval[1]:.2f}]"


def markdown(preset: str, found: list[Aggregate]) -> str:
    """``aggregate.md``: the tables of every dataset column."""
    from algos.analysis.runs import method_label

    cfg = load_preset(preset)
    out = [f"# Aggregates across tasks ({preset} preset)", "",
           f"Generated by `snakemake aggregate --config preset={preset}` from the runs' `log.csv`, with the "
           "statistics of `rliable` (Agarwal et al., NeurIPS 2021) computed by SciPy (`algos/analysis/aggregate.py` "
           "says why); do not edit by hand. Over all tasks and seeds of "
           f"the preset at one dataset column ({len(cfg['seeds'])} seeds x {len(cfg['tasks'])} tasks "
           f"where a method ran them all): 95% stratified bootstrap intervals ({REPS} replications, seed "
           f"{SEED}; runs resampled within each task). PRR of the final evaluation of each run (BC: its "
           "kept policy). The sample-efficiency curve holds a run's last PRR after its budget ends. "
           "The paper reports none of these; the Claims still decide each claim per task.", ""]
    for agg in found:
        out += [f"## {agg.column}", "", "### Final PRR: IQM, median and mean", "",
                "| method | tasks | IQM | median | mean |", "|---|---|---|---|---|"]
        for algo, (point, interval) in agg.final.items():
            s = agg.scores[algo]
            tasks = "all" if not s.left_out else ", ".join(s.tasks) + f" (not {', '.join(s.left_out)})"
            out.append(f"| {method_label(algo)} | {tasks} | "
                       + " | ".join(_interval(point[i], interval[:, i]) for i in range(len(METRICS))) + " |")
        out += ["", "### Probability of improvement, P(X > Y) over the tasks both ran", "",
                "| X | Y | tasks | P(X > Y) |", "|---|---|---|---|"]
        for pair, (p, interval, tasks) in agg.improvement.items():
            x, y = pair.split(",")
            out.append(f"| {method_label(x)} | {method_label(y)} | {', '.join(tasks)} | {_interval(p, interval)} |")
        out += ["", "### IQM of PRR against interactions", "",
                "| method | " + " | ".join(f"{x:,.0f}" for x in agg.points[::6]) + " |",
                "|---|" + "---|" * len(agg.points[::6])]
        for algo, (point, _) in agg.curve.items():
            out.append(f"| {method_label(algo)} | " + " | ".join(f"{v:.2f}" for v in point[::6]) + " |")
        out += ["", f"Every {CURVE_POINTS // 4}th of the curve's {CURVE_POINTS} points; the figure draws all "
                "of them with their intervals.", ""]
    if not found:
        out.append("(no finished runs to aggregate)")
    return "\n".join(out) + "\n"


def draw(preset: str, found: list[Aggregate], out_stem: Path) -> None:
    """One row per dataset column: the final PRR's IQM, median and mean with intervals; the IQM curve;
    the performance profile; the probability of improvement."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from algos.analysis.figures import COLORS, finish_figure, preset_caption
    from algos.analysis.runs import method_label

    rows = max(1, len(found))
    fig = plt.figure(figsize=(18, 3.6 * rows))
    grid = fig.add_gridspec(rows, 6)
    for r, agg in enumerate(found):
        algos = list(agg.final)
        for i, name in enumerate(METRICS):
            ax = fig.add_subplot(grid[r, i])
            for y, algo in enumerate(algos):
                point, interval = agg.final[algo]
                ax.barh(y, interval[1, i] - interval[0, i], left=interval[0, i], height=0.6,
                        color=COLORS[algo], alpha=0.75)
                ax.vlines(point[i], y - 0.3, y + 0.3, color="black", lw=1.2)
            ax.set_yticks(range(len(algos)), [method_label(a) for a in algos] if i == 0 else [], fontsize=7)
            ax.set_title(f"{agg.column}: {name} of final PRR", fontsize=9)
            ax.set_xlabel("PRR")
        ax = fig.add_subplot(grid[r, 3])
        for algo, (point, interval) in agg.curve.items():
            ax.plot(agg.points, point, color=COLORS[algo], marker="o", ms=2, label=method_label(algo))
            ax.fill_between(agg.points, interval[0], interval[1], color=COLORS[algo], alpha=0.2)
        ax.set_xscale("log")
        ax.set_xlabel("interactions")
        ax.set_ylabel("IQM of PRR")
        ax.set_title("IQM of PRR against interactions", fontsize=9)
        ax.legend(fontsize=6)
        ax = fig.add_subplot(grid[r, 4])
        for algo, (point, interval) in agg.profile.items():
            ax.plot(TAUS, point, color=COLORS[algo], label=method_label(algo))
            ax.fill_between(TAUS, interval[0], interval[1], color=COLORS[algo], alpha=0.15)
        ax.set_xlabel("PRR level tau")
        ax.set_ylabel("fraction of runs above tau")
        ax.set_title("performance profile of final PRR", fontsize=9)
        ax.legend(fontsize=6)
        ax = fig.add_subplot(grid[r, 5])
        pairs = list(agg.improvement)
        for y, pair in enumerate(pairs):
            p, interval, _ = agg.improvement[pair]
            ax.barh(y, interval[1] - interval[0], left=interval[0], height=0.6, color=COLORS[pair.split(",")[1]],
                    alpha=0.75)
            ax.vlines(p, y - 0.3, y + 0.3, color="black", lw=1.2)
        ax.axvline(0.5, color="gray", ls=":", lw=0.8)
        ax.set_yticks(range(len(pairs)), [" > ".join(method_label(a) for a in p.split(",")) for p in pairs],
                      fontsize=6)
        ax.set_xlim(0, 1)
        ax.set_title("probability of improvement", fontsize=9)
        ax.set_xlabel("P(X > Y)")
    caption = (f"Aggregates over tasks and seeds (rliable's statistics; 95% stratified bootstrap intervals, {REPS} "
               f"replications). {preset_caption(load_preset(preset))}")
    finish_figure(fig, caption, out_stem, 220)


def aggregate_report(preset: str, out: Path, figure: Path) -> None:
    """``aggregate.md`` (at ``out``) and the aggregate figure (``figure`` .png and .pdf) of ``preset``
    (more than one task)."""
    if len(load_preset(preset)["tasks"]) < 2:
        raise ValueError(f"preset {preset!r} has one task: nothing to aggregate across tasks")
    found = aggregates(preset)
    atomic_write_text(out, markdown(preset, found))
    draw(preset, found, figure)
