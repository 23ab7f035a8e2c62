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
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from algos.core.errors import ConfigError
from algos.core.files import PARTIAL_LOG, dataset_file, preset_run_dir
from algos.core.registry import METHODS
from algos.core.settings import batch_sizes

ROOT = Path("results") / "study"
PHASE_SEP = "__"


def variant_algo(algo: str, variant: str) -> str:
    """The ``<algo>`` of the run directories of ``algo`` with ``variant``'s changes: ``<algo>-<variant>``."""
    return f"{algo}-{variant}"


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
        return preset_run_dir(ROOT, self.task, self.ds, variant_algo(self.algo, self.variant), self.seed)

    @property
    def out_template(self) -> str:
        """The ``--out`` template of a batch job of this run's cell and variant: its runs' directories,
        naming ``{algo}`` and ``{seed}`` (filled in per run by ``algos run``)."""
        return str(preset_run_dir(ROOT, self.task, self.ds, variant_algo("{algo}", self.variant), "{seed}"))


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


def batch_size(run: StudyRun) -> str:
    """How many runs trained in the process of ``run`` (its config.yaml's ``batch``; 1 without one), each
    process of a resumed run's: "3 then 1"."""
    return " then ".join(map(str, batch_sizes(_run_config(run))))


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
    if "precision" in s:  # the bfloat16 check (algos.analysis.precision): its variant beside its base
        pr = s["precision"]
        runs += [StudyRun("precision", t, ds[t], pr["algo"], pr["variant"], k) for t in pr["tasks"] for k in seeds]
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


def batches(runs: list[StudyRun]) -> list[list[StudyRun]]:
    """The study's batch jobs (``batch: cell``): a (task, ds, algo, variant)'s seeds trained in one
    process. A job lists the seeds whose log.csv is missing, or all of them when none is, so that a
    job never names (and Snakemake never deletes) a finished run while training the others."""
    groups: dict[tuple, list[StudyRun]] = {}
    for run in runs:
        if METHODS[run.algo].batched:
            groups.setdefault((run.task, run.ds, run.algo, run.variant), []).append(run)
    jobs = []
    for members in groups.values():
        missing = [run for run in members if not is_finished(run)]
        jobs.append(missing or members)
    return jobs
