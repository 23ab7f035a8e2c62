"""The runs frame every report reads: the log rows of a preset's finished runs, one frame with
task, ds, algo, seed and run_dir columns, and the averaged policies' rows as methods of their own."""

from __future__ import annotations

import pandas as pd

from algos.core.config import BEYOND_PAPER, DISPLAY_NAMES, load_preset
from algos.core.files import run_dir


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


def finished_runs(preset: str, algos: list[str] | None = None, tasks: list[str] | None = None):
    """(task, ds, algo, seed, run directory) of every finished run (a ``log.csv``) of ``preset``'s grid."""
    cfg = load_preset(preset)
    for task in tasks or cfg["tasks"]:
        for ds in cfg["ds"][task]:
            for algo in algos or cfg["algos"]:
                for seed in cfg["seeds"]:
                    path = run_dir(preset, task, ds, algo, seed)
                    if (path / "log.csv").is_file():
                        yield task, ds, algo, seed, path


def load_runs(preset: str, algos: list[str] | None = None, tasks: list[str] | None = None) -> pd.DataFrame:
    """All finished runs of ``preset`` as one frame: the log rows plus task, ds, algo, seed, run_dir."""
    frames = [pd.read_csv(path / "log.csv").assign(task=task, ds=ds, algo=algo, seed=seed, run_dir=str(path))
              for task, ds, algo, seed, path in finished_runs(preset, algos, tasks)]
    if not frames:
        return pd.DataFrame(columns=["interactions", "prr", "cpu_time_s", "task", "ds", "algo", "seed",
                                     "run_dir"])
    return pd.concat(frames, ignore_index=True)
