"""A run's typed settings (algos/core/settings.py): each section's dataclass has the keys its schema has,
a key either lacks is refused by name, and the settings give back the config they were built from."""

import types
import typing
from dataclasses import MISSING, fields, replace
from pathlib import Path

import pytest
import yaml

from algos.core.config import load_preset, run_config, runs_on
from algos.core.errors import ConfigError
from algos.core.registry import METHODS
from algos.core.settings import CommonSettings, RunSettings, build_section
from algos.run import run_settings, saved_settings, section_settings

REPO = Path(__file__).resolve().parent.parent
SCHEMA = yaml.safe_load((REPO / "config" / "schema.yaml").read_text())
PER_RUN = {"task_overrides", "algo_overrides"}  # resolved into a run's section by run_config
SECTIONS = {"common": CommonSettings, **{m.section: section_settings(name) for name, m in METHODS.items()}}
PRESETS = sorted(p.stem for p in (REPO / "config" / "presets").glob("*.yaml"))


@pytest.mark.parametrize("section", sorted(SECTIONS))
def test_each_sections_dataclass_has_the_keys_of_its_schema(section):
    """Names, and required (no default) against optional (a default): a key added to one and not the
    other fails here. An enum of the schema is the field's Literal, a list of widths a tuple of ints."""
    cls, schema = SECTIONS[section], SCHEMA["properties"][section]
    assert cls.__dataclass_params__.frozen
    assert [f.name for f in fields(cls)] == [k for k in schema["properties"] if k not in PER_RUN]
    required = {f.name for f in fields(cls) if f.default is MISSING and f.default_factory is MISSING}
    assert required == set(schema["required"])
    hints = typing.get_type_hints(cls)
    for key, spec in schema["properties"].items():
        if "enum" in spec:
            assert typing.get_origin(hints[key]) is typing.Literal and list(typing.get_args(hints[key])) == spec["enum"]
        if spec.get("$ref") == "#/definitions/widths":
            assert hints[key] == tuple[int, ...], key


def _configs():
    """Every preset's run configs (its first ds of each task), as prepare_batch records them."""
    for preset in PRESETS:
        spec = load_preset(preset)
        for algo in spec["algos"]:
            for task in spec["tasks"]:
                if runs_on(algo, task):
                    config = {**run_config(preset, algo, task, spec["ds"][task][0], 1), "threads": 2,
                              "demos_sha256": "0" * 64}
                    if METHODS[algo].batched:
                        config["batch"] = {"size": 2, "members": [f"{algo} seed1", f"{algo} seed2"]}
                    yield f"{preset}-{algo}-{task}", config


def test_settings_give_back_the_config_they_were_built_from():
    checked = 0
    for name, config in _configs():
        settings = run_settings(config)
        assert settings.to_config() == config, name
        assert isinstance(settings.method, section_settings(config["algo"])) and settings.section in config
        checked += 1
    assert checked > 40


def test_settings_are_read_by_attribute_and_frozen():
    settings = run_settings({**run_config("smoke", "ours_int", "reacher", 4, 3, ["dpig.lr=0.5"]), "threads": 1})
    assert (settings.algo, settings.seed, settings.threads, settings.batch) == ("ours_int", 3, 1, None)
    assert settings.method.lr == 0.5 and settings.method.policy_hidden == (16, 16)
    assert settings.common.eval_every == 100 and settings.section == "dpig"
    with pytest.raises(AttributeError):
        settings.method.lr = 1.0
    assert hash(settings.method) == hash(replace(settings.method))  # hashable: widths are tuples


