"""The run dispatcher: a run's method module, named by the registry (``config/methods.yaml``), trained,
loaded and replayed. It sits above the methods; ``algos.harness.run`` does the run directory's
bookkeeping around the calls (one run = one directory, ``results/<preset>/<task>/ds<N>/<algo>/seed<K>/``).

A method's module declares ``Settings``, the frozen dataclass of its settings section, and defines
``train(settings, run_dir, dataset, performance)`` (a batched one ``train_batch(settings, run_dirs,
dataset, performance)``, ``settings`` a list) and ``load_policy(run_dir, settings)``, and may define
``rollout_policy(run_dir, settings, episodes, seed)`` and ``check_bfloat16(settings)``
(docs/adding-a-method.md). The dispatcher builds each run's ``RunSettings`` (``algos.core.settings``)
once from its resolved config, which stays a dict where it is recorded and compared.
"""

from __future__ import annotations

import importlib
from dataclasses import is_dataclass
from pathlib import Path
from types import ModuleType

import torch

from algos.core.errors import ConfigError
from algos.core.registry import METHODS
from algos.core.settings import RunSettings
from algos.data.experts import rollout_episodes
from algos.data.run_data import run_dataset
from algos.harness.context import float_mode
from algos.harness.run import evaluation, finished_run_config, keeping_finished_logs, prepare_batch


def method_module(algo: str) -> ModuleType:
    """The module of the registry's method ``algo``."""
    return importlib.import_module(METHODS[algo].module)


def section_settings(algo: str) -> type:
    """The frozen dataclass of ``algo``'s settings section: its module's ``Settings``."""
    module, section = method_module(algo), METHODS[algo].section
    found = getattr(module, "Settings", None)
    if not (is_dataclass(found) and found.__dataclass_params__.frozen):
        raise ConfigError(f"{module.__name__} (method {algo!r}) declares no Settings, the frozen dataclass of its "
                          f"section {section!r} (docs/adding-a-method.md); found {found!r}")
    return found


def run_settings(config: dict) -> RunSettings:
    """The typed settings of the resolved run config ``config`` (``algos.harness.run.prepare_batch``'s)."""
    return RunSettings.from_config(config, section_settings(config["algo"]))


def saved_settings(config: dict) -> RunSettings:
    """The typed settings of a run's ``config.yaml`` read back (``RunSettings.from_saved``: the keys
    added since it was written take the values its run had)."""
    return RunSettings.from_saved(config, section_settings(config["algo"]))


def _check_bfloat16(config: dict) -> None:
    """The method's own refusal of bfloat16 settings it cannot train, if its module has one."""
    check = getattr(method_module(config["algo"]), "check_bfloat16", None)
    if check is not None:
        check(run_settings(config))


def run(algo: str, task: str, ds: int, seed: int, preset: str, out: Path | None = None,
        threads: int = 1, overrides: list[str] = (), experts_root: Path | None = None) -> Path:
    """Train ``algo`` on ``task`` with ``ds`` expert trajectories; resume or skip as the directory says."""
    return run_batch([(algo, seed)], task, ds, preset, [out], threads, overrides, experts_root)[0]


def run_batch(members: list[tuple[str, int]], task: str, ds: int, preset: str,
              outs: list[Path | None] | None = None, threads: int = 1, overrides: list[str] = (),
              experts_root: Path | None = None, member_overrides: list[list[str]] | None = None) -> list[Path]:
    """Train the runs ``members`` ((algo, seed) pairs) of one task and ds in one process: one run of any
    method, or several runs of batched methods (the Ours family) as one batch (the module's
    ``train_batch``) that may differ only in algo, seed and their methods' ``batch_may_differ`` (obs_norm
    and budget). Each run has its own directory (``outs``, default ``run_dir``), resumed or skipped as it
    says; each run's config.yaml records the batch. Returns every run's directory.

    :param overrides: ``--set KEY=VALUE`` for every run; ``member_overrides``: more for each run.
    """
    batch = prepare_batch(members, task, ds, preset, outs, threads, overrides, experts_root, member_overrides,
                          _check_bfloat16)
    if not batch.todo:
        return batch.dirs
    settings = [run_settings(config) for config, _ in batch.todo]
    outs = [out for _, out in batch.todo]
    dataset = run_dataset(batch.todo[0][0])
    torch.set_num_threads(threads)
    first = settings[0]
    module = method_module(first.algo)
    with float_mode(first.common.flush_denormal):
        if not METHODS[first.algo].batched:
            module.train(first, outs[0], dataset, batch.performance)
            return batch.dirs
        with keeping_finished_logs(batch):
            module.train_batch(settings, outs, dataset, batch.performance)
    return batch.dirs


def load_policy(out: Path):
    """obs (obs_dim,) -> action (act_dim,) of the final policy of the finished run directory ``out``,
    and the run's settings."""
    out = Path(out)
    settings = saved_settings(finished_run_config(out))
    return method_module(settings.algo).load_policy(out, settings), settings


def evaluate_run(out: Path, episodes: int | None = None, seed: int | None = None) -> dict:
    """Evaluate a finished run's final policy; by default with its own evaluation episodes and seeds,
    which reproduces the last row of its ``log.csv``.

    Returns the returns, their mean and PRR, the episodes' lengths, how many the task ended (a fall)
    before the time limit, the fraction of the policy's action coordinates at a bound over all its
    steps, and the last logged mean return (``algos.harness.run.evaluation``).
    """
    act, settings = load_policy(out)
    common = settings.common
    episodes, seed = episodes or common.eval_episodes, common.eval_seed if seed is None else seed
    module = method_module(settings.algo)
    with float_mode(common.flush_denormal):
        if hasattr(module, "rollout_policy"):  # a method that evaluates its own way (the Ours family)
            played = module.rollout_policy(Path(out), settings, episodes, seed)
        else:
            played = rollout_episodes(settings.task, act, episodes, seed)
    return evaluation(Path(out), settings, played, episodes, seed)
