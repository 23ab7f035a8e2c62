"""Figures and tables from the run directories: Figure 1, Figure 2, Tables 1 and 2, paper_tables.md.

Every number comes from a ``log.csv`` under ``results/<preset>/`` or an expert's ``performance.json``;
each table row names the run directories it was computed from.
"""

from __future__ import annotations

from importlib import metadata
from pathlib import Path

import numpy as np
import pandas as pd

from algos.analysis.claims import claims_markdown, readme_markdown
from algos.analysis.metrics import PAPER_TABLE1, cpu_time_kind, interactions_to, mean_time_to_expert, median_ci
from algos.core.config import BEYOND_PAPER, DISPLAY_NAMES, default_preset, load_preset
from algos.core.files import PARTIAL_LOG, atomic_write_text, run_dir
from algos.core.performance import read_performance
from algos.core.registry import METHODS
from algos.core.tasks import TASKS, get_task

COLORS = {name: m.color for name, m in METHODS.items()}


AVERAGED = "_avg"  # the rows of an Ours-family method's averaged policy: "<algo>_avg" (``with_averaged``)


def method_label(algo: str) -> str:
    """The method's display name; one the paper does not compare with says so."""
    if algo.endswith(AVERAGED):
        return f"{DISPLAY_NAMES[algo.removesuffix(AVERAGED)]}, averaged policy (beyond the paper)"
    return f"{DISPLAY_NAMES[algo]} (beyond the paper)" if algo in BEYOND_PAPER else DISPLAY_NAMES[algo]


def with_averaged(runs: pd.DataFrame) -> pd.DataFrame:
    """``runs`` (``load_runs``' frame) and, right after each Ours-family method's rows, its averaged
    policy's (``dpig.policy_avg_decay``) as the rows of a method "<algo>_avg" whose PRR and return are
    the averaged policy's (``prr_avg``, ``return_mean_avg``); runs without an averaged policy add none."""
    if "prr_avg" not in runs or runs.prr_avg.isna().all():
        return runs
    avg = runs[runs.prr_avg.notna()]
    avg = avg.assign(algo=avg.algo + AVERAGED, prr=avg.prr_avg, return_mean=avg.return_mean_avg)
    both = pd.concat([runs.assign(_part=0), avg.assign(_part=1)], ignore_index=True)
    order = {key: i for i, key in enumerate(dict.fromkeys(zip(runs.task, runs.ds, runs.algo)))}
    key = [order[(t, d, a.removesuffix(AVERAGED))] for t, d, a in zip(both.task, both.ds, both.algo)]
    return (both.assign(_cell=key).sort_values(["_cell", "_part"], kind="stable")
            .drop(columns=["_cell", "_part"]).reset_index(drop=True))


def load_runs(preset: str, algos: list[str] | None = None, tasks: list[str] | None = None) -> pd.DataFrame:
    """All finished runs of ``preset`` as one frame: the log rows plus task, ds, algo, seed, run_dir."""
    cfg = load_preset(preset)
    frames = []
    for task in tasks or cfg["tasks"]:
        for ds in cfg["ds"][task]:
            for algo in algos or cfg["algos"]:
                for seed in cfg["seeds"]:
                    path = run_dir(preset, task, ds, algo, seed)
                    if (path / "log.csv").is_file():
                        frame = pd.read_csv(path / "log.csv")
                        frames.append(frame.assign(task=task, ds=ds, algo=algo, seed=seed, run_dir=str(path)))
    if not frames:
        return pd.DataFrame(columns=["interactions", "prr", "cpu_time_s", "task", "ds", "algo", "seed",
                                     "run_dir"])
    return pd.concat(frames, ignore_index=True)


def _caption(cfg: dict) -> str:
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


