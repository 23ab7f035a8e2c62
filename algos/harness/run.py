"""One training run = one directory: ``results/<preset>/<task>/ds<N>/<algo>/seed<K>/``.

It holds the resolved ``config.yaml``, ``log.csv`` (written when the run ends), the final policy
``policy.pt``, and while running ``progress.csv`` and ``checkpoint.pt``. Ours-family runs of one task
and ds may train as one batch in one process (``run_batch``); each keeps its own directory, and its
``config.yaml`` records the batch (``batch: {size: K, members: [...]}``).
"""

from __future__ import annotations

import importlib
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import torch
import yaml

from algos.core.config import SECTION, run_config
from algos.core.errors import ConfigError, TrainingDiverged
from algos.core.files import atomic_write_text, dataset_file, run_dir
from algos.core.performance import prr, read_performance
from algos.core.registry import METHODS
from algos.data.datasets import dataset_sha256, load_dataset
from algos.data.experts import rollout_episodes
from algos.data.inputs import coordinate_kinds
# common.demos: minari:<id>, a local Minari dataset
from algos.data.minari_io import PREFIX as MINARI, load_minari, minari_hash
from algos.harness.context import float_mode
from algos.harness.precision import bfloat16_missing

# may differ between a run and its resumption: the dataset's hash is checked on its own (configs written
# before it was recorded have none), and the preset's deviations are words about the settings, not settings
NOT_COMPARED = ("threads", "batch", "demos_sha256", "deviations")
# keys added since runs were first written, as those runs had them
LATER_KEYS = {"precision": "float32", "episode_constant": "data"}
# what the members of a batch may differ in: a member whose budget ends first leaves the batch
BATCH_MAY_DIFFER = ("algo", "seed", "dpig.obs_norm", "dpig.max_interactions", "dpig.episodes")
# A finished member's log.csv, copied when another member of its batch diverged: Snakemake deletes a
# failed job's outputs, and the rerun restores the copy instead of training the member again.
KEPT_LOG = "log.kept.csv"


def run_dataset(cfg: dict):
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


def _check_same_config(path: Path, cfg: dict) -> None:
    old = {**LATER_KEYS, **yaml.safe_load(path.read_text())}
    if old.get("demos_sha256", cfg["demos_sha256"]) != cfg["demos_sha256"]:
        raise ConfigError(f"{path}: the run started on another dataset (demos_sha256 {old['demos_sha256']}) than "
                          f"the {cfg['demos']} dataset of {cfg['task']} now there ({cfg['demos_sha256']}); one "
                          f"sampled on another kind of CPU differs (docs/reference.md). Put the run's dataset "
                          f"back, or remove the run directory to start it again")
    changed = sorted(k for k in set(old) | set(cfg) if k not in NOT_COMPARED and old.get(k) != cfg.get(k))
    if changed == ["episode_constant"] and not (coordinate_kinds(run_dataset(cfg)) == "per_episode").any():
        return  # the rule for per-episode coordinates changes no input of a dataset without them
    if changed:
        raise ConfigError(f"{path} was written with other settings (differing keys: {changed}); "
                          f"remove the run directory to start it again")


def run(algo: str, task: str, ds: int, seed: int, preset: str, out: Path | None = None,
        threads: int = 1, overrides: list[str] = (), experts_root: Path | None = None) -> Path:
    """Train ``algo`` on ``task`` with ``ds`` expert trajectories; resume or skip as the directory says."""
    return run_batch([(algo, seed)], task, ds, preset, [out], threads, overrides, experts_root)[0]


def _flat(tree: dict, prefix: str = "") -> dict:
    flat = {}
    for key, value in tree.items():
        if isinstance(value, dict):
            flat.update(_flat(value, f"{prefix}{key}."))
        else:
            flat[f"{prefix}{key}"] = value
    return flat


