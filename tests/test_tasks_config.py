from pathlib import Path

import gymnasium as gym
import pytest

from algos.core.config import default_preset, load_preset, report_paths, run_config
from algos.core.errors import ConfigError
from algos.core.tasks import TASKS, UnknownTaskError, get_task


@pytest.mark.parametrize("name", list(TASKS))
def test_registry_matches_gymnasium(name):
    task = get_task(name)
    env = gym.make(task.env_id)
    assert env.observation_space.shape == (task.obs_dim,)
    assert env.action_space.shape == (task.act_dim,)
    assert (env.action_space.low == task.action_low).all() and (env.action_space.high == task.action_high).all()
    assert env.spec.max_episode_steps == task.max_episode_steps
    assert task.paper_act_dim == task.act_dim
    assert task.paper_random[0] < task.paper_expert[0]
    assert task.dataset_sizes == ((80, 160, 240) if name == "humanoid" else (4, 11, 18, 25))


def test_unknown_task_lists_known_ones():
    with pytest.raises(UnknownTaskError, match="known tasks: reacher, halfcheetah"):
        get_task("cartpole")


@pytest.mark.parametrize("preset", ["smoke", "laptop", "paper"])
def test_presets_validate(preset):
    cfg = load_preset(preset)
    assert cfg["name"] == preset


def test_the_top_level_reports_are_the_default_presets():
    """config/config.yaml's preset owns the top-level paper_tables.md and figures/; every other preset's
    go under results/<preset>/. Changing the default without regenerating those files fails here."""
    default = default_preset()
    assert report_paths(default) == ("paper_tables.md", "figures")
    assert report_paths("smoke" if default != "smoke" else "laptop")[0].startswith("results/")
    provenance = Path("paper_tables.md").read_text().split("## Provenance", 1)[1]
    assert f"- preset: `{default}`" in provenance


def test_paper_preset_is_the_papers_settings():
    d = run_config("paper", "ours", "humanoid", 80, 0)["dpig"]
    assert (d["policy_hidden"], d["reward_hidden"], d["screening_hidden"]) == ([100, 100], [1000, 1000],
                                                                              [1000, 1000])
    assert (d["lr"], d["rms_decay"], d["rms_eps"], d["batch_size"]) == (1e-4, 0.99, 1e-10, 64)
    assert (d["buffer_size"], d["ssf_eps"], d["action_noise"]) == (500000, 1e-2, 0.0)
    assert d["episodes"] == 10000
    assert run_config("paper", "ours", "hopper", 4, 0)["dpig"]["episodes"] == 2000


@pytest.mark.parametrize("args, message", [
    (("laptop", "ours", "hopper", 5, 0, []), "ds 5 is not one of hopper's dataset sizes"),
    (("laptop", "dagger", "hopper", 4, 0, []), "unknown algorithm 'dagger'"),
    (("laptop", "ours", "hopper", 4, 0, ["dpig.lr=-1"]), "dpig.lr"),
    (("laptop", "ours", "hopper", 4, 0, ["dpig.max_interactions=-5"]), "dpig.max_interactions"),
    (("laptop", "ours", "hopper", 4, 0, ["dpig.obs_norm=zscore"]), "dpig.obs_norm"),
    (("laptop", "ours", "hopper", 4, 0, ["dpig.colour=1"]), "unknown key 'colour'"),
    (("laptop", "ours", "hopper", 4, 0, ["common.flush_denormal=sometimes"]), "common.flush_denormal"),
    (("laptop", "ours", "hopper", 4, 0, ["dpig.lr"]), "not KEY=VALUE"),
    (("nosuch", "ours", "hopper", 4, 0, []), "known presets: .*laptop, paper, six_tasks, smoke"),
])
def test_bad_config_is_refused(args, message):
    with pytest.raises((ConfigError, UnknownTaskError), match=message):
        run_config(*args)


def test_command_line_override_beats_task_override():
    assert run_config("laptop", "ours", "hopper", 4, 0)["dpig"]["max_interactions"] == 30000
    cfg = run_config("laptop", "ours", "hopper", 4, 0, ["dpig.max_interactions=7", "dpig.lr=3e-4"])
    assert cfg["dpig"]["max_interactions"] == 7 and cfg["dpig"]["lr"] == 3e-4


def test_method_registry_and_schema_name_the_same_methods():
    import yaml

    from algos.core.config import CONFIG_DIR, DISPLAY_NAMES, SECTION
    from algos.core.registry import METHODS

    schema = yaml.safe_load((CONFIG_DIR / "schema.yaml").read_text())
    assert list(METHODS) == schema["properties"]["algos"]["items"]["enum"]
    assert all(m.section in schema["properties"] for m in METHODS.values())
    assert (DISPLAY_NAMES["ours_nossf"], SECTION["ours_int"]) == ("Ours\\SSF", "dpig")