def _curve_panel(ax, runs: pd.DataFrame, algos: list[str]) -> None:
    import matplotlib
    import matplotlib.ticker

    means = [0.0, 1.0]
    for algo in algos:
        sub = runs[runs.algo == algo]
        if sub.empty:
            continue
        if (sub.interactions == 0).all():  # an offline method (BC): its final PRR as a level line
            final = sub.groupby("seed").prr.last()
            ax.axhline(final.mean(), color=COLORS[algo], ls="--", label=f"{method_label(algo)} (n={len(final)})")
            means.append(final.mean())
            continue
        stats = seed_stats(sub[sub.interactions > 0])
        label = f"{method_label(algo)} (n={sub.seed.nunique()})"
        ax.plot(stats.index, stats["mean"], color=COLORS[algo], label=label)
        ax.fill_between(stats.index, stats["min"], stats["max"], color=COLORS[algo], alpha=0.2)
        means += list(stats["mean"])
    ax.axhline(1.0, color="black", lw=0.5, ls=":", label="expert (PRR 1)")
    # The axis shows every mean; a band (min..max over seeds) that reaches further is cut off.
    ax.set_ylim(min(means) - 0.1, max(means) + 0.1)
    ax.set_xscale("log")
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())


def seed_stats(runs: pd.DataFrame) -> pd.DataFrame:
    """Mean, min and max PRR over seeds at every logged interaction count.

    Where the seeds' evaluation points differ (MGAIL counts whole episodes), each seed's curve is
    interpolated linearly onto the union of the points, inside its own range only.
    """
    grid = np.unique(runs.interactions)
    curves = [np.interp(grid, g.interactions, g.prr, left=np.nan, right=np.nan) for _, g in runs.groupby("seed")]
    values = pd.DataFrame(np.vstack(curves).T, index=grid)
    return pd.DataFrame({"mean": values.mean(axis=1), "min": values.min(axis=1), "max": values.max(axis=1)})


def curve_figure(preset: str, out_stem: Path, algos: list[str], tasks: list[str] | None = None,
                 title: str = "") -> None:
    """PRR against interactions: rows are tasks, columns dataset sizes; band = min..max over seeds."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cfg = load_preset(preset)
    runs = load_runs(preset, algos, tasks)
    tasks = [t for t in (tasks or cfg["tasks"]) if t in set(runs.task)]
    ncols = max(len(cfg["ds"][t]) for t in tasks)
    fig, axes = plt.subplots(len(tasks), ncols, figsize=(3.6 * ncols, 2.8 * len(tasks)), squeeze=False)
    for r, task in enumerate(tasks):
        for c in range(ncols):
            ax = axes[r][c]
            if c >= len(cfg["ds"][task]):
                ax.axis("off")
                continue
            ds = cfg["ds"][task][c]
            _curve_panel(ax, runs[(runs.task == task) & (runs.ds == ds)], algos)
            ax.set_title(f"{get_task(task).env_id}, ds = {ds}", fontsize=9)
            ax.set_xlabel("interactions")
            ax.set_ylabel("PRR")
            ax.legend(fontsize=6)
            print(f"[report] {out_stem.name}: {get_task(task).env_id}, ds = {ds}: "
                  + ", ".join(ax.get_legend_handles_labels()[1]))
    fig.suptitle(title, fontsize=10)
    caption = (f"Lines: mean over seeds; bands: min to max over seeds (cut at the axis, which shows every "
               f"mean; seeds evaluated at other interaction counts are interpolated between their own "
               f"points); BC (no interactions): its final PRR. {_caption(cfg)}")
    finish_figure(fig, caption, out_stem)


def _wrap(text: str, width: int = 150) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width))


TABLE1_COLUMNS = ("task", "ds", "ratio", "ours_time_kind", "paper_ratio", "cpu_s_gail", "cpu_s_ours", "criterion_gail",
                  "criterion_ours", "prr_gail", "prr_ours", "n_gail", "n_ours", "runs")


def table1(preset: str) -> pd.DataFrame:
    """GAIL CPU time / Ours CPU time to the expert's performance, per task and ds (mean over seeds)."""
    runs = load_runs(preset, ["ours", "gail"])
    rows = []
    for (task, ds), cell in runs.groupby(["task", "ds"], sort=False):
        logs = {a: [g for _, g in cell[cell.algo == a].groupby("seed")] for a in ("ours", "gail")}
        if not logs["ours"] or not logs["gail"]:
            continue
        cpu, crit, level = {}, {}, {}
        for a in logs:
            cpu[a], crit[a], level[a] = mean_time_to_expert(logs[a])
        dirs = {a: sorted(set(cell[cell.algo == a].run_dir)) for a in logs}
        ds_index = get_task(task).dataset_sizes.index(ds)
        rows.append({"task": task, "ds": ds, "ratio": cpu["gail"] / cpu["ours"],
                     "ours_time_kind": cpu_time_kind(dirs["ours"]), "paper_ratio": PAPER_TABLE1[task][ds_index], "cpu_s_gail": cpu["gail"],
                     "cpu_s_ours": cpu["ours"], "criterion_gail": crit["gail"], "criterion_ours": crit["ours"],
                     "prr_gail": level["gail"], "prr_ours": level["ours"],
                     "n_gail": len(logs["gail"]), "n_ours": len(logs["ours"]),
                     "runs": " ".join(dirs["gail"] + dirs["ours"])})
    return pd.DataFrame(rows, columns=TABLE1_COLUMNS)


