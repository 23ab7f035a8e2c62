"""Presets: the one validated place where a run's settings come from.

A preset (``config/presets/<name>.yaml``) says what to run (tasks, dataset sizes, seeds, methods) and
with which settings; ``config/schema.yaml`` is its JSON schema. ``run_config`` resolves the settings of
one run: the preset's common keys, its section of the run's algorithm with the task's overrides applied,
and the command line's ``--set KEY=VALUE`` overrides, validated again after every change.
"""

from __future__ import annotations

import copy
from functools import cache

import jsonschema
import yaml

from algos.core.errors import ConfigError
from algos.core.files import ROOT
from algos.core.registry import METHODS
from algos.core.tasks import TASKS, get_task

CONFIG_DIR = ROOT / "config"
# From the method registry, config/methods.yaml (algos/core/registry.py)
ALGOS = tuple(METHODS)
DISPLAY_NAMES = {name: m.display for name, m in METHODS.items()}
SECTION = {name: m.section for name, m in METHODS.items()}
BEYOND_PAPER = tuple(name for name, m in METHODS.items() if m.beyond_paper)  # figures and tables say so


def default_preset() -> str:
    """The preset `snakemake` runs without ``--config preset=...`` (``config/config.yaml``): the one whose
    Figure 1 and ``paper_tables.md`` sit at the repository's top level (``report_paths``)."""
    return yaml.safe_load((CONFIG_DIR / "config.yaml").read_text())["preset"]


def report_paths(preset: str) -> tuple[str, str]:
    """Where a preset's ``paper_tables.md`` and figures go: the top level for the default preset, else
    under ``results/<preset>/``."""
    if preset == default_preset():
        return "paper_tables.md", "figures"
    return f"results/{preset}/paper_tables.md", f"results/{preset}/figures"


@cache
def _schema() -> dict:
    """config/schema.yaml, with the task registry's names as the enum of a task (the schema spells none)."""
    schema = yaml.safe_load((CONFIG_DIR / "schema.yaml").read_text())
    schema["definitions"]["task"]["enum"] = list(TASKS)
    return schema


def validate_preset(preset: dict, source: str) -> dict:
    """Check ``preset`` against the schema and the task registry; name the key that is wrong."""
    try:
        jsonschema.validate(preset, _schema())
    except jsonschema.ValidationError as err:
        where = ".".join(map(str, err.absolute_path)) or "(top level)"
        raise ConfigError(f"{source}: {where}: {err.message}") from None
    missing = sorted({SECTION[a] for a in preset["algos"]} - set(preset))
    if missing:
        raise ConfigError(f"{source}: {', '.join(missing)}: missing; the section of a method in algos")
    for task in preset["tasks"]:
        allowed = get_task(task).dataset_sizes
        sizes = preset["ds"].get(task)
        if not sizes:
            raise ConfigError(f"{source}: ds.{task}: missing; allowed sizes {list(allowed)}")
        bad = [n for n in sizes if n not in allowed]
        if bad:
            raise ConfigError(f"{source}: ds.{task}: {bad} not in the task's sizes {list(allowed)}")
    for i, cell in enumerate(preset.get("stopped", [])):
        if (cell["task"] not in preset["tasks"] or cell["ds"] not in preset["ds"][cell["task"]]
                or cell["algo"] not in preset["algos"] or not runs_on(cell["algo"], cell["task"])):
            raise ConfigError(f"{source}: stopped.{i}: {cell['algo']} on {cell['task']} ds {cell['ds']} is not a "
                              f"cell of the preset's grid (its tasks, ds and algos; MGAIL on Hopper only)")
    return preset


def runs_on(algo: str, task: str) -> bool:
    """Whether a preset's grid runs ``algo`` on ``task``: every method on every task, but MGAIL on Hopper
    only, as in the paper (Figure 2)."""
    return algo != "mgail" or task == "hopper"


def stopped_cells(preset: dict) -> dict[tuple[str, int, str], str]:
    """(task, ds, algo) -> why, for the cells of ``preset`` whose runs were stopped before their budget."""
    return {(c["task"], c["ds"], c["algo"]): c["why"] for c in preset.get("stopped", [])}


def load_preset(name: str) -> dict:
    """The validated preset ``name``; an unknown name lists the known ones."""
    path = CONFIG_DIR / "presets" / f"{name}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in (CONFIG_DIR / "presets").glob("*.yaml"))
        raise ConfigError(f"unknown preset {name!r}; known presets: {', '.join(known)}")
    return validate_preset(yaml.safe_load(path.read_text()), str(path))


def _set(tree: dict, dotted: str, value) -> None:
    keys = dotted.split(".")
    node = tree
    for key in keys[:-1]:
        if not isinstance(node.get(key), dict):
            raise ConfigError(f"override {dotted!r}: {key!r} is not a section")
        node = node[key]
    if keys[-1] not in node:
        raise ConfigError(f"override {dotted!r}: unknown key {keys[-1]!r}; known: {sorted(node)}")
    node[keys[-1]] = value


def _parse_value(raw: str):
    """A YAML value; YAML 1.1 reads ``3e-4`` as a string, so numbers are tried first."""
    try:
        return float(raw) if any(c in raw.lower() for c in ".e") else int(raw)
    except ValueError:
        return yaml.safe_load(raw)


def run_config(preset_name: str, algo: str, task: str, ds: int, seed: int,
               overrides: list[str] = ()) -> dict:
    """The resolved settings of one run, as written to its ``config.yaml``."""
    if algo not in ALGOS:
        raise ConfigError(f"--algo: unknown algorithm {algo!r}; known: {', '.join(ALGOS)}")
    spec = get_task(task)
    if ds not in spec.dataset_sizes:
        raise ConfigError(f"--ds: ds {ds} is not one of {task}'s dataset sizes {list(spec.dataset_sizes)}")
    preset = copy.deepcopy(load_preset(preset_name))
    section = SECTION[algo]
    if section not in preset:
        raise ConfigError(f"preset {preset_name!r} has no {section!r} section for algorithm {algo!r}")
    for name in dict.fromkeys(SECTION.values()):  # per-task, then per-method values, the command line after them
        if name in preset:
            preset[name].update(preset[name].pop("task_overrides", {}).get(task, {}))
            preset[name].update(preset[name].pop("algo_overrides", {}).get(algo, {}).get(task, {}))
    if METHODS[algo].demos:  # a method that always reads one dataset (before the command line's changes)
        preset["common"]["demos"] = METHODS[algo].demos
    for item in overrides:
        key, sep, raw = item.partition("=")
        if not sep:
            raise ConfigError(f"override {item!r} is not KEY=VALUE")
        _set(preset, key, _parse_value(raw))
    validate_preset(preset, f"preset {preset_name!r} with overrides {list(overrides)}")
    settings = preset[section]
    if settings.get("episodes") == "paper":  # the paper's M on the task (algos/core/tasks.py)
        settings["episodes"] = spec.paper_episodes
    return {
        "algo": algo, "task": task, "env_id": spec.env_id, "ds": ds, "seed": seed,
        "preset": preset_name, "experts_root": preset["experts_root"], "deviations": preset["deviations"],
        **preset["common"], section: settings,
    }
