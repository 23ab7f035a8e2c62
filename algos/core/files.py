"""Small file helpers shared by every module: atomic writes and checkpoints, a run directory's path and
file names, and an expert dataset's file name. No torch at import: the Snakefile reads these names.

A run's directory is spelled here only: ``run_dir``, ``preset_run_dir`` below a given preset folder,
and ``run_subdir`` for its part below a (task, ds) cell."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from algos.core.errors import DatasetError

# An unfinished run's evaluations so far, copied from its progress.csv when the work on it stops and
# committed; reports show such runs as partial. The run's log.csv supersedes it when it finishes.
PARTIAL_LOG = "partial_log.csv"
CHECKPOINT = "checkpoint.pt"  # what an unfinished run resumes from (never committed)
POLICY_MODES = ("deterministic", "stochastic")  # the expert datasets a task has (common.demos)
ROOT = Path(__file__).resolve().parents[2]  # the repository: config/ lives here


def dataset_file(expert_dir: Path | str, mode: str = "deterministic") -> Path:
    """The dataset of a policy mode: ``demos.npz`` (the expert's mean action) or ``demos_stochastic.npz``
    (actions sampled from the TRPO policy)."""
    if mode not in POLICY_MODES:
        raise DatasetError(f"demos mode {mode!r}: expected one of {', '.join(POLICY_MODES)}")
    return Path(expert_dir) / ("demos.npz" if mode == "deterministic" else f"demos_{mode}.npz")


def atomic_write_bytes(path: Path | str, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename, so no reader sees half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: Path | str, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def save_checkpoint(state: dict, path: Path | str) -> None:
    """``torch.save(state)`` to ``path`` atomically: into a temporary file beside it, flushed to disk
    (fsync), then renamed over it. A kill during the write leaves the previous checkpoint whole; the
    run resumes from it."""
    import torch

    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "wb") as f:
        torch.save(state, f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def run_subdir(algo: str, seed: int | str) -> Path:
    """A run's directory below its (task, ds) cell: ``<algo>/seed<K>``; with ``"{seed}"``, a template."""
    return Path(algo) / f"seed{seed}"


def preset_run_dir(preset_dir: Path, task: str, ds: int | str, algo: str, seed: int | str) -> Path:
    """A run's directory in the preset folder ``preset_dir``: ``<preset_dir>/<task>/ds<N>/<algo>/seed<K>``."""
    return Path(preset_dir) / task / f"ds{ds}" / run_subdir(algo, seed)


def run_dir(preset: str, task: str, ds: int | str, algo: str, seed: int | str) -> Path:
    """A run's directory, relative to the repository: ``results/<preset>/<task>/ds<N>/<algo>/seed<K>``;
    with ``"{task}"``-style arguments, a template."""
    return preset_run_dir(Path("results") / preset, task, ds, algo, seed)


# What the claims (algos.analysis.claims) read beside each preset's own tables: the study's summary;
STUDY_CSV = Path("results") / "study" / "study.csv"
# the GAIL the paper compared with (the paper preset: 50,000 pairs per iteration), Hopper ds 4, per
# seed: the finished run, or the note of a run stopped before its budget: at its first evaluation with
# PRR >= 1 (the study's stop rule: PRR 1 or the budget), or early.
PAPER_GAIL_SEEDS = (0, 1, 2)
PAPER_GAIL_RUNS = tuple(run_dir("paper", "hopper", 4, "gail", seed) / "log.csv" for seed in PAPER_GAIL_SEEDS)
PAPER_GAIL_NOTES = tuple(run_dir("notes", "hopper", 4, "gail_paper_settings", seed) / PARTIAL_LOG
                         for seed in PAPER_GAIL_SEEDS)
CLAIM_SOURCES = (STUDY_CSV, *PAPER_GAIL_RUNS, *PAPER_GAIL_NOTES)  # read beside each preset's own tables
