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
OPTIONAL = ("beyond_paper", "batched", "demos")


@dataclass(frozen=True)
class Method:
    name: str  # the --algo name and the <algo> of a run directory
    display: str  # in figures and tables
    section: str  # the preset section of its settings
    module: str  # defines train(cfg, run_dir, dataset, performance) and load_policy(run_dir, cfg)
    color: str  # in the figures
    beyond_paper: bool = False  # a method the paper does not compare with
    batched: bool = False  # its module defines train_batch(cfgs, run_dirs, dataset, performance) instead
    demos: str | None = None  # the expert dataset it always reads (common.demos), whatever the preset's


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
                               batched=bool(entry.get("batched", False)), demos=entry.get("demos"))
    return methods


METHODS = load_methods()