def test_an_unknown_or_missing_key_is_refused_by_its_section_and_name():
    config = {**run_config("smoke", "bc", "reacher", 4, 0), "threads": 1}
    with pytest.raises(ConfigError, match=r"^bc\.dropout: not a setting of BcSettings \(its settings: policy_hidden"):
        run_settings({**config, "bc": {**config["bc"], "dropout": 0.1}})
    with pytest.raises(ConfigError, match=r"^bc\.lr: missing; BcSettings needs it"):
        run_settings({**config, "bc": {k: v for k, v in config["bc"].items() if k != "lr"}})
    with pytest.raises(ConfigError, match=r"^colour: unknown key\(s\) of a run's settings"):
        run_settings({**config, "colour": "red"})
    with pytest.raises(ConfigError, match=r"^common\.precision: missing; CommonSettings needs it"):
        run_settings({k: v for k, v in config.items() if k != "precision"})
    with pytest.raises(ConfigError, match=r"^threads: missing; RunSettings needs it"):
        run_settings({k: v for k, v in config.items() if k != "threads"})
    with pytest.raises(ConfigError, match=r"^dpig\.dropout: not a setting of DpigSettings"):
        build_section(section_settings("ours"), {**run_config("smoke", "ours", "reacher", 4, 0)["dpig"],
                                                 "dropout": 0.1}, "dpig")


def test_a_committed_runs_config_reads_back_with_the_keys_added_since_as_its_run_had_them():
    configs = {path: yaml.safe_load(path.read_text()) for path in sorted((REPO / "results").rglob("config.yaml"))}
    assert len(configs) > 100
    old = 0
    for path, config in configs.items():
        settings = saved_settings(config)
        if config.keys() >= {"precision", "episode_constant", "demos", "flush_denormal"} and (
                settings.section != "dpig" or config["dpig"].keys() >= {"optimizer", "reward_grad_penalty"}):
            assert settings.to_config() == config, path
            continue
        old += 1
        assert settings.common.precision == config.get("precision", "float32"), path
        assert settings.common.episode_constant == config.get("episode_constant", "data"), path
        assert settings.common.flush_denormal == config.get("flush_denormal", False), path
        if settings.section == "dpig":
            assert settings.method.optimizer == config["dpig"].get("optimizer", "rmsprop"), path
    assert old > 0  # the committed runs include configs written before those keys


def test_a_method_module_without_settings_is_named(monkeypatch):
    monkeypatch.setattr("algos.run.method_module", lambda algo: types.ModuleType("algos.methods.new"))
    with pytest.raises(ConfigError, match=r"algos\.methods\.new \(method 'bc'\) declares no Settings, the frozen "
                                          r"dataclass of its section 'bc'"):
        section_settings("bc")


def test_from_config_needs_a_known_method_and_its_section():
    config = {**run_config("smoke", "gail", "reacher", 4, 0), "threads": 1}
    with pytest.raises(ConfigError, match=r"^algo: 'gial' is not a method of config/methods\.yaml"):
        RunSettings.from_config({**config, "algo": "gial"}, section_settings("gail"))
    with pytest.raises(ConfigError, match=r"^gail: missing; the section of gail's settings"):
        RunSettings.from_config({k: v for k, v in config.items() if k != "gail"}, section_settings("gail"))


def test_a_batch_record_keeps_the_size_of_each_process_a_run_trained_in():
    """``batch.sizes``: a fresh run's K; a resumed run's earlier sizes and its new K (a stretch once);
    a record from before sizes were kept starts them at its last size; a run without a batch is K=1."""
    from algos.core.settings import batch_after, batch_sizes

    fresh = batch_after(None, ["ours seed0", "ours seed1"])
    assert fresh == {"size": 2, "members": ["ours seed0", "ours seed1"], "sizes": [2]}
    alone = batch_after(fresh, ["ours seed0"])
    assert alone["sizes"] == [2, 1] and batch_after(alone, ["ours seed0"])["sizes"] == [2, 1]
    assert batch_after({"size": 5, "members": ["ours seed2"]}, ["ours seed2"])["sizes"] == [5, 1]
    assert batch_sizes({"batch": alone}) == (2, 1) and batch_sizes({"algo": "bc"}) == (1,)