CRITERIA = {"a": "a (reached PRR 1)", "b": "b (its best PRR)", "ab": "a and b (seeds differ)"}


def table1_markdown(frame: pd.DataFrame, preset: str) -> str:
    """Table 1 for reading: the paper's ratio beside ours, rounded, with the criterion of each cell.

    ``frame`` is ``table1(preset)``; its CSV keeps the full precision and the run directories.
    """
    lines = [f"# Table 1 ({preset} preset): CPU time of GAIL over that of Ours to the expert's performance",
             "",
             "Generated by `snakemake table1` from `table1.csv` (full precision, the runs of each cell).",
             "Criterion a: the first evaluation with PRR >= 1; b: the evaluation with the highest PRR, for a",
             "run that never reached 1. A ratio of two criterion-b times compares times to two different",
             "PRR levels (each method's best), not times to the expert's performance: read it with the PRRs.",
             "",
             "| task | ds | ratio (paper) | ratio (ours) | criterion GAIL | criterion Ours | PRR GAIL | PRR Ours | "
             "CPU s GAIL | CPU s Ours | seeds (GAIL / Ours) |",
             "|" + "---|" * 11]
    for row in frame.itertuples(index=False):
        lines.append(f"| {get_task(row.task).env_id} | {row.ds} | {row.paper_ratio:.2f} | {row.ratio:.2f} | "
                     f"{CRITERIA[row.criterion_gail]} | {CRITERIA[row.criterion_ours]} | {row.prr_gail:.2f} | "
                     f"{row.prr_ours:.2f} | {row.cpu_s_gail:.1f} | {row.cpu_s_ours:.1f} | "
                     f"{row.n_gail} / {row.n_ours} |")
    if frame.empty:
        lines.append("| (no cell has finished runs of both GAIL and Ours) |" + " |" * 10)
    return "\n".join(lines) + "\n"


