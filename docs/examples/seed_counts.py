"""The worked example of docs/adding-a-report.md: how far a preset's grid is, one Markdown table of
its finished runs, a row per (task, ds, method) cell."""

from __future__ import annotations

from pathlib import Path

from algos.analysis.runs import load_runs, method_label
from algos.core.files import atomic_write_text


def write_seed_counts(preset: str, out: Path) -> None:
    """At ``out``: each cell of ``preset`` with finished runs, how many seeds finished and the
    interactions their last evaluations were at (min-max over the seeds)."""
    runs = load_runs(preset)
    last = runs.groupby(["task", "ds", "algo", "seed"], sort=False).tail(1)  # each log's last evaluation
    cells = last.groupby(["task", "ds", "algo"], sort=False).agg(
        seeds=("seed", "nunique"), low=("interactions", "min"), high=("interactions", "max"))
    lines = [f"# Finished runs of the {preset} preset", "", "| task | ds | method | seeds | interactions |",
             "|---|---|---|---|---|"]
    lines += [f"| {task} | {ds} | {method_label(algo)} | {row.seeds} | {row.low:,}-{row.high:,} |"
              for (task, ds, algo), row in cells.iterrows()]
    atomic_write_text(out, "\n".join(lines) + "\n")