def check_precision(cfg: dict) -> None:
    """Refuse ``common.precision: bfloat16`` where it is not implemented or the hardware has no native
    bfloat16 products (emulated, they would be slower than float32), naming what is missing."""
    if cfg.get("precision", "float32") != "bfloat16":
        return
    if SECTION[cfg["algo"]] != "dpig":
        raise ConfigError(f"common.precision: bfloat16 is implemented for the Ours family (ours, ours_nossf, "
                          f"ours_int) only, not {cfg['algo']}; use --set common.precision=float32")
    if cfg["dpig"]["reward_grad_penalty"] > 0:
        raise ConfigError("common.precision: bfloat16 with dpig.reward_grad_penalty > 0: the penalty's double "
                          "backward is float32 only; use --set common.precision=float32")
    missing = bfloat16_missing(cfg["device"])
    if missing:
        raise ConfigError(f"common.precision: bfloat16 needs native bfloat16 matrix products, and {missing}; "
                          f"use --set common.precision=float32")


def check_batchable(cfgs: list[dict]) -> None:
    """Refuse a batch whose runs are not all Ours-family runs that differ only in ``BATCH_MAY_DIFFER``,
    naming the key that differs."""
    tag = lambda c: f"{c['algo']} seed{c['seed']}"  # noqa: E731
    for cfg in cfgs:
        if not METHODS[cfg["algo"]].batched:
            batched = ", ".join(name for name, m in METHODS.items() if m.batched)
            raise ConfigError(f"only the methods config/methods.yaml marks batched ({batched}) train as a batch; "
                              f"not {cfg['algo']}")
    first = _flat(cfgs[0])
    for cfg in cfgs[1:]:
        flat = _flat(cfg)
        differ = sorted(k for k in first.keys() | flat.keys()
                        if k not in BATCH_MAY_DIFFER and first.get(k) != flat.get(k))
        if differ:
            raise ConfigError(f"the runs of a batch may differ only in {', '.join(BATCH_MAY_DIFFER)}; "
                              f"{tag(cfgs[0])} and {tag(cfg)} differ in {', '.join(differ)}")
    seen = [tag(c) for c in cfgs]
    if len(set(seen)) < len(seen):
        raise ConfigError(f"a batch lists a run twice: {sorted(t for t in set(seen) if seen.count(t) > 1)}")


def _drop_kept_logs(dirs: list[Path]) -> None:
    """The batch has finished: its members' kept copies of log.csv are no longer needed."""
    for out in dirs:
        (out / KEPT_LOG).unlink(missing_ok=True)


