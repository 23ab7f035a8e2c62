"""An expert's performance file (``performance.json``: its and a uniform-random policy's returns) and
the performance recovery rate computed from it. No torch: reports read these without training code."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

MODEL_FILE = "model.zip"
STATS_FILE = "vecnormalize.pkl"
PERF_FILE = "performance.json"


class ExpertFileError(FileNotFoundError):
    """An expert file that is missing or unreadable."""


def expert_hash(expert_dir: Path | str) -> str:
    """sha256 over the expert's model and normalisation files."""
    digest = hashlib.sha256()
    for name in (MODEL_FILE, STATS_FILE):
        digest.update((Path(expert_dir) / name).read_bytes())
    return digest.hexdigest()


def read_performance(path: Path | str) -> dict:
    """Read ``performance.json`` of an expert directory, naming the file if it is missing or bad."""
    file = Path(path) / PERF_FILE
    if not file.is_file():
        raise ExpertFileError(f"{file} is missing; create it with `python -m algos evaluate-expert`")
    try:
        perf = json.loads(file.read_text())
        float(perf["expert"]["mean"]), float(perf["random"]["mean"])
    except (ValueError, KeyError, TypeError) as err:
        raise ExpertFileError(f"{file} is not a valid performance file: {err!r}") from None
    if (Path(path) / MODEL_FILE).is_file() and perf.get("expert_sha256") != expert_hash(path):
        raise ExpertFileError(f"{file} was not computed for the expert files beside it (its expert_sha256 "
                              f"differs or is missing); rerun `python -m algos evaluate-expert`")
    return perf


def prr(return_mean: float, performance: dict) -> float:
    """Performance recovery rate (C - C_random) / (C_expert - C_random) from ``performance.json``."""
    random_mean, expert_mean = performance["random"]["mean"], performance["expert"]["mean"]
    return (return_mean - random_mean) / (expert_mean - random_mean)