def table2(preset: str) -> pd.DataFrame:
    """Task sizes and random/expert returns: ours (performance.json) beside the paper's."""
    cfg = load_preset(preset)
    rows = []
    for task in cfg["tasks"]:
        spec, perf_dir = get_task(task), Path(cfg["experts_root"]) / task
        if not (perf_dir / "performance.json").is_file():
            rows.append({"task": spec.env_id, "paper_task": spec.paper_name, "random": "not trained",
                         "expert": "not trained", "source": str(perf_dir / "performance.json")})
            continue
        perf = read_performance(perf_dir)
        rows.append({"task": spec.env_id, "paper_task": spec.paper_name, "obs_dim": spec.obs_dim,
                     "paper_obs_dim": spec.paper_obs_dim, "act_dim": spec.act_dim,
                     "paper_act_dim": spec.paper_act_dim,
                     "random": f"{perf['random']['mean']:.2f} ± {perf['random']['std']:.2f}",
                     "paper_random": f"{spec.paper_random[0]:.2f} ± {spec.paper_random[1]:.2f}",
                     "expert": f"{perf['expert']['mean']:.2f} ± {perf['expert']['std']:.2f}",
                     "paper_expert": f"{spec.paper_expert[0]:.2f} ± {spec.paper_expert[1]:.2f}",
                     "expert_minus_paper": round(perf["expert"]["mean"] - spec.paper_expert[0], 2),
                     "expert_pct_of_paper": (round(100 * perf["expert"]["mean"] / spec.paper_expert[0], 1)
                                             if spec.paper_expert[0] > 0 else None),
                     "n_episodes": perf["expert"]["n"], "source": str(perf_dir / "performance.json")})
    return pd.DataFrame(rows)


README_TABLE2 = ("<!-- table2:start (python -m algos report readme) -->", "<!-- table2:end -->")
README_CLAIMS = ("<!-- claims:start (python -m algos report readme, from the default preset's tables) -->",
                 "<!-- claims:end -->")


def experts_markdown(experts_root: Path | str = "experts") -> str:
    """Table 2 for all six tasks from the shipped experts' files, as the README shows it."""
    lines = ["| task (ours / paper) | obs dim | act dim | random (ours) | random (paper) | expert (ours) | "
             "expert (paper) | ours vs paper | TRPO steps (kept chunk) |", "|" + "---|" * 9]
    pm = lambda m, s: f"{m:.2f} ± {s:.2f}"  # noqa: E731
    for spec in TASKS.values():
        folder = Path(experts_root) / spec.name
        head = (f"| {spec.env_id} / {spec.paper_name} | {spec.obs_dim} / {spec.paper_obs_dim} | "
                f"{spec.act_dim} / {spec.paper_act_dim} |")
        paper_random, paper_expert = pm(*spec.paper_random), pm(*spec.paper_expert)
        if not (folder / "performance.json").is_file():
            lines.append(f"{head} not yet | {paper_random} | not yet trained | {paper_expert} | | |")
            continue
        perf = read_performance(folder)
        mean = perf["expert"]["mean"]
        versus = (f"{100 * mean / spec.paper_expert[0]:.0f}%" if spec.paper_expert[0] > 0
                  else f"{mean - spec.paper_expert[0]:+.2f}")
        trained = int(pd.read_csv(folder / "training_log.csv").timesteps.iloc[-1])
        selection = folder / "selection_log.csv"
        scores = pd.read_csv(selection) if selection.is_file() else pd.DataFrame()
        kept = int(scores.timesteps[scores.deterministic_return.idxmax()]) if not scores.empty else trained
        lines.append(f"{head} {pm(perf['random']['mean'], perf['random']['std'])} | {paper_random} | "
                     f"{pm(mean, perf['expert']['std'])} | {paper_expert} | {versus} | {trained:,} ({kept:,}) |")
    return "\n".join(lines) + "\n"


def _replace_block(text: str, markers: tuple[str, str], body: str, source: Path) -> str:
    start, end = markers
    if start not in text or end not in text:
        raise ValueError(f"{source} has no block between {start!r} and {end!r}")
    head, rest = text.split(start, 1)
    return f"{head}{start}\n{body}{end}{rest.split(end, 1)[1]}"


def readme_claims(preset: str) -> str:
    """The README's Claims block: ``claims.readme_markdown`` of ``preset``'s committed tables and runs."""
    return readme_markdown(load_preset(preset), Path("results") / preset, load_runs(preset))


