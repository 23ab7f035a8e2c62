"""A run's settings, typed: one frozen dataclass per section of its ``config.yaml``.

``algos.core.config.run_config`` resolves a run's settings as a dict, validated against
``config/schema.yaml``, and the run's ``config.yaml`` records that dict. ``RunSettings.from_config``
builds from it, once, what the methods read: the run's identity (algo, task, ds, seed, ...), its
``common`` settings (``CommonSettings``) and its method's section, a frozen dataclass that the
method's module declares as ``Settings`` (docs/adding-a-method.md). A key the dataclasses lack, or
one they need that the dict lacks, is refused by its section and name; ``to_config`` gives the dict
back. ``tests/test_settings.py`` checks that each dataclass has the fields its schema section has.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import MISSING, Field, dataclass, fields, is_dataclass
from typing import Any, Generic, Literal, TypeVar

from algos.core.errors import ConfigError
from algos.core.registry import METHODS

T = TypeVar("T")
S = TypeVar("S")  # a method's section: the ``Settings`` dataclass of its module

# Keys added to config.yaml since runs were first written, with the values those runs had: a saved
# config without them (results/ holds such runs) reads as if it had them (``RunSettings.from_saved``).
# A section's own such keys are its class's ``LATER_KEYS``.
LATER_KEYS = {"precision": "float32", "episode_constant": "data", "demos": "deterministic", "flush_denormal": False}


@dataclass(frozen=True)
class CommonSettings:
    """The preset's ``common`` section: what every method's run shares."""

    eval_every: int  # interactions between evaluations
    eval_episodes: int  # episodes per evaluation
    eval_seed: int  # evaluation episode i resets with eval_seed + i
    device: Literal["cpu", "cuda"]  # where the networks train
    flush_denormal: bool  # float32 values below 1.2e-38 count as 0 in training (torch.set_flush_denormal)
    precision: Literal["float32", "bfloat16"]  # the Ours family's matrix products (float32 accumulation)
    # the expert dataset: the deterministic expert's, the stochastic policy's, or minari:<dataset id>
    demos: str
    # how obs_norm scales a coordinate constant within each expert trajectory but not between them
    episode_constant: Literal["data", "centre", "reset"]


@dataclass(frozen=True)
class BatchRecord:
    """``batch`` of a run of a batched method: the runs trained with it in one process."""

    size: int  # K; the run's cpu_time_s is its share (1 / K) of the batch's
    members: tuple[str, ...]  # each run of the batch as "<algo> seed<K>"
    # K of each stretch the run trained in, in order (a resumed run's earlier processes, each stretch
    # once); empty where not recorded: a run resumed from before they were starts them at its last size
    sizes: tuple[int, ...] = ()


def batch_sizes(config: Mapping[str, Any]) -> tuple[int, ...]:
    """The K of each stretch of training of the run whose ``config.yaml`` is ``config``: its
    ``batch.sizes``, else its ``batch.size`` (a record from before sizes were kept), else (1,)."""
    batch = config.get("batch") or {}
    return tuple(batch.get("sizes") or [batch.get("size", 1)])


def batch_after(recorded: Mapping[str, Any] | None, members: list[str]) -> dict[str, Any]:
    """``batch`` of a run that trains in one process with ``members`` ("<algo> seed<K>"): their number
    K, themselves, and ``sizes``, the stretches' K in order (``recorded``: the ``batch`` of the run it
    resumes; None for a fresh run)."""
    sizes = list(batch_sizes({"batch": recorded})) if recorded else []
    return {"size": len(members), "members": members,
            "sizes": sizes if sizes and sizes[-1] == len(members) else [*sizes, len(members)]}


@dataclass(frozen=True)
class RunSettings(Generic[S]):
    """One run's settings: its identity, its ``common`` settings and its method's section (its fields in
    the order of ``config.yaml``'s keys)."""

    algo: str  # the method's name in config/methods.yaml (the <algo> of the run directory)
    task: str  # the task registry's name (algos/core/tasks.py)
    env_id: str  # the task's Gymnasium environment
    ds: int  # expert trajectories in the dataset
    seed: int  # the run's seed
    preset: str  # the preset the settings come from
    experts_root: str  # the folder of experts/<task>/ directories the run reads
    deviations: tuple[str, ...]  # the preset's settings that differ from the paper's, in words
    common: CommonSettings  # config.yaml's common keys (at its top level)
    method: S  # the method's section (config.yaml's key of that name), as its module's ``Settings``
    threads: int  # torch threads of the training process
    demos_sha256: str | None = None  # the dataset's sha256, recorded once the run directory is prepared
    batch: BatchRecord | None = None  # the batch it trained in (a batched method's run)
    # the kinds of CPU it trained on, in order (algos.core.machine.cpu_kind); None: not recorded
    machines: tuple[str, ...] | None = None

    @property
    def section(self) -> str:
        """The name of the method's section (config/methods.yaml)."""
        return METHODS[self.algo].section

    @classmethod
    def from_config(cls, config: Mapping[str, Any], section: type[S]) -> RunSettings[S]:
        """The settings of the resolved run config ``config`` (what ``config.yaml`` records), its
        method's section built as ``section``."""
        algo = config.get("algo")
        if algo not in METHODS:
            raise ConfigError(f"algo: {algo!r} is not a method of config/methods.yaml ({', '.join(METHODS)})")
        name, common = METHODS[algo].section, field_names(CommonSettings)
        own = [key for key in field_names(cls) if key not in ("common", "method")]
        unknown = sorted(set(config) - set(own) - set(common) - {name})
        if unknown:
            raise ConfigError(f"{', '.join(unknown)}: unknown key(s) of a run's settings; known: the run's "
                              f"{', '.join(own)}, the common {', '.join(common)}, and its section {name}")
        if not isinstance(config.get(name), Mapping):
            raise ConfigError(f"{name}: missing; the section of {algo}'s settings")
        values = {key: value for key, value in config.items() if key in own}
        if "batch" in values:
            values["batch"] = build_section(BatchRecord, values["batch"], "batch")
        values["common"] = build_section(CommonSettings, {k: config[k] for k in common if k in config}, "common")
        values["method"] = build_section(section, config[name], name)
        return build_section(cls, values, None)

    @classmethod
    def from_saved(cls, config: Mapping[str, Any], section: type[S]) -> RunSettings[S]:
        """``from_config`` for a ``config.yaml`` read back: the keys added since it was written take the
        values its run had (``LATER_KEYS``, and the section class's own ``LATER_KEYS``)."""
        saved, method = {**LATER_KEYS, **config}, METHODS.get(config.get("algo"))
        if method and isinstance(config.get(method.section), Mapping):
            saved[method.section] = {**getattr(section, "LATER_KEYS", {}), **config[method.section]}
        return cls.from_config(saved, section)

    def to_config(self) -> dict[str, Any]:
        """The run config these settings were built from (lists for tuples; an optional key only where
        it is set)."""
        config: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "common":
                config.update(section_dict(value))
            elif f.name == "method":
                config[self.section] = section_dict(value)
            elif not _unset(f, value):
                config[f.name] = section_dict(value) if is_dataclass(value) else _plain(value)
        return config


def field_names(cls: type) -> list[str]:
    """The field names of the dataclass ``cls``, in order."""
    return [f.name for f in fields(cls)]


def build_section(cls: type[T], values: Mapping[str, Any], section: str | None) -> T:
    """The frozen dataclass ``cls`` from the settings ``values`` (of config.yaml's ``section``; None: its
    top level), lists as tuples. A key ``cls`` lacks, or one it needs that ``values`` lacks, is refused
    by its section and name."""
    where = f"{section}." if section else ""
    known = field_names(cls)
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise ConfigError(f"{', '.join(where + k for k in unknown)}: not a setting of {cls.__name__} "
                          f"(its settings: {', '.join(known)})")
    missing = [f.name for f in fields(cls) if f.name not in values and not _optional(f)]
    if missing:
        raise ConfigError(f"{', '.join(where + k for k in missing)}: missing; {cls.__name__} needs it")
    return cls(**{key: _frozen(value) for key, value in values.items()})


def section_dict(settings: Any) -> dict[str, Any]:
    """The frozen dataclass ``settings`` as config.yaml's section holds it (``build_section``'s inverse)."""
    return {f.name: _plain(getattr(settings, f.name)) for f in fields(settings)
            if not _unset(f, getattr(settings, f.name))}


def _optional(f: Field) -> bool:
    return f.default is not MISSING or f.default_factory is not MISSING


def _unset(f: Field, value: Any) -> bool:
    """Whether ``value`` of the field ``f`` is its default, which config.yaml leaves out."""
    return f.default is not MISSING and value == f.default


def _frozen(value: Any) -> Any:
    return tuple(_frozen(v) for v in value) if isinstance(value, list) else value


def _plain(value: Any) -> Any:
    return [_plain(v) for v in value] if isinstance(value, tuple) else value
