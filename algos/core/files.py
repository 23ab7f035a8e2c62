"""Small file helpers shared by every module: atomic writes and checkpoints, a run directory's path and
file names, and an expert dataset's file name. No torch at import: the Snakefile reads these names."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from algos.core.errors import DatasetError

# An unfinished run's evaluations so far, copied from its progress.csv when the work on it stops and
# committed; reports show such runs as partial. The run's log.csv supersedes it when it finishes.
PARTIAL_LOG = "partial_log.csv"
POLICY_MODES = ("deterministic", "stochastic")  # the expert datasets a task has (common.demos)
ROOT = Path(__file__).resolve().parents[2]  # the repository: config/ lives here
# What the claims (algos.analysis.claims) read beside each preset's own tables: the study's summary;
STUDY_CSV = Path("results") / "study" / "study.csv"
# the GAIL the paper compared with (the paper preset: 50,000 pairs per iteration), Hopper ds 4 seed 0:
# the finished run, or the note of a run stopped before its budget: at its first evaluation with
# PRR >= 1 (the study's stop rule: PRR 1 or the budget), or early.
PAPER_GAIL_RUN = Path("results") / "paper" / "hopper" / "ds4" / "gail" / "seed0" / "log.csv"
PAPER_GAIL_NOTE = Path("results") / "notes" / "hopper" / "ds4" / "gail_paper_settings" / "seed0" / PARTIAL_LOG
CLAIM_SOURCES = (STUDY_CSV, PAPER_GAIL_RUN, PAPER_GAIL_NOTE)  # read beside each preset's own tables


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


def run_dir(preset: str, task: str, ds: int, algo: str, seed: int) -> Path:
    """A run's directory, relative to the repository: ``results/<preset>/<task>/ds<N>/<algo>/seed<K>``."""
    return Path("results") / preset / task / f"ds{ds}" / algo / f"seed{seed}"
