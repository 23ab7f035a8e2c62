"""PRR curves (Figure 1, Figure 2, the comparison's panels) and the byte-stable way every figure of the
suite is captioned and saved: the same runs give the same PNG and PDF bytes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from algos.analysis.runs import load_runs, method_label
from algos.core.config import load_preset, report_paths
from algos.core.registry import METHODS
from algos.core.tasks import get_task


COLORS = {name: m.color for name, m in METHODS.items()}


def preset_caption(cfg: dict) -> str:
    return f"preset {cfg['name']}; deviations from the paper: " + "; ".join(cfg["deviations"])


# No creation date and no version string in the files: the same runs give the same bytes.
STABLE_METADATA = {"png": {"Software": None}, "pdf": {"CreationDate": None, "Producer": None}}


def finish_figure(fig, caption: str, out_stem: Path, width: int = 150) -> None:
    """Put ``caption`` under ``fig``, lay it out, save it byte-stably (``save_figure``) and close it."""
    import matplotlib.pyplot as plt

    fig.text(0.01, -0.02, _wrap(caption, width), fontsize=7, va="top")
    fig.tight_layout()
    save_figure(fig, out_stem)
    plt.close(fig)


def save_figure(fig, out_stem: Path) -> None:
    out_stem.parent.mkdir(parents=True, exist_ok=True)
    for ext, stable in STABLE_METADATA.items():
        tmp = out_stem.with_name(f".{out_stem.name}.tmp.{ext}")
        fig.savefig(tmp, dpi=120, bbox_inches="tight", metadata=stable)
        tmp.replace(out_stem.with_suffix(f".{ext}"))


def curve_panel(ax, runs: pd.DataFrame, algos: list[str]) -> bool:
    """Each method's PRR curve on ``ax`` (an offline one's final PRR as a level line); True if any
    method drew a curve against interactions."""
    import matplotlib
    import matplotlib.ticker

    means, online = [0.0, 1.0], False
    for algo in algos:
        sub = runs[runs.algo == algo]
        if sub.empty:
            continue
        if (sub.interactions == 0).all():  # an offline method (BC): its final PRR as a level line
            final = sub.groupby("seed").prr.last()
            ax.axhline(final.mean(), color=COLORS[algo], ls="--", label=method_label(algo))
            means.append(final.mean())
            continue
        stats = seed_stats(sub[sub.interactions > 0])
        ax.plot(stats.index, stats["mean"], color=COLORS[algo], label=method_label(algo))
        ax.fill_between(stats.index, stats["min"], stats["max"], color=COLORS[algo], alpha=0.2)
        means += list(stats["mean"])
        online = True
    ax.axhline(1.0, color="black", lw=0.5, ls=":", label="expert (PRR 1)")
    # The axis shows every mean; a band (min..max over seeds) that reaches further is cut off.
    ax.set_ylim(min(means) - 0.1, max(means) + 0.1)
    ax.set_xscale("log")
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    return online


def seed_stats(runs: pd.DataFrame) -> pd.DataFrame:
    """Mean, min and max PRR over seeds at every logged interaction count.

    Where the seeds' evaluation points differ (MGAIL counts whole episodes), each seed's curve is
    interpolated linearly onto the union of the points, inside its own range only.
    """
    grid = np.unique(runs.interactions)
    curves = [np.interp(grid, g.interactions, g.prr, left=np.nan, right=np.nan) for _, g in runs.groupby("seed")]
    values = pd.DataFrame(np.vstack(curves).T, index=grid)
    return pd.DataFrame({"mean": values.mean(axis=1), "min": values.min(axis=1), "max": values.max(axis=1)})


def curve_figure(preset: str, out: Path, algos: list[str], tasks: list[str] | None = None, title: str = "") -> None:
    """PRR against interactions at ``out`` (a path without suffix: .png and .pdf): rows are tasks,
    columns dataset sizes; band = min..max over seeds."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cfg = load_preset(preset)
    runs = load_runs(preset, algos, tasks)
    tasks = [t for t in (tasks or cfg["tasks"]) if t in set(runs.task)]
    ncols = max(len(cfg["ds"][t]) for t in tasks)
    height = 2.6 * len(tasks)
    fig, axes = plt.subplots(len(tasks), ncols, figsize=(4.6 * ncols + 1.0, height), squeeze=False)
    offline_only, spans, legend = [], [], {}
    for r, task in enumerate(tasks):
        for c in range(ncols):
            ax = axes[r][c]
            if c >= len(cfg["ds"][task]):
                ax.axis("off")
                continue
            ds = cfg["ds"][task][c]
            if curve_panel(ax, runs[(runs.task == task) & (runs.ds == ds)], algos):
                spans.append(ax.get_xlim())
            else:
                offline_only.append(ax)
            ax.set_title(f"{get_task(task).env_id}, ds = {ds}", fontsize=9)
            ax.set_xlabel("interactions")
            ax.set_ylabel("PRR")
            handles, labels = ax.get_legend_handles_labels()
            legend.update({label: handle for handle, label in zip(handles, labels) if label not in legend})
            n = runs[(runs.task == task) & (runs.ds == ds)].groupby("algo").seed.nunique()
            print(f"[report] {out.name}: {get_task(task).env_id}, ds = {ds}: "
                  + ", ".join(f"{method_label(a)} (n={k})" for a, k in n.items()))
    for ax in offline_only:  # the other panels' interactions, and a word on why there is no curve
        if spans:
            ax.set_xlim(min(low for low, _ in spans), max(high for _, high in spans))
        ax.text(0.5, 0.5, "no online method has a finished run yet", ha="center", va="center", fontsize=7,
                transform=ax.transAxes)
    # one legend for the figure, and the title above it, outside what tight_layout arranges
    fig.legend(list(legend.values()), list(legend), loc="lower center", bbox_to_anchor=(0.5, 1.0),
               ncol=min(len(legend), 4), fontsize=8, frameon=False)
    fig.text(0.5, 1.0 + (0.25 + 0.2 * -(-len(legend) // 4)) / height, title, ha="center", va="bottom", fontsize=10)
    caption = (f"Lines: mean over the seeds (the tables give how many); bands: min to max (cut at the axis); "
               f"dashed: BC's final PRR (no interactions). Preset {cfg['name']}: its deviations from the paper "
               f"are listed in {report_paths(preset)[0]}, and which dataset each run read in its The grid's runs.")
    finish_figure(fig, caption, out)


def _wrap(text: str, width: int = 150) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width))
