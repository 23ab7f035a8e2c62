"""The study preset: which changes to the paper's reading matter for Ours, and by how much.

A *variant* is a named set of ``--set KEY=VALUE`` changes to the preset's settings (the preset's
``study.variants``); its runs live in ``results/study/<task>/ds<N>/<algo>-<variant>/seed<K>/``, each
with its resolved ``config.yaml``. Phase 2 variants are a phase 1 variant plus the phase's changes,
named ``<variant>__<phase>`` (``obsnorm__long``).

The phases (the preset's ``study`` section):

1. every variant with Ours on the phase 1 task; Ours\\SSF and Ours\\int with the best candidate;
1b. a few variants on other tasks, so the verdict is not one task's alone;
2. the best candidates, ranked by the area under the mean PRR curve, with longer budgets or wider nets.

Phase 2 and the ablations need phase 1's ranking: until every phase 1 candidate's runs are finished,
``planned_runs`` lists phase 1 (and 1b) only, and running the workflow's ``study`` target again after
phase 1 schedules the rest.
"""

from __future__ import annotations

import shlex
import textwrap
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from algos.config import DISPLAY_NAMES, ConfigError
from algos.io import PARTIAL_LOG
from algos.metrics import interactions_to

ROOT = Path("results") / "study"
PHASE_SEP = "__"


@dataclass(frozen=True)
class StudyRun:
    """One run of the study: ``algo`` with ``variant``'s changes on ``task`` with ``ds`` trajectories."""

    phase: str
    task: str
    ds: int
    algo: str
    variant: str
    seed: int

    @property
    def out(self) -> Path:
        return ROOT / self.task / f"ds{self.ds}" / f"{self.algo}-{self.variant}" / f"seed{self.seed}"


def variant_changes(study: dict, variant: str) -> list[str]:
    """The ``--set`` changes of ``variant`` (a phase 2 name adds its phase's changes to its base)."""
    base, _, phase = variant.partition(PHASE_SEP)
    if base not in study["variants"]:
        raise ConfigError(f"study variant {base!r} is not in the preset's study.variants: "
                          f"{', '.join(study['variants'])}")
    changes = list(study["variants"][base]["set"])
    if phase:
        if phase not in study["phase2"]:
            raise ConfigError(f"study variant {variant!r}: no phase2 entry {phase!r}; known: "
                              f"{', '.join(study['phase2'])}")
        changes += study["phase2"][phase]["set"]
    return changes


def variant_label(study: dict, variant: str) -> str:
    base, _, phase = variant.partition(PHASE_SEP)
    label = study["variants"][base]["label"]
    return f"{label}, phase 2 {phase}" if phase else label


def demos_path(preset: dict, task: str, variant: str) -> str:
    """The expert dataset ``variant``'s runs on ``task`` read (its changes may set common.demos)."""
    from algos.io import dataset_file

    mode = preset["common"]["demos"]
    for change in variant_changes(preset["study"], variant):
        key, _, value = change.partition("=")
        if key == "common.demos":
            mode = value
    return str(dataset_file(Path(preset["experts_root"]) / task, mode))


def set_flags(study: dict, variant: str) -> str:
    """The command line's ``--set`` flags of ``variant``, quoted for a shell."""
    return " ".join(f"--set {shlex.quote(change)}" for change in variant_changes(study, variant))


def is_finished(run: StudyRun) -> bool:
    """Whether ``run`` ran to its budget (its log.csv is written only then)."""
    return (run.out / "log.csv").is_file()


def read_log(run: StudyRun) -> pd.DataFrame | None:
    """The finished run's log.csv; None while it is unfinished."""
    return pd.read_csv(run.out / "log.csv") if is_finished(run) else None


def read_partial_log(run: StudyRun) -> pd.DataFrame | None:
    """An unfinished run's committed evaluations so far (``partial_log.csv``); None for a finished run."""
    path = run.out / PARTIAL_LOG
    return pd.read_csv(path) if path.is_file() and not is_finished(run) else None


def _run_config(run: StudyRun) -> dict:
    path = run.out / "config.yaml"
    return yaml.safe_load(path.read_text()) if path.is_file() else {}


def budget(run: StudyRun) -> int | None:
    """The interactions ``run`` trains for (its config.yaml's ``dpig.max_interactions``)."""
    value = (_run_config(run).get("dpig") or {}).get("max_interactions")
    return int(value) if value is not None else None


def batch_size(run: StudyRun) -> int:
    """How many runs trained in the process of ``run`` (its config.yaml's ``batch``; 1 without one)."""
    return int((_run_config(run).get("batch") or {}).get("size", 1))