def update_readme(readme: Path | str = "README.md", experts_root: Path | str = "experts") -> bool:
    """Rewrite the README's generated blocks, Table 2 from the experts' files and the Claims' verdicts
    from the default preset's tables; True if it changed."""
    readme = Path(readme)
    text = readme.read_text()
    new = _replace_block(text, README_TABLE2, experts_markdown(experts_root), readme)
    new = _replace_block(new, README_CLAIMS, readme_claims(default_preset()), readme)
    if new != text:
        atomic_write_text(readme, new)
    return new != text


def final_table(preset: str) -> pd.DataFrame:
    """Final PRR per task, ds and method (an averaged policy as a method of its own): mean, min and
    max over seeds, and the interactions used."""
    runs = with_averaged(load_runs(preset))
    if runs.empty:
        return pd.DataFrame(columns=["task", "ds", "algo", "n", "final_prr", "min", "max", "interactions"])
    last = runs.groupby(["task", "ds", "algo", "seed"], sort=False).tail(1)
    table = last.groupby(["task", "ds", "algo"], sort=False).agg(
        n=("seed", "nunique"), final_prr=("prr", "mean"), min=("prr", "min"), max=("prr", "max"),
        interactions=("interactions", "max"))
    return _label_beyond_paper(table.reset_index())


def _label_beyond_paper(table: pd.DataFrame) -> pd.DataFrame:
    """A ``method`` column after ``algo`` where a method beyond the paper has rows (else unchanged)."""
    if not (set(BEYOND_PAPER) & set(table.algo) or table.algo.str.endswith(AVERAGED).any()):
        return table
    table = table.copy()
    table.insert(table.columns.get_loc("algo") + 1, "method", table.algo.map(method_label))
    return table


def interactions_table(preset: str) -> pd.DataFrame:
    """Interactions each method (an averaged policy as a method of its own) needs to reach PRR 0.9 and
    1.0 (median over seeds, 95% bootstrap CI)."""
    return interactions_of(with_averaged(load_runs(preset)))


def interactions_of(runs: pd.DataFrame) -> pd.DataFrame:
    """``interactions_table`` of the runs ``runs`` (``load_runs``' columns), GAIL's over each other's."""
    rows = []
    if runs.empty:
        return pd.DataFrame(columns=["task", "ds", "algo", "n", "to_0.9", "to_1.0", "runs"])
    online = runs.groupby(["task", "ds", "algo"]).interactions.transform("max") > 0  # not BC
    for (task, ds, algo), cell in runs[online].groupby(["task", "ds", "algo"], sort=False):
        row = {"task": task, "ds": ds, "algo": algo, "n": cell.seed.nunique()}
        for level in (0.9, 1.0):
            values = [interactions_to(g, level) for _, g in cell.groupby("seed")]
            med, lo, hi = median_ci(values)
            row.update({f"to_{level}": med, f"to_{level}_lo": lo, f"to_{level}_hi": hi,
                        f"reached_{level}": int(np.isfinite(values).sum())})
        row["runs"] = " ".join(sorted(set(cell.run_dir)))
        rows.append(row)
    table = pd.DataFrame(rows)
    if table.empty:  # only offline runs (BC)
        return pd.DataFrame(columns=["task", "ds", "algo", "n", "to_0.9", "to_1.0", "runs"])
    for other in ["ours", *[a for a in (f"ours{AVERAGED}", *BEYOND_PAPER) if a in set(table.algo)]]:
        for level in (0.9, 1.0):
            key = f"to_{level}"
            gail = table[table.algo == "gail"].set_index(["task", "ds"])[key]
            theirs = table[table.algo == other].set_index(["task", "ds"])[key]
            ratio = (gail / theirs).rename(f"gail_over_{other}_{level}")
            table = table.merge(ratio, left_on=["task", "ds"], right_index=True, how="left")
    return _label_beyond_paper(table)


