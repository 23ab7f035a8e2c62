"""The method registry: which imitation methods exist, and where their code and settings live.

``config/methods.yaml`` has one entry per method; adding a method is that entry, its module, its
preset section and the section's schema (docs/adding-a-method.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import yaml

from algos.core.files import ROOT

REGISTRY = ROOT / "config" / "methods.yaml"
FIELDS = ("display", "section", "module", "color")
OPTIONAL = ("beyond_paper", "batched", "batch_may_differ", "bfloat16", "demos")


@dataclass(frozen=True)
class Method:
    name: str  # the --algo name and the <algo> of a run directory
    display: str  # in figures and tables
    section: str  # the preset section of its settings
    module: str  # declares Settings, defines train(settings, run_dir, dataset, performance) and load_policy
    color: str  # in the figures
    beyond_paper: bool = False  # a method the paper does not compare with
    batched: bool = False  # its module defines train_batch(settings, run_dirs, dataset, performance) instead
    # the keys of its section in which the runs of a batch may differ besides algo and seed
    batch_may_differ: tuple[str, ...] = ()
    bfloat16: bool = False  # it trains with common.precision: bfloat16
    demos: str | None = None  # the expert dataset it always reads (common.demos), whatever the preset's

    @property
    def batch_keys(self) -> tuple[str, ...]:
        """``batch_may_differ`` as the config's dotted keys (``dpig.obs_norm``)."""
        return tuple(f"{self.section}.{key}" for key in self.batch_may_differ)


def load_methods(path: Path = REGISTRY) -> dict[str, Method]:
    """The registry's methods by name; an entry with missing or unknown fields is refused by name."""
    entries = yaml.safe_load(path.read_text()) or {}
    methods = {}
    for name, entry in entries.items():
        fields = set(entry) if isinstance(entry, dict) else set()
        missing, unknown = set(FIELDS) - fields, fields - set(FIELDS) - set(OPTIONAL)
        if missing or unknown:
            raise ValueError(f"{path}: method {name!r} needs the fields {', '.join(FIELDS)} (optional: "
                             f"{', '.join(OPTIONAL)}); missing {sorted(missing)}, unknown {sorted(unknown)}")
        methods[name] = Method(name, **{k: str(entry[k]) for k in FIELDS},
                               beyond_paper=bool(entry.get("beyond_paper", False)),
                               batched=bool(entry.get("batched", False)),
                               batch_may_differ=_batch_may_differ(path, name, entry),
                               bfloat16=bool(entry.get("bfloat16", False)), demos=entry.get("demos"))
    return methods


def _batch_may_differ(path: Path, name: str, entry: dict) -> tuple[str, ...]:
    """An entry's ``batch_may_differ``: a list of its section's keys, for a batched method only."""
    keys = entry.get("batch_may_differ", [])
    if not isinstance(keys, list) or not all(isinstance(k, str) for k in keys):
        raise ValueError(f"{path}: method {name!r}: batch_may_differ must be a list of keys of its section "
                         f"{entry['section']!r}, got {keys!r}")
    if keys and not entry.get("batched", False):
        raise ValueError(f"{path}: method {name!r}: batch_may_differ needs batched: true")
    return tuple(keys)


METHODS = load_methods()