def area_under_prr(log: pd.DataFrame) -> float:
    """The mean PRR over the run's interactions: the trapezoid area under its PRR curve / its span."""
    x, y = log.interactions.to_numpy(float), log.prr.to_numpy(float)
    return float(np.sum((y[1:] + y[:-1]) * np.diff(x)) / 2 / (x[-1] - x[0])) if x[-1] > x[0] else float(y[-1])


def phase1_runs(preset: dict) -> list[StudyRun]:
    s, seeds = preset["study"], preset["seeds"]
    p1, p1b = s["phase1"], s["phase1b"]
    ds = {t: preset["ds"][t][0] for t in preset["ds"]}
    runs = [StudyRun("1", p1["task"], ds[p1["task"]], p1["algo"], v, k) for v in p1["variants"] for k in seeds]
    runs += [StudyRun("1b", t, ds[t], p1b["algo"], v, k) for t in p1b["tasks"] for v in p1b["variants"]
             for k in seeds]
    if "bc" in preset["algos"]:  # BC's level on every task, as the figure's reference line
        runs += [StudyRun("bc", t, ds[t], "bc", "paper", k) for t in [p1["task"], *p1b["tasks"]] for k in seeds]
    return runs


def ranking(preset: dict) -> list[tuple[str, float]] | None:
    """Phase 1's candidates, best first, by the mean over seeds of the area under the PRR curve; None
    while any of their runs is unfinished."""
    s, seeds = preset["study"], preset["seeds"]
    p1 = s["phase1"]
    ds = preset["ds"][p1["task"]][0]
    scores = {}
    for variant in p1["variants"]:
        logs = [read_log(StudyRun("1", p1["task"], ds, p1["algo"], variant, k)) for k in seeds]
        if any(log is None for log in logs):
            if variant in p1["candidates"] or variant in _also_if_better(s):
                return None
            continue
        scores[variant] = float(np.mean([area_under_prr(log) for log in logs]))
    return sorted(scores.items(), key=lambda item: -item[1])


def _also_if_better(study: dict) -> set[str]:
    return {p["also_if_better"] for p in study["phase2"].values() if "also_if_better" in p}


def later_runs(preset: dict, ranked: list[tuple[str, float]]) -> list[StudyRun]:
    """The ablations and phase 2 runs that phase 1's ranking selects."""
    s, seeds = preset["study"], preset["seeds"]
    p1 = s["phase1"]
    task, ds = p1["task"], preset["ds"][p1["task"]][0]
    score = dict(ranked)
    candidates = [v for v, _ in ranked if v in p1["candidates"]]
    best = candidates[0]
    runs = [StudyRun("ablation", task, ds, algo, best, k) for algo in p1["ablations"] for k in seeds]
    for phase, spec in s["phase2"].items():
        chosen = candidates[:spec["best"]]
        extra = spec.get("also_if_better")
        if extra and score.get(extra, -np.inf) > score[best]:
            chosen.append(extra)
        runs += [StudyRun(f"2 {phase}", task, ds, p1["algo"], f"{v}{PHASE_SEP}{phase}", k)
                 for v in chosen for k in seeds]
    return runs


def planned_runs(preset: dict) -> list[StudyRun]:
    """Every run the study asks for now: phase 1 and 1b, and once phase 1 is finished, the rest."""
    ranked = ranking(preset)
    return phase1_runs(preset) + (later_runs(preset, ranked) if ranked else [])


def batches(runs: list[StudyRun], batched_algos: tuple[str, ...] = ("ours", "ours_nossf", "ours_int"),
            ) -> list[list[StudyRun]]:
    """The study's batch jobs (``batch: cell``): a (task, ds, algo, variant)'s seeds trained in one
    process. A job lists the seeds whose log.csv is missing, or all of them when none is, so that a
    job never names (and Snakemake never deletes) a finished run while training the others."""
    groups: dict[tuple, list[StudyRun]] = {}
    for run in runs:
        if run.algo in batched_algos:
            groups.setdefault((run.task, run.ds, run.algo, run.variant), []).append(run)
    jobs = []
    for members in groups.values():
        missing = [run for run in members if not is_finished(run)]
        jobs.append(missing or members)
    return jobs


# -- the report --------------------------------------------------------------------------------------