def gail_ratios(runs: pd.DataFrame, reach: pd.DataFrame) -> pd.DataFrame:
    """Per cell, method (not GAIL) and level: GAIL's median interactions to the level over the
    method's, as text. Where GAIL's median run never reached the level but the method's did, GAIL's
    budget (its runs' largest interactions) over the method's median, a lower bound, written "> x";
    "-" where the method never reached it. ``runs``: ``load_runs``' columns; ``reach``:
    ``interactions_of(runs)``."""
    budget = runs[runs.algo == "gail"].groupby(["task", "ds"]).interactions.max()
    gail = reach[reach.algo == "gail"].set_index(["task", "ds"])
    rows = []
    for r in reach[reach.algo != "gail"].to_dict("records"):
        cell = (r["task"], r["ds"])
        if cell not in gail.index:
            continue
        for level in (0.9, 1.0):
            theirs, ours = gail.loc[cell, f"to_{level}"], r[f"to_{level}"]
            if not np.isfinite(ours):
                ratio = "-"
            elif np.isfinite(theirs):
                ratio = f"{theirs / ours:.3g}"
            else:
                ratio = f"> {budget[cell] / ours:.3g}"
            rows.append({"task": r["task"], "ds": r["ds"], "method": method_label(r["algo"]), "level": level,
                         "method_median": ours, "gail_median": theirs,
                         "gail_reached": int(gail.loc[cell, f"reached_{level}"]),
                         "gail_budget": float(budget[cell]), "gail_over_method": ratio})
    return pd.DataFrame(rows)


def comparison_runs(preset: str) -> pd.DataFrame:
    """The finished runs of ``preset`` and of its ``compare_with`` preset's methods, on ``preset``'s
    tasks and dataset sizes, with a ``preset`` column."""
    cfg = load_preset(preset)
    other = cfg["compare_with"]
    other_cfg = load_preset(other["preset"])
    frames = [load_runs(preset).assign(preset=preset)]
    tasks = [t for t in cfg["tasks"] if t in other_cfg["tasks"]]
    theirs = load_runs(other["preset"], other["algos"], tasks).assign(preset=other["preset"])
    frames.append(theirs[theirs.apply(lambda r: r.ds in cfg["ds"][r.task], axis=1)] if len(theirs) else theirs)
    return pd.concat(frames, ignore_index=True)