def run_batch(members: list[tuple[str, int]], task: str, ds: int, preset: str,
              outs: list[Path | None] | None = None, threads: int = 1, overrides: list[str] = (),
              experts_root: Path | None = None, member_overrides: list[list[str]] | None = None) -> list[Path]:
    """Train the runs ``members`` ((algo, seed) pairs) of one task and ds in one process: one run of any
    method, or several runs of batched methods (the Ours family) as one batch (the module's ``train_batch``) that may differ
    only in ``BATCH_MAY_DIFFER`` (algo, seed, obs_norm and budget). Each run has its own directory (``outs``, default
    ``run_dir``), resumed or skipped as it says; each run's config.yaml records the batch.

    :param overrides: ``--set KEY=VALUE`` for every run; ``member_overrides``: more for each run.
    """
    outs = outs or [None] * len(members)
    member_overrides = member_overrides or [[] for _ in members]
    cfgs = [run_config(preset, algo, task, ds, seed, [*overrides, *extra])
            for (algo, seed), extra in zip(members, member_overrides)]
    if len(cfgs) > 1:
        check_batchable(cfgs)
    dirs = [Path(out or run_dir(preset, task, ds, algo, seed)) for out, (algo, seed) in zip(outs, members)]
    todo, digest = [], None
    for cfg, out in zip(cfgs, dirs):
        if (out / KEPT_LOG).is_file() and (out / "policy.pt").is_file() and not (out / "log.csv").exists():
            shutil.copyfile(out / KEPT_LOG, out / "log.csv")
            print(f"[{cfg['algo']} {task} ds{ds} seed{cfg['seed']}] restored its log.csv from {KEPT_LOG}")
        if experts_root is not None:
            cfg["experts_root"] = str(experts_root)
        cfg["threads"] = threads
        check_precision(cfg)
        if cfg["device"] == "cuda" and not torch.cuda.is_available():
            raise ConfigError("device: cuda was asked for, but torch sees no CUDA device")
        if (out / "log.csv").exists() and (out / "policy.pt").exists():
            print(f"[{cfg['algo']} {task} ds{ds} seed{cfg['seed']}] {out} is finished; nothing to do")
            continue
        if digest is None:  # the members of a batch share their expert and dataset
            performance = read_performance(Path(cfg["experts_root"]) / task)
            digest = run_dataset_sha256(cfg)
        cfg["demos_sha256"] = digest  # the dataset's bytes, so that a resume refuses another one
        if (out / "config.yaml").exists():
            _check_same_config(out / "config.yaml", cfg)
        todo.append((cfg, out))
    if not todo:
        _drop_kept_logs(dirs)
        return dirs
    for cfg, out in todo:
        if METHODS[cfg["algo"]].batched:  # cpu_time_s is a share of the batch's (algos.harness.context.TrainingClock)
            cfg["batch"] = {"size": len(todo), "members": [f"{c['algo']} seed{c['seed']}" for c, _ in todo]}
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "config.yaml", yaml.safe_dump(cfg, sort_keys=False))
    cfg = todo[0][0]
    dataset = run_dataset(cfg)
    torch.set_num_threads(threads)
    method = METHODS[cfg["algo"]]
    module = importlib.import_module(method.module)
    with float_mode(cfg["flush_denormal"]):
        if not method.batched:
            module.train(cfg, todo[0][1], dataset, performance)
            return dirs
        try:
            module.train_batch([c for c, _ in todo], [out for _, out in todo], dataset, performance)
        except TrainingDiverged:
            for _, out in todo:
                if (out / "log.csv").is_file():
                    shutil.copyfile(out / "log.csv", out / KEPT_LOG)
            raise
        _drop_kept_logs(dirs)
    return dirs


def load_policy(out: Path):
    """obs (obs_dim,) -> action (act_dim,) of the final policy of the finished run directory ``out``."""
    out = Path(out)
    missing = [name for name in ("config.yaml", "log.csv", "policy.pt") if not (out / name).exists()]
    if missing:
        raise FileNotFoundError(f"{out} is not a finished run directory: no {', '.join(missing)}")
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    return importlib.import_module(METHODS[cfg["algo"]].module).load_policy(out, cfg), cfg


def evaluate_run(out: Path, episodes: int | None = None, seed: int | None = None) -> dict:
    """Evaluate a finished run's final policy; by default with its own evaluation episodes and seeds,
    which reproduces the last row of its ``log.csv``.

    Returns the returns, their mean and PRR, the episodes' lengths, how many the task ended (a fall)
    before the time limit, the fraction of the policy's action coordinates at a bound over all its
    steps, and the last logged mean return.
    """
    act, cfg = load_policy(out)
    episodes, seed = episodes or cfg["eval_episodes"], cfg["eval_seed"] if seed is None else seed
    module = importlib.import_module(METHODS[cfg["algo"]].module)
    with float_mode(cfg.get("flush_denormal", False)):  # runs from before the setting kept denormals
        if hasattr(module, "rollout_policy"):  # a method that evaluates its own way (the Ours family)
            played = module.rollout_policy(Path(out), cfg, episodes, seed)
        else:
            played = rollout_episodes(cfg["task"], act, episodes, seed)
    performance = read_performance(Path(cfg["experts_root"]) / cfg["task"])
    last = pd.read_csv(Path(out) / "log.csv").iloc[-1]
    returns = [e.ret for e in played]
    mean = float(np.mean(returns))
    return {"returns": returns, "return_mean": mean, "prr": prr(mean, performance),
            "lengths": [e.length for e in played], "terminated": sum(e.terminated for e in played),
            "at_bound": sum(e.at_bound * e.length for e in played) / sum(e.length for e in played),
            "logged_return_mean": float(last["return_mean"]), "episodes": episodes, "seed": seed}
