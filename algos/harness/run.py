"""One training run = one directory: ``results/<preset>/<task>/ds<N>/<algo>/seed<K>/``.

It holds the resolved ``config.yaml``, ``log.csv`` (written when the run ends), the final policy
``policy.pt``, and while running ``progress.csv`` and ``checkpoint.pt``. Runs of batched methods
(config/methods.yaml) of one task and ds may train as one batch in one process; each keeps its own
directory, and its ``config.yaml`` records the batch (``batch: {size: K, members: [...], sizes: [...]}``,
sizes: the K of each process a resumed run trained in).

This module does a run's bookkeeping around its method's code, which the dispatcher (``algos.run``)
calls: the runs' configs resolved, checked and recorded, finished runs skipped and resumed ones checked
(``prepare_batch``), a batch's finished logs kept when another member diverges
(``keeping_finished_logs``), and a finished run's config and the summary of its replayed evaluation.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd
import torch
import yaml

from algos.core.config import run_config
from algos.core.errors import ConfigError, TrainingDiverged
from algos.core.files import CHECKPOINT, atomic_write_text, run_dir
from algos.core.machine import NOT_RECORDED, cpu_kind, machines_after
from algos.core.performance import prr, read_performance
from algos.core.registry import METHODS
from algos.core.settings import LATER_KEYS, RunSettings, batch_after
from algos.data.experts import Episode
from algos.data.inputs import coordinate_kinds
from algos.data.run_data import run_dataset, run_dataset_sha256
from algos.harness.precision import bfloat16_missing

# may differ between a run and its resumption: the dataset's hash is checked on its own (configs written
# before it was recorded have none), the preset's deviations are words about the settings, not settings,
# and a run may resume on another kind of CPU (its machines list them)
NOT_COMPARED = ("threads", "batch", "demos_sha256", "deviations", "machines")
# A finished member's log.csv, copied when another member of its batch diverged: Snakemake deletes a
# failed job's outputs, and the rerun restores the copy instead of training the member again.
KEPT_LOG = "log.kept.csv"


class Batch(NamedTuple):
    """The runs of one ``prepare_batch``: what the dispatcher trains."""

    dirs: list[Path]  # every run's directory, in the order of its members
    todo: list[tuple[dict, Path]]  # (config, directory) of each run to train, its config.yaml written
    performance: dict | None  # the task's experts/<task>/performance.json; None when nothing is to train


def _check_same_config(path: Path, cfg: dict) -> dict:
    """The resumed run's saved config, refused where its settings or dataset are not ``cfg``'s."""
    old = {**LATER_KEYS, **yaml.safe_load(path.read_text())}
    if old.get("demos_sha256", cfg["demos_sha256"]) != cfg["demos_sha256"]:
        raise ConfigError(f"{path}: the run started on another dataset (demos_sha256 {old['demos_sha256']}) than "
                          f"the {cfg['demos']} dataset of {cfg['task']} now there ({cfg['demos_sha256']}); one "
                          f"sampled on another kind of CPU differs (docs/reference.md). Put the run's dataset "
                          f"back, or remove the run directory to start it again")
    changed = sorted(k for k in set(old) | set(cfg) if k not in NOT_COMPARED and old.get(k) != cfg.get(k))
    if changed == ["episode_constant"] and not (coordinate_kinds(run_dataset(cfg)) == "per_episode").any():
        return old  # the rule for per-episode coordinates changes no input of a dataset without them
    if changed:
        raise ConfigError(f"{path} was written with other settings (differing keys: {changed}); "
                          f"remove the run directory to start it again")
    return old


def _flat(tree: dict, prefix: str = "") -> dict:
    flat = {}
    for key, value in tree.items():
        if isinstance(value, dict):
            flat.update(_flat(value, f"{prefix}{key}."))
        else:
            flat[f"{prefix}{key}"] = value
    return flat


def check_precision(cfg: dict, check_bfloat16: Callable[[dict], None]) -> None:
    """Refuse ``common.precision: bfloat16`` where it is not implemented (a method the registry does not
    mark ``bfloat16``, or settings its module's ``check_bfloat16`` refuses) or the hardware has no native
    bfloat16 products (emulated, they would be slower than float32), naming what is missing."""
    if cfg.get("precision", "float32") != "bfloat16":
        return
    if not METHODS[cfg["algo"]].bfloat16:
        marked = ", ".join(name for name, m in METHODS.items() if m.bfloat16)
        raise ConfigError(f"common.precision: bfloat16 is implemented only for the methods config/methods.yaml "
                          f"marks bfloat16 ({marked}), not {cfg['algo']}; use --set common.precision=float32")
    check_bfloat16(cfg)
    missing = bfloat16_missing(cfg["device"])
    if missing:
        raise ConfigError(f"common.precision: bfloat16 needs native bfloat16 matrix products, and {missing}; "
                          f"use --set common.precision=float32")


def check_batchable(cfgs: list[dict]) -> None:
    """Refuse a batch whose runs are not all runs of batched methods that differ only in algo, seed and
    their methods' ``batch_may_differ`` (config/methods.yaml), naming the key that differs."""
    tag = lambda c: f"{c['algo']} seed{c['seed']}"  # noqa: E731
    for cfg in cfgs:
        if not METHODS[cfg["algo"]].batched:
            batched = ", ".join(name for name, m in METHODS.items() if m.batched)
            raise ConfigError(f"only the methods config/methods.yaml marks batched ({batched}) train as a batch; "
                              f"not {cfg['algo']}")
    may_differ = ("algo", "seed", *dict.fromkeys(k for c in cfgs for k in METHODS[c["algo"]].batch_keys))
    first = _flat(cfgs[0])
    for cfg in cfgs[1:]:
        flat = _flat(cfg)
        differ = sorted(k for k in first.keys() | flat.keys() if k not in may_differ and first.get(k) != flat.get(k))
        if differ:
            raise ConfigError(f"the runs of a batch may differ only in {', '.join(may_differ)}; "
                              f"{tag(cfgs[0])} and {tag(cfg)} differ in {', '.join(differ)}")
    seen = [tag(c) for c in cfgs]
    if len(set(seen)) < len(seen):
        raise ConfigError(f"a batch lists a run twice: {sorted(t for t in set(seen) if seen.count(t) > 1)}")


def _drop_kept_logs(dirs: list[Path]) -> None:
    """The batch has finished: its members' kept copies of log.csv are no longer needed."""
    for out in dirs:
        (out / KEPT_LOG).unlink(missing_ok=True)


def prepare_batch(members: list[tuple[str, int]], task: str, ds: int, preset: str, outs: list[Path | None] | None,
                  threads: int, overrides: list[str], experts_root: Path | None,
                  member_overrides: list[list[str]] | None, check_bfloat16: Callable[[dict], None]) -> Batch:
    """Resolve and check the configs of the runs ``members`` ((algo, seed) pairs) of one task and ds, and
    write the ``config.yaml`` of each run to train. Several runs must be runs of batched methods that
    may differ only as ``check_batchable`` says. Each run has its own directory (``outs``, default
    ``run_dir``); a finished one is skipped, a resumed one must have the same settings and dataset.

    :param overrides: ``--set KEY=VALUE`` for every run; ``member_overrides``: more for each run.
    :param check_bfloat16: the method's refusal of settings it cannot train in bfloat16 (``check_precision``).
    """
    outs = outs or [None] * len(members)
    member_overrides = member_overrides or [[] for _ in members]
    cfgs = [run_config(preset, algo, task, ds, seed, [*overrides, *extra])
            for (algo, seed), extra in zip(members, member_overrides)]
    if len(cfgs) > 1:
        check_batchable(cfgs)
    dirs = [Path(out or run_dir(preset, task, ds, algo, seed)) for out, (algo, seed) in zip(outs, members)]
    todo, earlier, digest, performance, cpu = [], [], None, None, cpu_kind()
    for cfg, out in zip(cfgs, dirs):
        if (out / KEPT_LOG).is_file() and (out / "policy.pt").is_file() and not (out / "log.csv").exists():
            shutil.copyfile(out / KEPT_LOG, out / "log.csv")
            print(f"[{cfg['algo']} {task} ds{ds} seed{cfg['seed']}] restored its log.csv from {KEPT_LOG}")
        if experts_root is not None:
            cfg["experts_root"] = str(experts_root)
        cfg["threads"] = threads
        check_precision(cfg, check_bfloat16)
        if cfg["device"] == "cuda" and not torch.cuda.is_available():
            raise ConfigError("device: cuda was asked for, but torch sees no CUDA device")
        if (out / "log.csv").exists() and (out / "policy.pt").exists():
            print(f"[{cfg['algo']} {task} ds{ds} seed{cfg['seed']}] {out} is finished; nothing to do")
            continue
        if digest is None:  # the members of a batch share their expert and dataset
            performance = read_performance(Path(cfg["experts_root"]) / task)
            digest = run_dataset_sha256(cfg)
        cfg["demos_sha256"] = digest  # the dataset's bytes, so that a resume refuses another one
        saved = _check_same_config(out / "config.yaml", cfg) if (out / "config.yaml").exists() else {}
        resumed = (out / CHECKPOINT).exists()  # (a run stopped before its first checkpoint starts afresh)
        cfg["machines"] = machines_after(saved.get("machines", [NOT_RECORDED]) if resumed else None, cpu)
        earlier.append(saved.get("batch") if resumed else None)  # the batches it trained in so far
        todo.append((cfg, out))
    if not todo:
        _drop_kept_logs(dirs)
    for (cfg, out), recorded in zip(todo, earlier):
        if METHODS[cfg["algo"]].batched:  # cpu_time_s is a share of the batch's (algos.harness.context.TrainingClock)
            cfg["batch"] = batch_after(recorded, [f"{c['algo']} seed{c['seed']}" for c, _ in todo])
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "config.yaml", yaml.safe_dump(cfg, sort_keys=False))
    return Batch(dirs, todo, performance)


