"""Shared fixtures: tiny TRPO experts and their datasets, trained once per test session."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import torch

from algos.data.datasets import sample_dataset
from algos.data.experts import evaluate_expert, expert_settings, train_expert

REPO = Path(__file__).resolve().parent.parent
TINY_TRPO = {"n_envs": 2, "n_steps": 256, "batch_size": 64, "n_critic_updates": 2,
             "total_timesteps": 1024, "chunk_timesteps": 512, "net_arch": [16, 16], "select_episodes": 5}

os.chdir(REPO)  # the command line and presets read config/ relative to the repository
torch.set_num_threads(1)


def merge_documented(into: dict, extra: dict) -> None:
    """Merge ``extra`` into ``into`` as the docs/adding-a-*.md pages say: new keys are added, lists get the
    new items, and nested sections are merged in turn."""
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(into.get(key), dict):
            merge_documented(into[key], value)
        elif isinstance(value, list) and isinstance(into.get(key), list):
            into[key] += [v for v in value if v not in into[key]]
        else:
            into[key] = value


def make_tiny_expert(root: Path, task: str, n_demos: int = 4) -> Path:
    out = root / task
    train_expert(task, out, expert_settings(task, **TINY_TRPO), seed=0, threads=1)
    evaluate_expert(task, out, episodes=2, expert_seed=100, random_seed=200)
    sample_dataset(task, out, out / "demos.npz", n_demos, seed=300)
    return out


@pytest.fixture(scope="session")
def experts_root(tmp_path_factory) -> Path:
    """An experts root with tiny Reacher and Hopper experts, performance files and 4-trajectory datasets."""
    root = tmp_path_factory.mktemp("experts")
    make_tiny_expert(root, "reacher", n_demos=25)
    make_tiny_expert(root, "hopper", n_demos=4)
    return root


SLOW_FIXTURES = {"experts_root", "smoke_dag"}  # trained experts and the workflow's smoke run


def pytest_collection_modifyitems(items):
    """The quick tier is ``python -m pytest -m "not slow"``: ``slow`` marks every test that trains the
    tiny experts or runs the workflow (Snakemake, a fresh clone), and every test of tests/test_workflow.py."""
    for item in items:
        if SLOW_FIXTURES & set(item.fixturenames) or item.path.name == "test_workflow.py":
            item.add_marker(pytest.mark.slow)