def test_bad_registry_entry_is_refused_by_name(tmp_path):
    from algos.core.registry import METHODS, load_methods

    (tmp_path / "methods.yaml").write_text("tiny: {display: Tiny, section: tiny, module: algos.tiny}\n")
    with pytest.raises(ValueError, match=r"'tiny' needs the fields .* missing \['color'\]"):
        load_methods(tmp_path / "methods.yaml")
    (tmp_path / "methods.yaml").write_text("tiny: {display: Tiny, section: tiny, module: algos.tiny, "
                                           "color: red, beyond: true}\n")
    with pytest.raises(ValueError, match=r"'tiny' .* unknown \['beyond'\]"):
        load_methods(tmp_path / "methods.yaml")
    for extra, message in [("batch_may_differ: [lr]", "'tiny': batch_may_differ needs batched: true"),
                           ("batched: true, batch_may_differ: lr", "'tiny': batch_may_differ must be a list of keys "
                                                                   "of its section 'tiny', got 'lr'")]:
        (tmp_path / "methods.yaml").write_text("tiny: {display: Tiny, section: tiny, module: algos.tiny, "
                                               f"color: red, {extra}}}\n")
        with pytest.raises(ValueError, match=message):
            load_methods(tmp_path / "methods.yaml")
    assert METHODS["dac"].beyond_paper and not METHODS["ours"].beyond_paper
    assert METHODS["ours_int"].batch_keys == ("dpig.obs_norm", "dpig.max_interactions", "dpig.episodes")
    assert [m for m in METHODS if METHODS[m].bfloat16] == ["ours", "ours_nossf", "ours_int"]
    assert METHODS["bc"].batch_keys == () and not METHODS["bc"].bfloat16


def test_a_method_that_reads_one_dataset_gets_it_whatever_the_preset():
    """``bc_stochastic`` (registry: demos: stochastic) is BC on the stochastic expert's data in a
    preset whose common.demos is deterministic; its config says so."""
    cfg = run_config("six_tasks", "bc_stochastic", "hopper", 4, 0)
    assert cfg["demos"] == "stochastic" and cfg["bc"] == run_config("six_tasks", "bc", "hopper", 4, 0)["bc"]
    assert run_config("six_tasks", "bc", "hopper", 4, 0)["demos"] == "deterministic"


def test_a_stopped_cell_must_be_a_cell_of_the_grid():
    from algos.core.config import stopped_cells, validate_preset

    preset = load_preset("six_tasks")
    assert set(stopped_cells(preset)) == {("humanoid", 80, "dac")}
    no_mgail = {**preset, "algos": [a for a in preset["algos"] if a != "mgail"]}
    for base, cell, message in ((preset, {"ds": 240}, "dac on humanoid ds 240"),
                                (no_mgail, {"task": "hopper", "ds": 4, "algo": "mgail"}, "mgail on hopper ds 4")):
        bad = {**base, "stopped": [{**preset["stopped"][0], **cell}]}
        with pytest.raises(ConfigError, match=f"x.yaml: stopped.0: {message} is not a cell of the preset's grid"):
            validate_preset(bad, "x.yaml")
    with pytest.raises(ConfigError, match="stopped.0: mgail on reacher ds 4 is not a cell"):  # MGAIL: Hopper only
        validate_preset({**preset, "stopped": [{**preset["stopped"][0], "task": "reacher", "ds": 4, "algo": "mgail"}]},
                        "x.yaml")
    with pytest.raises(ConfigError, match="stopped.0: 'why' is a required property"):
        validate_preset({**preset, "stopped": [{"task": "humanoid", "ds": 80, "algo": "dac"}]}, "x.yaml")


@pytest.mark.parametrize("seed", ["-1", "abc", "0,,1", ""])
def test_a_bad_seed_on_the_command_line_names_the_option_and_writes_nothing(seed, tmp_path, capsys):
    from algos.cli import main

    with pytest.raises(SystemExit):
        main(["run", "--algo", "ours", "--task", "reacher", "--ds", "4", "--seed", seed, "--out", str(tmp_path / "run")])
    assert "argument --seed: expected a non-negative integer" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("option, value, message", [
    ("--ds", "5", "--ds: ds 5 is not one of reacher's dataset sizes [4, 11, 18, 25]"),
    ("--algo", "dagger", "--algo: unknown algorithm 'dagger'"),
    ("--task", "pendulum", "argument --task: invalid choice: 'pendulum'")])
def test_a_bad_ds_algo_or_task_on_the_command_line_names_the_option_and_writes_nothing(option, value, message,
                                                                                      tmp_path, capsys):
    from algos.cli import main

    args = {"--algo": "ours", "--task": "reacher", "--ds": "4", option: value}
    argv = ["run", *[x for pair in args.items() for x in pair], "--out", str(tmp_path / "run")]
    try:
        assert main(argv) != 0
    except SystemExit as refused:  # argparse's own refusal
        assert refused.code != 0
    assert message in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("command", [["evaluate-expert", "--task", "reacher"], ["demos", "--task", "reacher"]])
