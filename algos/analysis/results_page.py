"""``docs/results.md``: what the committed runs show, preset by preset, generated from the reports the
workflow commits (each preset's ``final.csv`` and ``interactions.csv``, the study's ``study.csv``), from
the grids' run logs (training CPU) and from the single runs under ``results/notes/``. Nothing in it is
typed by hand; a test renders it again and compares it with the committed file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from algos.analysis.runs import load_runs, method_label
from algos.core.config import load_preset, report_paths
from algos.core.files import PARTIAL_LOG, atomic_write_text
from algos.core.settings import batch_sizes

GRIDS = ("six_tasks", "laptop", "dac")  # the presets whose grids are committed, most complete first
NOTES = Path("results") / "notes"


AVERAGED_LABEL = ", averaged policy (beyond the paper)"


def _header(methods: list[str]) -> list[str]:
    short = [m.replace(AVERAGED_LABEL, " (avg.)") for m in methods]
    return ["| task | ds | " + " | ".join(short) + " |", "|---|---|" + "---|" * len(methods)]


def _cell(mean: float, low: float, high: float) -> str:
    return f"{mean:.2f} ({low:.2f} to {high:.2f})"


def _status(preset: str) -> str:
    from algos.analysis.reports import run_status  # reads the run directories, not the CSVs

    status = run_status(preset)
    seeds = len(load_preset(preset)["seeds"])
    left = seeds - status.finished
    todo, stopped = int(left[status.stopped == "-"].sum()), int(left[status.stopped != "-"].sum())
    partial = int(((status.partial != "-") & (status.stopped == "-")).sum())
    text = f"{int(status.finished.sum())} runs finished"
    if todo:
        text += f", {todo} still to finish ({partial} cell{'s' if partial != 1 else ''} with partial logs)"
    if stopped:
        text += f", {stopped} stopped before their budget (why: the tables' *The grid's runs*)"
    return text if todo or stopped else text + ", the grid complete"


def final_prr_table(final: pd.DataFrame) -> list[str]:
    """Rows (task, ds) x columns (method): final PRR, mean over seeds (min to max), from ``final.csv``."""
    methods = list(dict.fromkeys(final.method if "method" in final else final.algo))
    label = final.method if "method" in final else final.algo
    lines = _header(methods)
    for (task, ds), cell in final.assign(label=label).groupby(["task", "ds"], sort=False):
        by = {row.label: f"{_cell(row.final_prr, row.min, row.max)} n={row.n}" for row in cell.itertuples()}
        lines.append(f"| {task} | {ds} | " + " | ".join(by.get(m, "-") for m in methods) + " |")
    return lines


def reach_cell(median: float, reached: int, n: int) -> str:
    """Interactions to a level as the reports compute it: the median over all ``n`` seeds, a seed that
    never reached the level counted as never (so the median is "not reached" unless most seeds did),
    and how many seeds reached it."""
    return f"{median:,.0f} ({reached}/{n})" if np.isfinite(median) else f"not reached ({reached}/{n})"


def reach_table(inter: pd.DataFrame) -> list[str]:
    """Interactions to PRR 0.9 (median over seeds; how many seeds reached it), online methods only."""
    if inter.empty:
        return ["No online method has a finished run yet."]
    label = inter.method if "method" in inter else inter.algo
    methods = list(dict.fromkeys(label))
    lines = _header(methods)
    for (task, ds), cell in inter.assign(label=label).groupby(["task", "ds"], sort=False):
        by = {}
        for row in cell.itertuples():
            reached, n, to = int(row.reached_0_9), int(row.n), float(row.to_0_9)
            by[row.label] = reach_cell(to, reached, n)
        lines.append(f"| {task} | {ds} | " + " | ".join(by.get(m, "-") for m in methods) + " |")
    return lines


def training_cpu(preset: str) -> pd.DataFrame:
    """One row per finished run of the preset's grid (``load_runs``): its batch sizes ("5 then 1" for a
    run resumed in another batch: ``batch_sizes``), interactions and training CPU seconds (the last
    ``cpu_time_s`` of its ``log.csv``: evaluation excluded; a batch member's is its share of the batch's)."""
    last = load_runs(preset).groupby("run_dir", sort=False).tail(1)
    batch = [" then ".join(map(str, batch_sizes(yaml.safe_load((Path(run) / "config.yaml").read_text()))))
             for run in last.run_dir]
    return pd.DataFrame({"task": last.task, "ds": last.ds, "method": [method_label(a) for a in last.algo],
                         "batch": batch, "interactions": last.interactions.astype(int),
                         "cpu_s": last.cpu_time_s.astype(float)})


def cpu_table(preset: str) -> list[str]:
    """Training CPU per finished run, mean over its seeds (min to max), the most interactions a seed
    trained for, and CPU ms per interaction (the mean of the seeds')."""
    runs = training_cpu(preset)
    if runs.empty:
        return ["No run has finished yet."]
    lines = ["| task | ds | method | runs | batch | interactions | CPU s per run | ms per interaction |",
             "|---|---|---|---|---|---|---|---|"]
    for (task, ds, method), cell in runs.groupby(["task", "ds", "method"], sort=False):
        batches = "/".join(str(b) for b in sorted(cell.batch.unique()))
        steps = int(cell.interactions.max())
        per = f"{(1000 * cell.cpu_s / cell.interactions).mean():.2f}" if steps else "- (offline)"
        lines.append(f"| {task} | {ds} | {method} | {len(cell)} | {batches} | {steps:,} | "
                     f"{cell.cpu_s.mean():,.0f} ({cell.cpu_s.min():,.0f} to {cell.cpu_s.max():,.0f}) | {per} |")
    return lines


def grid_section(preset: str) -> list[str]:
    out = Path("results") / preset
    final = pd.read_csv(out / "final.csv")
    inter = pd.read_csv(out / "interactions.csv").rename(columns=lambda c: c.replace(".", "_"))
    tables = report_paths(preset)[0]
    return [f"## `{preset}`", "",
            f"{_status(preset)}. Claims, Tables 1 and 2 and the per-cell verdicts: [`{tables}`](../{tables}); "
            f"the aggregates: [`results/{preset}/aggregate.md`](../results/{preset}/aggregate.md); the preset's "
            f"settings and deviations: [`config/presets/{preset}.yaml`](../config/presets/{preset}.yaml).", "",
            "Final PRR, mean over seeds (min to max), n seeds (`final.csv`):", "", *final_prr_table(final), "",
            "Interactions to PRR 0.9: the median over seeds, a seed that never reached it counted as never, "
            "so \"not reached\" unless most seeds did (seeds that reached it / seeds) (`interactions.csv`):", "",
            *reach_table(inter), "",
            "Training CPU per run, mean over seeds (min to max; the runs' last `cpu_time_s`: evaluation "
            "excluded, a batch member's is its share of its batch's CPU time; *batch*, the seeds' K as their "
            "`config.yaml` records it, each process's for a run resumed in another batch (\"5 then 1\"), where "
            "it records them (`batch.sizes`; else its last process's). Runs trained beside others on shared "
            "cores, so these are planning numbers, not a benchmark:", "", *cpu_table(preset), ""]


def study_section() -> list[str]:
    study = pd.read_csv(Path("results") / "study" / "study.csv")
    lines = ["## `study`", "",
             "What each change to the paper's reading gives Ours (the variants, phases and their reasons: "
             "[docs/study.md](study.md); the full table with losses and CPU time: "
             "[`results/study/study.md`](../results/study/study.md); bfloat16 against float32: "
             "[`results/study/precision.md`](../results/study/precision.md)).", "",
             "| phase | task | method | variant | runs (finished) | interactions | final PRR | to PRR 0.9 |",
             "|---|---|---|---|---|---|---|---|"]
    for row in study.to_dict("records"):
        to, reached = float(row["to PRR 0.9"]), int(row["reached 0.9"])
        to_text = reach_cell(to, reached, int(row["n"]))
        if int(row["interactions"]) == 0:
            to_text = "- (offline)"
        lines.append(f"| {row['phase']} | {row['task']} | {row['method']} | {row['variant']} | {row['n']} "
                     f"({row['finished']}) | {int(row['interactions']):,} | "
                     f"{_cell(row['final PRR'], row['min'], row['max'])} | {to_text} |")
    return [*lines, ""]


def notes_section() -> list[str]:
    """The single runs beside the grids: each one's config (which records what it changed) and last row."""
    lines = ["## Single runs beside the grids (`results/notes/`)", "",
             "Each directory holds the run's resolved `config.yaml` (every change from its preset is in it) and "
             "its `log.csv`, or `partial_log.csv` for a run stopped before its budget.", "",
             "| run | method | preset | interactions | final PRR | best PRR | log |", "|---|---|---|---|---|---|---|"]
    for config in sorted(NOTES.glob("*/ds*/*/seed*/config.yaml")):
        run = config.parent
        log_file = run / "log.csv" if (run / "log.csv").is_file() else run / PARTIAL_LOG
        if not log_file.is_file():
            continue
        cfg, log = yaml.safe_load(config.read_text()), pd.read_csv(log_file)
        lines.append(f"| `{run}` | {cfg['algo']} | {cfg.get('preset', '-')} | {int(log.interactions.iloc[-1]):,} | "
                     f"{log.prr.iloc[-1]:.2f} | {log.prr.max():.2f} | {log_file.name} |")
    return [*lines, ""]


def render() -> str:
    lines = ["# Committed results", "",
             "Generated by `python -m algos report results` from the reports the workflow commits (each "
             "preset's `final.csv` and `interactions.csv`, the study's `study.csv`), the grids' run logs "
             "(training CPU) and the runs under `results/notes/`; regenerate it after committing runs. "
             "What the numbers mean for the paper's claims is each preset's *Claims* section; the landing "
             "page is the [README](../README.md). (avg.): the method's averaged policy (an exponential moving "
             "average of its weights, beyond the paper), evaluated on the same episodes.", ""]
    for preset in GRIDS:
        lines += grid_section(preset)
    lines += study_section() + notes_section()
    return "\n".join(lines).rstrip("\n") + "\n"


def write_page(out: Path) -> None:
    """``render``'s page at ``out`` (``docs/results.md``)."""
    atomic_write_text(out, render())
