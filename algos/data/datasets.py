"""Expert datasets: sampled once per task at its largest size; smaller sizes are the first n trajectories.

A dataset file (``.npz``, written with fixed zip timestamps so that regenerating it on the same kind
of CPU gives the same bytes: ``dataset_sha256``) holds, over n trajectories with lengths T_i:

- ``obs``: raw observations, float32, (sum(T_i + 1), obs_dim): each trajectory's T_i + 1 states;
- ``acts``: the executed (clipped) actions, float32, (sum T_i, act_dim);
- ``rews``: rewards, float64, (sum T_i,);
- ``lengths``, ``seeds``: int64, (n,); ``returns``: float64, (n,);
- ``terminated``, ``truncated``: bool, (n,): how each trajectory ended;
- ``meta``: a JSON string (task, env id, policy mode, sha256 of the expert files, seeds).
"""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from algos.core.errors import DatasetError
from algos.core.files import atomic_write_bytes
from algos.core.performance import expert_hash
from algos.core.tasks import Task, get_task, make_env
from algos.data.experts import load_expert

ARRAYS = {  # name -> (dtype, per-row shape given the task)
    "obs": (np.float32, lambda t: (t.obs_dim,)),
    "acts": (np.float32, lambda t: (t.act_dim,)),
    "rews": (np.float64, lambda t: ()),
    "lengths": (np.int64, lambda t: ()),
    "seeds": (np.int64, lambda t: ()),
    "returns": (np.float64, lambda t: ()),
    "terminated": (np.bool_, lambda t: ()),
    "truncated": (np.bool_, lambda t: ()),
}


@dataclass(frozen=True)
class Trajectory:
    """One expert trajectory: ``obs`` (T + 1, obs_dim), ``acts`` (T, act_dim), ``rews`` (T,)."""

    obs: np.ndarray
    acts: np.ndarray
    rews: np.ndarray
    terminated: bool
    truncated: bool

    def __post_init__(self):
        if len(self.obs) != len(self.acts) + 1 or len(self.rews) != len(self.acts):
            raise DatasetError(f"trajectory with {len(self.obs)} states, {len(self.acts)} actions and "
                               f"{len(self.rews)} rewards: expected T + 1, T and T")

    @property
    def ret(self) -> float:
        return float(self.rews.sum())


@dataclass(frozen=True)
class Dataset:
    """The first ``n`` trajectories of a task's expert dataset."""

    task: str
    trajectories: tuple[Trajectory, ...]
    meta: dict

    def __len__(self) -> int:
        return len(self.trajectories)

    def states_actions(self) -> tuple[np.ndarray, np.ndarray]:
        """All state-action pairs: states (sum T_i, obs_dim), actions (sum T_i, act_dim), float32."""
        states = np.concatenate([t.obs[:-1] for t in self.trajectories])
        actions = np.concatenate([t.acts for t in self.trajectories])
        return states, actions


def _npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, array in arrays.items():
            member = io.BytesIO()
            np.lib.format.write_array(member, np.ascontiguousarray(array), allow_pickle=False)
            zf.writestr(zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0)),
                        member.getvalue(), compress_type=zipfile.ZIP_DEFLATED)
    return buf.getvalue()


def sample_dataset(task: str, expert_dir: Path | str, out: Path | str, n: int | None = None,
                   seed: int = 300000, deterministic: bool = True) -> Path:
    """Sample ``n`` (default: the task's largest ds) expert trajectories; trajectory i uses seed + i."""
    spec = get_task(task)
    n = n or spec.max_dataset_size
    expert = load_expert(expert_dir)
    if not deterministic:  # the TRPO policy's Gaussian noise is drawn from torch's global stream
        torch.manual_seed(seed)
    env = make_env(task)
    obs, acts, rews, lengths, returns, terms, truncs = [], [], [], [], [], [], []
    for i in range(n):
        o, _ = env.reset(seed=seed + i)
        ep_obs, ep_acts, ep_rews = [o], [], []
        while True:
            a = expert.act(o, deterministic).astype(np.float32)
            o, r, term, trunc, _ = env.step(a)
            ep_obs.append(o), ep_acts.append(a), ep_rews.append(r)
            if term or trunc:
                break
        obs += ep_obs
        acts += ep_acts
        rews += ep_rews
        lengths.append(len(ep_acts)), returns.append(float(np.sum(ep_rews)))
        terms.append(bool(term)), truncs.append(bool(trunc))
    meta = {"task": task, "env_id": spec.env_id, "n": n,
            "policy_mode": "deterministic" if deterministic else "stochastic",
            "expert_sha256": expert_hash(expert_dir), "seeds": [seed, seed + n - 1]}
    arrays = {"obs": np.asarray(obs, np.float32), "acts": np.asarray(acts, np.float32),
              "rews": np.asarray(rews, np.float64), "lengths": np.asarray(lengths, np.int64),
              "seeds": np.arange(seed, seed + n, dtype=np.int64),
              "returns": np.asarray(returns, np.float64), "terminated": np.asarray(terms),
              "truncated": np.asarray(truncs), "meta": np.array(json.dumps(meta, sort_keys=True))}
    atomic_write_bytes(out, _npz_bytes(arrays))
    return Path(out)