def summary(preset: dict) -> pd.DataFrame:
    """One row per (phase, task, algo, variant) with finished or partial runs: what changed and what it
    gave; ``finished`` counts the runs that ran to their budget (the others are partial)."""

    s = preset["study"]
    groups: dict[tuple, list[tuple[StudyRun, pd.DataFrame]]] = {}
    for run, log in logged_runs(preset):
        groups.setdefault((run.phase, run.task, run.ds, run.algo, run.variant), []).append((run, log))
    rows = []
    for (phase, task, ds, algo, variant), members in groups.items():
        logs = [log for _, log in members]
        finished = sum(is_finished(run) for run, _ in members)
        final = np.array([log.prr.iloc[-1] for log in logs])
        no_interactions = all((log.interactions == 0).all() for log in logs)  # BC
        to = {lv: [np.nan if no_interactions else interactions_to(log, lv) for log in logs] for lv in (0.5, 0.9)}
        last = pd.DataFrame([log.iloc[-1] for log in logs])
        rows.append({
            "phase": phase, "task": task, "ds": ds, "method": DISPLAY_NAMES[algo], "variant": variant,
            "what changed": variant_label(s, variant) + (
                " [" + ", ".join(variant_changes(s, variant)) + "]" if variant_changes(s, variant) else ""),
            "n": len(logs), "finished": finished,
            "interactions": int(max(log.interactions.iloc[-1] for log in logs)),
            "final PRR": final.mean(), "min": final.min(), "max": final.max(),
            "best PRR": float(max(log.prr.max() for log in logs)),
            "AUC": float(np.mean([area_under_prr(log) for log in logs])),
            "to PRR 0.5": float(np.median(to[0.5])), "reached 0.5": int(np.isfinite(to[0.5]).sum()),
            "to PRR 0.9": float(np.median(to[0.9])), "reached 0.9": int(np.isfinite(to[0.9]).sum()),
            "R loss": _mean(last, "reward_loss"), "V loss": _mean(last, "screening_loss"),
            "mean v": _mean(last, "v_mean"), "CPU s": float(last.cpu_time_s.mean()),
            "batch K": ",".join(sorted({str(batch_size(run)) for run, _ in members})),
            "runs": " ".join(str(run.out) for run, _ in members),
        })
    return pd.DataFrame(rows)


def logged_runs(preset: dict) -> list[tuple[StudyRun, pd.DataFrame]]:
    """The planned runs with a log, finished or partial, and that log."""
    logged = []
    for run in planned_runs(preset):
        log = read_log(run) if is_finished(run) else read_partial_log(run)
        if log is not None:
            logged.append((run, log))
    return logged


def _still_to_run(run: StudyRun) -> str:
    partial = read_partial_log(run)
    line = f"- `{run.out}` (phase {run.phase})"
    if partial is None:
        return line
    done, total = int(partial.interactions.iloc[-1]), budget(run)
    of = f"{total:,}" if total is not None else "its budget's"
    return line + (f": partial, evaluated to {done:,} of {of} interactions (`{PARTIAL_LOG}`); it "
                   "continues from its checkpoint where one is kept, else from the start")


def _mean(last: pd.DataFrame, column: str) -> float:
    return float(last[column].mean()) if column in last else float("nan")


def _fmt(value) -> str:
    if isinstance(value, float):
        if np.isnan(value):
            return "-"
        if np.isinf(value):
            return "never"
        return f"{value:,.0f}" if abs(value) >= 1000 else f"{value:.3f}"
    return str(value)


def markdown(preset: dict, table: pd.DataFrame) -> str:
    """``study.md``: the summary table, the ranking, and what is still to run."""
    s = preset["study"]
    ranked = ranking(preset)
    planned = planned_runs(preset)
    missing = [run for run in planned if not is_finished(run)]
    cols = [c for c in table.columns if c != "runs"]
    lines = ["# The study: what matters for Ours", "",
             "Generated by `snakemake study --config preset=study` from the runs' `log.csv` (or "
             "`partial_log.csv`); do not edit by hand. Each row is a variant with its seeds (`n`); "
             "`final PRR` is the mean (min, max) of the runs' last evaluations; `best PRR` the highest "
             "evaluation of any seed; `AUC` the mean PRR over the run (trapezoid area under the curve / "
             "interactions); `to PRR x` the median interactions to the first evaluation at or above x "
             "(`never` if most seeds did not reach it; `reached x` counts those that did); `finished` "
             "counts the runs that ran to their budget, the others are partial (their evaluations so far, "
             "listed under *Still to run*); `R loss`, `V loss` (-K_r, -K_v, Eq. 9-10) and `mean v` (the "
             "SSF weight) are the last evaluation's means over seeds; `CPU s` the training CPU time of a "
             "run: for runs trained K at a time in one process (`batch K`), its share, the batch's time / "
             "K. Variants marked *beyond the paper* change the method itself.", "",
             "Settings shared by every run (the preset's deviations from the paper):", ""]
    lines += [f"- {d}" for d in preset["deviations"]]
    lines += ["", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(_fmt(row[c]) for c in cols) + " |" for _, row in table.iterrows()]
    lines += ["", "## Phase 1 ranking", ""]
    if ranked:
        lines += [f"{i + 1}. `{v}` ({s['variants'][v]['label']}): AUC {score:.3f}"
                  + ("" if v in s["phase1"]["candidates"] else " (not a candidate: beyond the paper)")
                  for i, (v, score) in enumerate(ranked)]
    else:
        lines.append("Not yet: phase 1 has unfinished runs, so the ablations and phase 2 are not scheduled.")
    lines += ["", "## Still to run", ""]
    lines += [_still_to_run(run) for run in missing] or ["Nothing: every planned run is finished."]
    lines += ["", "Run directories per row:", ""]
    lines += [f"- {row['method']} `{row['variant']}` on {row['task']}: {row['runs']}" for _, row in table.iterrows()]
    return "\n".join(lines) + "\n"