def comparison_report(preset: str, out_md: Path, out_stem: Path) -> None:
    """``preset``'s methods beside its ``compare_with`` preset's: PRR curves per (task, ds) on one
    figure, and a Markdown file with the final PRR and the interactions to PRR 0.9 and 1.0 (median
    over seeds, 95% bootstrap interval) with GAIL's over each method's."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cfg = load_preset(preset)
    other = load_preset(cfg["compare_with"]["preset"])
    runs = comparison_runs(preset)
    algos = [*cfg["compare_with"]["algos"], *cfg["algos"]]
    cells = [(t, ds) for t in cfg["tasks"] for ds in cfg["ds"][t] if ((runs.task == t) & (runs.ds == ds)).any()]
    fig, axes = plt.subplots(1, max(1, len(cells)), figsize=(3.8 * max(1, len(cells)), 3.2), squeeze=False)
    for ax, (task, ds) in zip(axes[0], cells):
        _curve_panel(ax, runs[(runs.task == task) & (runs.ds == ds)], algos)
        ax.set_title(f"{get_task(task).env_id}, ds = {ds}", fontsize=9)
        ax.set_xlabel("interactions")
        ax.set_ylabel("PRR")
        ax.legend(fontsize=6)
    if not cells:
        axes[0][0].text(0.5, 0.5, "no finished runs yet", ha="center", transform=axes[0][0].transAxes)
    fig.suptitle(f"{', '.join(map(method_label, cfg['algos']))} ({preset} preset) beside "
                 f"{', '.join(map(method_label, cfg['compare_with']['algos']))} ({other['name']} preset)", fontsize=10)
    caption = (f"Lines: mean over seeds; bands: min to max over seeds; BC: its final PRR. {_caption(cfg)}. "
               f"{_caption(other)}")
    finish_figure(fig, caption, out_stem, 170)

    last = runs.groupby(["preset", "task", "ds", "algo", "seed"], sort=False).tail(1)
    final = last.groupby(["task", "ds", "algo", "preset"], sort=False).agg(
        n=("seed", "nunique"), final_prr=("prr", "mean"), min=("prr", "min"), max=("prr", "max"),
        interactions=("interactions", "max")).reset_index()
    reach = interactions_of(runs.drop(columns="preset"))

    def ordered(table: pd.DataFrame) -> pd.DataFrame:  # the preset's task order, ds, then the methods' order
        key = table.task.map(cfg["tasks"].index) * 10_000 + table.ds * 10 + table.algo.map(algos.index)
        return table.assign(_key=key).sort_values("_key").drop(columns="_key")

    final, reach = ordered(final), ordered(reach)
    ratios = gail_ratios(runs, reach)
    reach = reach.drop(columns=["runs", *[c for c in reach.columns if c.startswith("gail_over_")]])
    left = [f"- `{cfg['name']}`: " + "; ".join(cfg["deviations"]),
            f"- `{other['name']}`: " + "; ".join(other["deviations"])]
    text = (f"# {', '.join(map(method_label, cfg['algos']))} beside the paper's methods\n\n"
            f"Generated by `snakemake comparison --config preset={preset}` from the runs' `log.csv` "
            f"(`results/{preset}/` and `results/{other['name']}/`: the same experts, datasets and evaluation "
            "seeds); do not edit by hand. Each preset's deviations from the paper:\n\n" + "\n".join(left)
            + "\n\n## Final PRR (mean, min, max over seeds) and the interactions used\n"
            + _md(_label_beyond_paper(final)) + "\n## Interactions to PRR 0.9 and 1.0\n"
            "Median over seeds with a 95% bootstrap interval (`lo`, `hi`); inf: the median run never "
            "reached the level; `reached_x`: the seeds that did.\n" + _md(reach)
            + "\n## GAIL's interactions over each method's\n"
            "`gail_over_method`: GAIL's median interactions to the level over the method's. Where GAIL's "
            "median run never reached the level (`gail_median` inf), its budget over the method's median "
            "(`> x`, a lower bound); `-` where the method's median run never reached it.\n" + _md(ratios))
    atomic_write_text(out_md, text)


def _provenance(preset: str) -> str:
    """What the numbers depend on, and nothing that changes from one rendering to the next (no date,
    commit or machine), so that the same runs give the same bytes; each run's config.yaml has the rest.
    Versions are the public ones that pyproject.toml pins: a CPU or CUDA build of torch (``+cpu``) alike."""
    versions = ", ".join(f"{p} {metadata.version(p).split('+')[0]}" for p in (
        "torch", "stable-baselines3", "sb3-contrib", "gymnasium", "mujoco", "numpy", "pandas"))
    return (f"- preset: `{preset}` (`config/presets/{preset}.yaml`)\n"
            f"- runs: `results/{preset}/<task>/ds<N>/<algo>/seed<K>/`, each with its resolved `config.yaml`\n"
            f"- packages: {versions}\n")


def _md(frame: pd.DataFrame) -> str:
    if frame.empty:
        return "(no finished runs for this table)\n"
    cols = list(frame.columns)
    fmt = lambda v: f"{v:.3g}" if isinstance(v, float) else str(v)  # noqa: E731
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in frame.itertuples(index=False)]
    return "\n".join(lines) + "\n"


def write_tables(preset: str, out_dir: Path) -> dict[str, pd.DataFrame]:
    """Tables 1, 2, the final PRR and the interactions table as CSV in ``out_dir``, and Table 1 as
    ``table1.md`` for reading."""
    tables = {"table1": table1(preset), "table2": table2(preset), "interactions": interactions_table(preset),
              "final": final_table(preset)}
    for name, frame in tables.items():
        atomic_write_text(out_dir / f"{name}.csv", frame.to_csv(index=False))
    atomic_write_text(out_dir / "table1.md", table1_markdown(tables["table1"], preset))
    return tables


def run_status(preset: str) -> pd.DataFrame:
    """Every (task, ds, method) of the preset's grid (MGAIL on Hopper only) and how far its seeds
    are: finished (``log.csv``), partial (``partial_log.csv``: an unfinished run's evaluations, with
    the interactions it reached) and still to run."""
    cfg = load_preset(preset)
    rows = []
    for task in cfg["tasks"]:
        for ds in cfg["ds"][task]:
            for algo in cfg["algos"]:
                if algo == "mgail" and task != "hopper":
                    continue
                done, partial, missing = [], [], []
                for seed in cfg["seeds"]:
                    path = run_dir(preset, task, ds, algo, seed)
                    if (path / "log.csv").is_file():
                        done.append(seed)
                    elif (path / PARTIAL_LOG).is_file():
                        reached = int(pd.read_csv(path / PARTIAL_LOG).interactions.max())
                        partial.append(f"seed {seed} to {reached:,}")
                    else:
                        missing.append(seed)
                rows.append({"task": task, "ds": ds, "method": method_label(algo), "finished": len(done),
                             "partial": "; ".join(partial) or "-",
                             "to run": ", ".join(f"seed {s}" for s in missing) or "-"})
    return pd.DataFrame(rows)


def run_status_markdown(preset: str) -> str:
    """The grid's state for ``paper_tables.md``: every run finished, or the cells that are not."""
    status = run_status(preset)
    todo = status[(status.finished < len(load_preset(preset)["seeds"]))]
    if todo.empty:
        return f"Every run of the grid is finished ({int(status.finished.sum())} runs).\n"
    return (f"{int(status.finished.sum())} runs are finished; the tables and claims above use those only. "
            "Still to finish (partial: an unfinished run's evaluations so far, committed as `partial_log.csv`):"
            f"\n\n{_md(todo.reset_index(drop=True))}")