def _check_array(path: Path, data, name: str, spec: Task, rows: int) -> np.ndarray:
    if name not in data:
        raise DatasetError(f"{path}: required array {name!r} is missing")
    dtype, row_shape = ARRAYS[name]
    array = data[name]
    if array.dtype != dtype:
        raise DatasetError(f"{path}: {name!r} has dtype {array.dtype}, expected {np.dtype(dtype)}")
    if array.shape != (rows, *row_shape(spec)):
        raise DatasetError(f"{path}: {name!r} has shape {array.shape}, expected {(rows, *row_shape(spec))}")
    if array.dtype.kind == "f" and not np.isfinite(array).all():
        raise DatasetError(f"{path}: {name!r} holds non-finite values")
    return array


def _existing(path: Path | str, task: str, mode: str) -> Path:
    path = Path(path)
    if not path.is_file():
        flag = "" if mode == "deterministic" else f" --mode {mode}"
        raise DatasetError(f"dataset {path} is missing; sample it with `python -m algos demos --task {task}{flag}`")
    return path


def dataset_sha256(path: Path | str, task: str, mode: str = "deterministic") -> str:
    """sha256 of the dataset file's bytes. Sampling gives the same bytes again on the same kind of CPU,
    not on another: the expert's float32 products round differently there, and on a task whose
    dynamics amplify that (Hopper, Humanoid) the trajectories part (docs/reference.md)."""
    return hashlib.sha256(_existing(path, task, mode).read_bytes()).hexdigest()


def load_dataset(path: Path | str, task: str, n: int, mode: str = "deterministic") -> Dataset:
    """The first ``n`` trajectories of the dataset at ``path``, checked against the task registry and
    the policy ``mode`` (deterministic or stochastic) the run's config asks for."""
    path, spec = _existing(path, task, mode), get_task(task)
    try:
        data = dict(np.load(path, allow_pickle=False))
        meta = json.loads(str(data["meta"].reshape(-1)[0]))
    except Exception as err:  # a truncated or foreign file can fail in many ways inside numpy/zipfile
        raise DatasetError(f"{path}: not a readable dataset file ({err!r})") from None
    if meta.get("task") != task:
        raise DatasetError(f"{path}: dataset of task {meta.get('task')!r}, asked for {task!r}")
    if meta.get("policy_mode") != mode:
        raise DatasetError(f"{path}: sampled with the {meta.get('policy_mode')!r} expert policy, but the run's "
                           f"config asks for common.demos: {mode}")
    lengths = data.get("lengths")
    if lengths is None or lengths.ndim != 1:
        raise DatasetError(f"{path}: required array 'lengths' is missing or not 1-D")
    total = len(lengths)
    if not 1 <= n <= total:
        raise DatasetError(f"{path}: asked for {n} trajectories, the file holds {total}")
    arrays = {name: _check_array(path, data, name, spec, rows) for name, rows in (
        ("obs", int(lengths.sum()) + total), ("acts", int(lengths.sum())), ("rews", int(lengths.sum())),
        ("lengths", total), ("returns", total), ("terminated", total), ("truncated", total))}
    ends = np.cumsum(lengths)
    trajectories = tuple(
        Trajectory(arrays["obs"][e - l + i:e + i + 1], arrays["acts"][e - l:e], arrays["rews"][e - l:e],
                   bool(arrays["terminated"][i]), bool(arrays["truncated"][i]))
        for i, (l, e) in enumerate(zip(lengths[:n], ends[:n])))
    return Dataset(task, trajectories, meta)