@contextmanager
def keeping_finished_logs(batch: Batch) -> Iterator[None]:
    """Around a batch's training: if a member diverges, each member's log.csv written so far (a finished
    member's) is kept as ``KEPT_LOG``, which the rerun restores; once the batch finishes, the kept copies go."""
    try:
        yield
    except TrainingDiverged:
        for _, out in batch.todo:
            if (out / "log.csv").is_file():
                shutil.copyfile(out / "log.csv", out / KEPT_LOG)
        raise
    _drop_kept_logs(batch.dirs)


def finished_run_config(out: Path) -> dict:
    """The ``config.yaml`` of the finished run directory ``out``; an error naming the files it lacks."""
    missing = [name for name in ("config.yaml", "log.csv", "policy.pt") if not (out / name).exists()]
    if missing:
        raise FileNotFoundError(f"{out} is not a finished run directory: no {', '.join(missing)}")
    return yaml.safe_load((out / "config.yaml").read_text())


def evaluation(out: Path, settings: RunSettings, played: list[Episode], episodes: int, seed: int) -> dict:
    """What a replay of the finished run ``out`` (``settings``) gives from the ``played`` episodes (of
    the ``episodes`` asked for, from ``seed``): the returns, their mean and PRR, the episodes' lengths,
    how many the task ended (a fall) before the time limit, the fraction of the policy's action
    coordinates at a bound over all its steps, and the last logged mean return."""
    performance = read_performance(Path(settings.experts_root) / settings.task)
    last = pd.read_csv(out / "log.csv").iloc[-1]
    returns = [e.ret for e in played]
    mean = float(np.mean(returns))
    return {"returns": returns, "return_mean": mean, "prr": prr(mean, performance),
            "lengths": [e.length for e in played], "terminated": sum(e.terminated for e in played),
            "at_bound": sum(e.at_bound * e.length for e in played) / sum(e.length for e in played),
            "logged_return_mean": float(last["return_mean"]), "episodes": episodes, "seed": seed}