def paper_tables(preset: str, out: Path, tables_dir: Path) -> None:
    """``paper_tables.md``: provenance, Tables 1 and 2, and the interactions table (generated)."""
    cfg = load_preset(preset)
    t1 = pd.read_csv(tables_dir / "table1.csv")
    t2 = pd.read_csv(tables_dir / "table2.csv")
    ti = pd.read_csv(tables_dir / "interactions.csv")
    tf = pd.read_csv(tables_dir / "final.csv")
    deviations = "\n".join(f"- {d}" for d in cfg["deviations"])
    text = f"""# Measured numbers beside the paper's

Generated by `snakemake paper_tables` from the run logs; do not edit by hand.

## Provenance
{_provenance(preset)}
## Deviations of this preset from the paper
{deviations}

## Table 2: tasks, random and expert returns (ours beside the paper's)
{_md(t2)}
## Table 1: CPU time of GAIL over that of Ours to reach the expert's performance
Criterion a: the first evaluation with PRR >= 1.0; b: the evaluation with the highest PRR (the run never
reached 1.0). CPU times are means over seeds, training only (evaluation excluded); `prr_*` is the mean
PRR at the evaluations used. Where a cell used criterion b, its ratio compares the times to two
different PRR levels (each method's own best), so it is not the paper's "time to the expert's
performance"; read it together with `prr_gail` and `prr_ours`. `ours_time_kind` says whether Ours'
CPU times are single runs' own or the shares of runs trained as a batch (the batch's CPU time divided
by its K runs), which is less than one run alone costs: the paper compared single runs.

{_md(t1)}
## Final PRR of each method
The last evaluation of each run (BC: its kept policy); mean, min and max over seeds.

{_md(tf)}
## Beyond the paper: interactions to reach PRR 0.9 and 1.0
Median over seeds with a 95% bootstrap interval; `inf` where a run never reached the level (then the
median counts it as never), `reached_*` says how many seeds did.

{_md(ti)}
{claims_markdown(cfg, tables_dir, load_runs(preset))}
## The grid's runs
{run_status_markdown(preset)}"""
    atomic_write_text(out, text)
