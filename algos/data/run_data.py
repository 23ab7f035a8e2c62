"""The expert dataset a run config names: the task's committed ``.npz`` of a policy mode, or a local
Minari dataset (``common.demos: minari:<id>``), and its sha256, which a run records as ``demos_sha256``."""

from __future__ import annotations

from pathlib import Path

from algos.core.files import dataset_file
from algos.data.datasets import Dataset, dataset_sha256, load_dataset
from algos.data.minari_io import PREFIX as MINARI, load_minari, minari_hash


def run_dataset(cfg: dict) -> Dataset:
    """The expert dataset a run config names: its task, ds and ``demos`` mode (configs written before
    the key existed used the deterministic expert's), or the local Minari dataset ``minari:<id>``."""
    mode = cfg.get("demos", "deterministic")
    if mode.startswith(MINARI):
        return load_minari(mode.removeprefix(MINARI), cfg["task"], cfg["ds"])
    return load_dataset(dataset_file(Path(cfg["experts_root"]) / cfg["task"], mode), cfg["task"], cfg["ds"], mode)


def run_dataset_sha256(cfg: dict) -> str:
    """sha256 of the dataset ``run_dataset`` reads: the .npz file's bytes, or the Minari dataset's files."""
    mode = cfg["demos"]
    if mode.startswith(MINARI):
        return minari_hash(mode.removeprefix(MINARI))
    return dataset_sha256(dataset_file(Path(cfg["experts_root"]) / cfg["task"], mode), cfg["task"], mode)