def write_report(preset: dict, out_md: Path, out_csv: Path, figure_stem: Path) -> None:
    from algos.io import atomic_write_text

    table = summary(preset)
    atomic_write_text(out_csv, table.to_csv(index=False))
    atomic_write_text(out_md, markdown(preset, table))
    figure(preset, figure_stem)


def figure(preset: dict, out_stem: Path) -> None:
    """PRR against interactions per variant (mean, min-max band), BC and the expert as lines; the
    phase 1 task's phases in the top row, a panel per phase 1b task below."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from algos.reports import save_figure, seed_stats

    s = preset["study"]
    runs = logged_runs(preset)
    p1 = s["phase1"]
    panels = [(p1["task"], ("1",), "phase 1"), (p1["task"], ("ablation", "2 long", "2 wide"), "ablations, phase 2")]
    panels += [(t, ("1b",), "phase 1b") for t in s["phase1b"]["tasks"]]
    fig, axes = plt.subplots(2, max(2, len(panels) - 2), figsize=(6.2 * max(2, len(panels) - 2), 8), squeeze=False)
    cells = [axes[0][0], axes[0][1]] + [axes[1][i] for i in range(len(panels) - 2)]
    for ax in axes.flat:
        if ax not in cells:
            ax.axis("off")
    colors = plt.get_cmap("tab10")
    for ax, (task, phases, title) in zip(cells, panels):
        chosen = [(r, log) for r, log in runs if r.task == task and r.phase in phases]
        keys = sorted({(r.algo, r.variant) for r, _ in chosen}, key=lambda k: (k[0] != "ours", k))
        for i, (algo, variant) in enumerate(keys):  # a panel's curves in distinct colours
            frame = pd.concat([log.assign(seed=r.seed) for r, log in chosen if (r.algo, r.variant) == (algo, variant)])
            stats = seed_stats(frame[frame.interactions > 0])
            partial = sum(not is_finished(r) for r, _ in chosen if (r.algo, r.variant) == (algo, variant))
            label = f"{DISPLAY_NAMES[algo]} {variant} (n={frame.seed.nunique()}" + (
                f", {partial} partial)" if partial else ")")
            ax.plot(stats.index, stats["mean"], color=colors(i % 10), label=label)
            ax.fill_between(stats.index, stats["min"], stats["max"], color=colors(i % 10), alpha=0.15)
        bc = [log.prr.iloc[-1] for r, log in runs if r.task == task and r.algo == "bc"]
        if bc:
            ax.axhline(float(np.mean(bc)), color="tab:gray", ls="--", label=f"BC (n={len(bc)})")
        ax.axhline(1.0, color="black", lw=0.5, ls=":", label="expert (PRR 1)")
        ax.set_title(f"{task}, ds = {preset['ds'][task][0]}: {title}", fontsize=9)
        ax.set_xlabel("interactions")
        ax.set_ylabel("PRR")
        if len(ax.lines) > 1:
            ax.legend(fontsize=6)
        else:
            ax.text(0.5, 0.5, "no finished runs yet", ha="center", transform=ax.transAxes, color="gray")
    fig.suptitle("The study: PRR of Ours per variant (line: mean over seeds; band: min to max)", fontsize=10)
    caption = ("Variants: " + "; ".join(f"{v} = {spec['label']}" for v, spec in s["variants"].items())
               + f". Preset {preset['name']}; deviations from the paper: " + "; ".join(preset["deviations"]))
    fig.text(0.01, -0.01, "\n".join(textwrap.wrap(caption, 190)), fontsize=7, va="top")
    fig.tight_layout()
    save_figure(fig, out_stem)
