"""Expert datasets as Minari datasets (Farama), out and in.

``export_minari`` writes a task's whole expert dataset (its trajectories in order) as the local Minari
dataset ``dpig-repro/<task>/expert-v0`` (``expert-stochastic-v0`` for the stochastic expert's), under
a root the caller names (Minari's ``MINARI_DATASETS_PATH``); nothing goes over the network. Its
metadata holds the environment spec, the expert's and the random policy's returns (``ref_max_score``,
``ref_min_score``, from ``performance.json``) and the provenance: the expert files' hash, the dataset
file's hash, the reset seeds and the policy mode.

``load_minari`` reads any Minari dataset of a task's environment as this project's ``Dataset``, so any
method trains on it (``common.demos: minari:<dataset id>``, with ``MINARI_DATASETS_PATH`` naming the
local root); its sizes are checked against the task registry.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from pathlib import Path

import numpy as np

from algos.core.errors import DatasetError
from algos.core.files import dataset_file
from algos.core.performance import read_performance
from algos.core.tasks import get_task
from algos.data.datasets import Dataset, Trajectory, load_dataset

PREFIX = "minari:"  # common.demos: minari:<dataset id>
ROOT_VARIABLE = "MINARI_DATASETS_PATH"


def dataset_id(task: str, mode: str = "deterministic") -> str:
    return f"dpig-repro/{task}/expert-v0" if mode == "deterministic" else f"dpig-repro/{task}/expert-{mode}-v0"


@contextlib.contextmanager
def minari_root(root: Path | str | None):
    """Minari's local datasets root set to ``root`` inside the block (unchanged if None)."""
    if root is None:
        yield
        return
    before = os.environ.get(ROOT_VARIABLE)
    os.environ[ROOT_VARIABLE] = str(Path(root).resolve())
    try:
        yield
    finally:
        if before is None:
            os.environ.pop(ROOT_VARIABLE)
        else:
            os.environ[ROOT_VARIABLE] = before


def _sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def export_minari(task: str, root: Path | str, mode: str = "deterministic", experts_root: Path | str = "experts") -> str:
    """Write ``task``'s expert dataset (every trajectory, in order) as a local Minari dataset under
    ``root``, replacing an earlier export; returns its id."""
    import minari
    from minari.data_collector import EpisodeBuffer

    spec, expert_dir = get_task(task), Path(experts_root) / task
    path = dataset_file(expert_dir, mode)
    data = load_dataset(path, task, spec.max_dataset_size, mode)
    performance = read_performance(expert_dir)
    episodes = []
    for i, (traj, seed) in enumerate(zip(data.trajectories, np.load(path)["seeds"])):
        steps = len(traj.acts)
        ends = np.zeros(steps, dtype=bool)
        episodes.append(EpisodeBuffer(id=i, seed=int(seed), observations=traj.obs, actions=traj.acts,
                                      rewards=traj.rews, terminations=np.r_[ends[:-1], traj.terminated],
                                      truncations=np.r_[ends[:-1], traj.truncated]))
    name = dataset_id(task, mode)
    with minari_root(root):
        if name in minari.list_local_datasets():
            minari.delete_dataset(name)
        dataset = minari.create_dataset_from_buffers(
            name, episodes, env=spec.env_id, eval_env=spec.env_id, algorithm_name=f"TRPO expert (sb3-contrib), {mode} actions",
            code_permalink="dpig-repro: python -m algos export-minari", author="dpig-repro",
            ref_min_score=float(performance["random"]["mean"]), ref_max_score=float(performance["expert"]["mean"]),
            description=(f"The dpig-repro expert dataset of {spec.env_id}: {len(episodes)} trajectories of the "
                         f"TRPO expert ({mode} actions), the file {path.name} in episode order."),
            requirements=["gymnasium[mujoco]==1.4.0", "mujoco==4.0.0"])
        dataset.storage.update_metadata({"dpig_repro": json.dumps({
            "task": task, "policy_mode": mode, "expert_sha256": data.meta["expert_sha256"],
            "dataset_file": path.name, "dataset_sha256": _sha256(path), "seeds": data.meta["seeds"],
            **{f"{who}_return": {k: performance[who][k] for k in ("mean", "std", "n")} for who in ("expert", "random")}},
            sort_keys=True)})
    return name


def minari_hash(name: str) -> str:
    """sha256 over the files of the local Minari dataset ``name`` (names and bytes, in name order)."""
    from minari.storage import get_dataset_path

    folder = Path(get_dataset_path(name))
    digest = hashlib.sha256()
    for file in sorted(p for p in folder.rglob("*") if p.is_file()):
        digest.update(str(file.relative_to(folder)).encode())
        digest.update(file.read_bytes())
    return digest.hexdigest()


def load_minari(name: str, task: str, n: int) -> Dataset:
    """The first ``n`` episodes of the local Minari dataset ``name`` as a ``Dataset`` of ``task``;
    a dataset of another environment, of other observation or action sizes, or with fewer episodes
    is refused, naming what differs."""
    import minari

    spec = get_task(task)
    if name not in minari.list_local_datasets():
        root = os.environ.get(ROOT_VARIABLE, "~/.minari/datasets")
        raise DatasetError(f"Minari dataset {name!r} is not in the local root {root} (set {ROOT_VARIABLE}); "
                           f"export one with `python -m algos export-minari --task {task} --root DIR`")
    dataset = minari.load_dataset(name)
    env_spec = dataset.spec.env_spec
    found = {"environment": env_spec.id if env_spec else None,
             "observation shape": dataset.observation_space.shape, "action shape": dataset.action_space.shape}
    wanted = {"environment": spec.env_id, "observation shape": (spec.obs_dim,), "action shape": (spec.act_dim,)}
    differ = [f"{key} {found[key]} (the task's: {wanted[key]})" for key in wanted if found[key] != wanted[key]]
    if differ:
        raise DatasetError(f"Minari dataset {name!r} does not fit task {task}: {'; '.join(differ)}")
    if dataset.total_episodes < n:
        raise DatasetError(f"Minari dataset {name!r}: asked for {n} trajectories, it holds {dataset.total_episodes}")
    trajectories = tuple(
        Trajectory(np.asarray(e.observations, np.float32), np.asarray(e.actions, np.float32),
                   np.asarray(e.rewards, np.float64), bool(e.terminations[-1]), bool(e.truncations[-1]))
        for e in dataset.iterate_episodes(range(n)))
    return Dataset(task, trajectories, {"task": task, "minari_id": name, "minari_sha256": minari_hash(name)})
