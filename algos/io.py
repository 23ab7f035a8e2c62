"""Small file helpers shared by every module: atomic writes, a run directory's file names, and an
expert dataset's file name. No torch at import: the Snakefile reads these names."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

# An unfinished run's evaluations so far, copied from its progress.csv when the work on it stops and
# committed; reports show such runs as partial. The run's log.csv supersedes it when it finishes.
PARTIAL_LOG = "partial_log.csv"
POLICY_MODES = ("deterministic", "stochastic")  # the expert datasets a task has (common.demos)


class DatasetError(ValueError):
    """A dataset file that is missing, corrupt, or not what was asked for."""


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