def test_a_committed_expert_output_is_not_overwritten_without_force(command, tmp_path, capsys):
    """The README's examples write no committed file: an existing performance.json or dataset is
    refused with what to do instead, and left as it was."""
    from algos.cli import main

    expert = tmp_path / "reacher"
    expert.mkdir()
    target = expert / ("performance.json" if command[0] == "evaluate-expert" else "demos.npz")
    target.write_text("committed")
    where = ["--out", str(expert)] if command[0] == "evaluate-expert" else ["--out", str(target)]
    assert main([*command, *where]) != 0
    assert "exists (the committed one is what the runs read)" in capsys.readouterr().err
    assert target.read_text() == "committed"


def test_a_tasks_names_in_the_schema_are_the_registrys():
    """config/schema.yaml spells no task: validation fills in the registry's names, so an unknown
    task is refused with the registry's list, in a preset's tasks and in its stopped cells."""
    import yaml

    from algos.core.config import CONFIG_DIR, validate_preset

    def enums(node) -> list:
        if isinstance(node, dict):
            return [*node.get("enum", []), *(e for value in node.values() for e in enums(value))]
        return [e for value in node for e in enums(value)] if isinstance(node, list) else []

    assert not set(TASKS) & set(enums(yaml.safe_load((CONFIG_DIR / "schema.yaml").read_text())))
    preset = load_preset("six_tasks")
    known = str(list(TASKS)).replace("[", r"\[").replace("]", r"\]")
    with pytest.raises(ConfigError, match=rf"x.yaml: tasks.1: 'swimmer' is not one of {known}"):
        validate_preset({**preset, "tasks": ["reacher", "swimmer"]}, "x.yaml")
    with pytest.raises(ConfigError, match=r"x.yaml: stopped.0.task: 'swimmer' is not one of"):
        validate_preset({**preset, "stopped": [{**preset["stopped"][0], "task": "swimmer"}]}, "x.yaml")


def test_a_presets_paper_episodes_are_each_tasks_m_and_a_number_stays_a_number():
    for task in TASKS:
        assert run_config("paper", "ours", task, get_task(task).dataset_sizes[0], 0)["dpig"]["episodes"] == (
            get_task(task).paper_episodes)
    assert run_config("paper", "ours", "humanoid", 80, 0, ["dpig.episodes=7"])["dpig"]["episodes"] == 7
    assert run_config("six_tasks", "ours_int", "humanoid", 80, 0)["dpig"]["episodes"] == 10_000


def test_a_task_entry_has_one_paper_ratio_per_dataset_size():
    from dataclasses import replace

    assert get_task("hopper").paper_ratio(11) == 1.93 and get_task("humanoid").paper_ratio(240) == 6.55
    with pytest.raises(ValueError, match=r"task 'hopper': paper_cpu_ratio has 3 values, one per dataset size"):
        replace(get_task("hopper"), paper_cpu_ratio=(1.0, 2.0, 3.0))


def test_a_task_added_as_documented_is_accepted_by_the_presets_and_the_expert_settings(tmp_path, monkeypatch):
    """docs/adding-a-task.md's steps in memory: its Task entry in the registry, its expert settings and
    its smoke preset entry merged into copies; the preset validates, its runs of the task resolve
    their settings (the paper's M: dpig.episodes: paper), and its expert gets the settings."""
    import re

    import yaml

    from algos.core import config, tasks
    from algos.data.experts import expert_settings
    from tests.conftest import merge_documented

    doc = Path("docs/adding-a-task.md").read_text()
    entry = re.search(r"<!-- add-to: algos/core/tasks.py -->\n```python\n(.*?)```", doc, flags=re.S).group(1)
    task = eval(entry.strip().rstrip(","), vars(tasks))  # the registry's own names: Task, _MUJOCO_DS
    blocks = dict(re.findall(r"<!-- merge-into: (\S+) -->\n```yaml\n(.*?)```", doc, flags=re.S))
    assert set(blocks) == {"config/experts.yaml", "config/presets/smoke.yaml"}
    monkeypatch.setitem(tasks.TASKS, task.name, task)
    config._schema.cache_clear()
    try:
        preset = load_preset("smoke")
        merge_documented(preset, yaml.safe_load(blocks["config/presets/smoke.yaml"]))
        assert config.validate_preset(preset, "smoke with the new task")["tasks"][-1] == task.name
        monkeypatch.setattr(config, "load_preset", lambda name: preset)
        cfg = run_config("smoke", "ours", task.name, 4, 0)
        assert (cfg["env_id"], cfg["dpig"]["episodes"]) == (task.env_id, task.paper_episodes)
    finally:
        config._schema.cache_clear()
    settings = yaml.safe_load(Path("config/experts.yaml").read_text())
    merge_documented(settings, yaml.safe_load(blocks["config/experts.yaml"]))
    (tmp_path / "experts.yaml").write_text(yaml.safe_dump(settings))
    assert expert_settings(task.name, tmp_path / "experts.yaml")["total_timesteps"] == 409_600
