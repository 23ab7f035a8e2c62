"""The Snakemake workflow: the smoke DAG end to end in a copy of the repository, dry runs, lint."""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

from algos.core.config import default_preset, load_preset
from algos.harness.context import LOG_COLUMNS
from tests.conftest import REPO, merge_documented

SNAKEMAKE = [sys.executable, "-m", "snakemake"]
COPIED = ("Snakefile", "rules", "config", "profiles", "envs", "algos", "experts", "pyproject.toml", "docs")


def _snakemake(cwd: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([*SNAKEMAKE, *args], cwd=cwd, capture_output=True, text=True, timeout=900)


def _job_counts(dry_run: str) -> dict[str, int]:
    """The jobs of a dry run, by rule, from the "Job stats" table Snakemake prints first."""
    table = dry_run.split("Job stats:", 1)[1].split("\n\n", 1)[0].splitlines()[3:]  # after the header
    counts = dict(line.split() for line in table if line.strip())
    return {rule: int(n) for rule, n in counts.items() if rule != "total"}


def follow_doc(repo: Path, page: str, example: str, to: str) -> set[str]:
    """The steps of docs/<page>: the example module docs/examples/<example> copied to <to>, then every
    block of the page that follows a `merge-into` marker merged into the file it names; those files."""
    doc = (REPO / "docs" / page).read_text()
    shutil.copy2(REPO / "docs" / "examples" / example, repo / to)
    blocks = re.findall(r"<!-- merge-into: (\S+) -->\n```yaml\n(.*?)```", doc, flags=re.S)
    for name, block in blocks:
        data = yaml.safe_load((repo / name).read_text())
        merge_documented(data, yaml.safe_load(block))
        (repo / name).write_text(yaml.safe_dump(data, sort_keys=False, allow_unicode=True))
    return {name for name, _ in blocks}


def add_method_as_documented(repo: Path) -> None:
    assert follow_doc(repo, "adding-a-method.md", "mean_action.py", "algos/methods/mean_action.py") == {
        "config/methods.yaml", "config/schema.yaml", "config/presets/smoke.yaml"}


def add_report_as_documented(repo: Path) -> None:
    assert follow_doc(repo, "adding-a-report.md", "seed_counts.py", "algos/analysis/seed_counts.py") == {
        "config/reports.yaml"}


def add_task_as_documented(repo: Path) -> None:
    """docs/adding-a-task.md's steps: its Task entry added to the registry's TASKS (before the tuple
    closes), then its blocks merged into the expert settings and the smoke preset."""
    doc = (REPO / "docs" / "adding-a-task.md").read_text()
    entry = re.search(r"<!-- add-to: algos/core/tasks.py -->\n```python\n(.*?)```", doc, flags=re.S).group(1)
    registry = repo / "algos" / "core" / "tasks.py"
    text = registry.read_text()
    assert text.count("\n    )\n}\n") == 1, "the TASKS tuple's end, where the entry goes"
    registry.write_text(text.replace("\n    )\n}\n", f"\n{entry}    )\n}}\n"))
    for name, block in re.findall(r"<!-- merge-into: (\S+) -->\n```yaml\n(.*?)```", doc, flags=re.S):
        data = yaml.safe_load((repo / name).read_text())
        merge_documented(data, yaml.safe_load(block))
        (repo / name).write_text(yaml.safe_dump(data, sort_keys=False, allow_unicode=True))


@pytest.fixture(scope="module")
def smoke_dag(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess]:
    """A copy of the repository with the documented example method and report added, after the smoke
    DAG ran there with the default profile's cores (no --cores)."""
    dst = tmp_path_factory.mktemp("repo")
    for name in COPIED:
        src = REPO / name
        if src.is_dir():
            shutil.copytree(src, dst / name, ignore=shutil.ignore_patterns("__pycache__", "demos.npz",
                                                                            "checkpoint"))
        elif src.exists():
            shutil.copy2(src, dst / name)
    add_method_as_documented(dst)
    add_report_as_documented(dst)
    return dst, _snakemake(dst, "all", "--config", "preset=smoke")


def test_smoke_dag_runs_end_to_end(smoke_dag):
    repo_copy, result = smoke_dag
    assert result.returncode == 0, result.stderr[-3000:]
    out = repo_copy / "results" / "smoke"
    for name in ("figures/figure1.png", "figures/figure1.pdf", "figures/figure2.png", "table1.csv", "table1.md",
                 "table2.csv", "interactions.csv", "paper_tables.md", "aggregate.md", "figures/smoke_aggregate.png",
                 "seed_counts.md"):  # the last: the report docs/adding-a-report.md adds
        assert (out / name).stat().st_size > 0, name
    table2 = pd.read_csv(out / "table2.csv")
    assert table2["task"].tolist() == ["Reacher-v5", "Hopper-v5"]
    table1 = pd.read_csv(out / "table1.csv")
    assert table1[["task", "ds"]].values.tolist() == [["reacher", 4], ["hopper", 4]]
    assert table1["ratio"].iloc[0] > 0 and table1["paper_ratio"].iloc[0] == 28.95
    assert "| Reacher-v5 | 4 | 28.95 | " in (out / "table1.md").read_text()
    assert (table1["ours_time_kind"] == "batch shares (K=3)").all()  # `batch: cell`: Ours-family runs as batches
    interactions = pd.read_csv(out / "interactions.csv")
    assert set(interactions["algo"]) == {"ours", "ours_nossf", "ours_int", "gail", "mgail", "dac",
                                         "ours_avg", "ours_nossf_avg", "ours_int_avg"}  # the averaged policies
    assert set(interactions[interactions.algo == "dac"].method) == {"DAC (beyond the paper)"}
    assert set(interactions[interactions.algo == "mgail"].task) == {"hopper"}
    text = (out / "paper_tables.md").read_text()
    for heading in ("## Provenance", "## Table 2", "## Table 1", "## Beyond the paper", "## Claims",
                    "### C6: Ours is more sample-efficient than MGAIL"):
        assert heading in text
    assert "results/smoke/reacher/ds4/gail/seed0" in text  # cells name their runs
    for algo in ("ours", "ours_nossf", "ours_int", "bc", "gail", "dac"):
        log = pd.read_csv(out / "reacher" / "ds4" / algo / "seed0" / "log.csv")
        assert not log.empty and (log.columns[:8] == ["interactions", "episodes", "updates", "cpu_time_s",
                                                      "wall_time_s", "return_mean", "return_std", "prr"]).all()
    # a second invocation has nothing left to do
    again = _snakemake(repo_copy, "-n", "all", "--config", "preset=smoke")
    assert "Nothing to be done" in again.stdout + again.stderr


def test_a_method_added_as_documented_reaches_figure1(smoke_dag):
    repo_copy, result = smoke_dag
    assert result.returncode == 0, result.stderr[-3000:]
    for task in ("reacher", "hopper"):
        run = repo_copy / "results" / "smoke" / task / "ds4" / "mean_action" / "seed0"
        log = pd.read_csv(run / "log.csv")
        assert list(log.columns) == [*LOG_COLUMNS, "action_norm"] and (log.interactions == 0).all()
        assert (run / "policy.pt").is_file() and yaml.safe_load((run / "config.yaml").read_text())[
            "mean_action"] == {"action_scale": 1.0}
    panels = [line for line in (repo_copy / "logs" / "smoke" / "figure1.log").read_text().splitlines()
              if line.startswith("[report] figure1: ")]
    assert len(panels) == 2 and all("Mean action (n=1)" in line for line in panels), panels
    final = pd.read_csv(repo_copy / "results" / "smoke" / "final.csv")
    assert set(final[final.algo == "mean_action"].task) == {"reacher", "hopper"}


def test_a_report_added_as_documented_is_a_rule_of_every_preset_that_has_it(tmp_path):
    """docs/adding-a-report.md's steps in a copy of the repository: `all` plans the new report's rule in
    the laptop preset (not in the study's, which has no grid) with the command that writes it where the
    rule says, and that command writes it there."""
    for name in ("Snakefile", "rules", "config", "profiles", "envs", "algos", "docs", "results/laptop"):
        copy = shutil.copytree if (REPO / name).is_dir() else shutil.copy2
        copy(REPO / name, tmp_path / name)
    add_report_as_documented(tmp_path)
    planned = _snakemake(tmp_path, "-n", "--forceall", "all", "--config", "preset=laptop")
    assert planned.returncode == 0, planned.stderr[-3000:]
    assert _job_counts(planned.stdout)["seed_counts"] == 1
    command = "python -m algos report seed_counts --preset laptop --out results/laptop/seed_counts.md"
    assert f"{command} > logs/laptop/seed_counts.log 2>&1" in planned.stdout
    study = _snakemake(tmp_path, "-n", "--forceall", "all", "--config", "preset=study")
    assert study.returncode == 0 and "seed_counts" not in _job_counts(study.stdout)
    subprocess.run([sys.executable, *command.split()[1:]], cwd=tmp_path, check=True, capture_output=True)
    assert "| reacher | 4 | GAIL | 3 |" in (tmp_path / "results/laptop/seed_counts.md").read_text()


def test_a_task_added_as_documented_joins_the_workflows_grid(tmp_path):
    """docs/adding-a-task.md's steps in a copy of the repository (no expert trained): the smoke preset's
    dry run plans the new task's expert, its datasets and a run of every method but MGAIL (Hopper's
    alone) on it, beside the other tasks'."""
    for name in ("Snakefile", "rules", "config", "profiles", "envs", "algos"):
        (shutil.copytree if (REPO / name).is_dir() else shutil.copy2)(REPO / name, tmp_path / name)
    add_task_as_documented(tmp_path)
    planned = _snakemake(tmp_path, "-n", "all", "--config", "preset=smoke")
    assert planned.returncode == 0, planned.stderr[-3000:]
    counts = _job_counts(planned.stdout)
    assert counts["train_expert"] == counts["evaluate_expert"] == counts["demos"] == 3
    assert counts["run_batch_hopper_v4_ds4"] == 1  # `batch: cell`: its Ours-family runs as one job
    for algo in ("bc", "gail", "dac"):
        assert "results/smoke/hopper_v4/ds4/" + algo + "/seed0/log.csv" in planned.stdout
    assert "results/smoke/hopper_v4/ds4/mgail" not in planned.stdout
    assert "python -m algos expert --task hopper_v4 --out results/smoke/experts/hopper_v4" in planned.stdout


@pytest.mark.parametrize("preset, runs, batches", [("laptop", 2 * 2 * 2 * 3 + 2 * 3, 2 * 2),
                                                   ("paper", (5 * 4 + 3) * 2 * 3 + 4 * 3, 5 * 4 + 3),
                                                   ("dac", 2 * 2 * 3, 0),
                                                   ("six_tasks", 6 * 3 * 3 + 5 * 3 + 3, 6)])
def test_dry_run_lists_the_grid(preset, runs, batches):
    """One job per BC, GAIL, DAC and MGAIL run and, with `batch: cell`, one per (task, ds) for the cell's
    Ours-family runs; none for a cell the preset stopped (six_tasks: DAC on Humanoid)."""
    result = _snakemake(REPO, "-n", "--forceall", "all", "--config", f"preset={preset}")
    assert result.returncode == 0, result.stderr[-3000:]
    counts = {}
    for line in result.stdout.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit():
            counts[parts[0]] = int(parts[1])
    cells = {name: n for name, n in counts.items() if name.startswith("run_batch_")}
    assert counts["run"] == runs and len(cells) == batches and set(cells.values()) <= {1}


def test_dry_run_lists_the_study():
    """BC runs one by one; each variant's Ours-family seeds as one batch job, whose shell command
    names every seed it trains and the variant's changes."""
    from algos.core.study_plan import batches, planned_runs
    from algos.core.config import load_preset

    result = _snakemake(REPO, "-n", "--forceall", "study", "--config", "preset=study")
    assert result.returncode == 0, result.stderr[-3000:]
    planned = planned_runs(load_preset("study"))
    jobs = batches(planned)
    words = " ".join(result.stdout.split())
    assert f"study_run {sum(run.algo == 'bc' for run in planned)}" in words
    assert sum(len(job) for job in jobs) <= sum(run.algo != "bc" for run in planned)
    for job in jobs:
        first = job[0]
        assert f"study_batch_{first.task}_ds{first.ds}_{first.algo}-{first.variant} 1" in words
    assert "results/study/hopper/ds4/ours-tf2017/seed2/log.csv" in result.stdout
    assert ("--seed 0,1,2 --out 'results/study/hopper/ds4/{algo}-tf2017/seed{seed}' "
            "--set dpig.obs_norm=expert --set dpig.optimizer=rmsprop_tf --set common.demos=stochastic") in words
    assert "--preset study --threads 1" in words


def test_bad_workflow_config_is_refused_before_any_job():
    result = _snakemake(REPO, "-n", "all", "--config", "preset=huge")
    output = result.stdout + result.stderr
    assert result.returncode != 0 and "huge" in output and "laptop" in output


@pytest.mark.parametrize("preset", ["laptop", "study"])
def test_lint_passes(preset):
    result = _snakemake(REPO, "--lint", "--config", f"preset={preset}")
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]


def test_conda_env_pins_are_pyprojects():
    import tomllib

    import yaml

    pins = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["dependencies"]
    env = yaml.safe_load((REPO / "envs" / "dpig.yaml").read_text())
    pip = next(d["pip"] for d in env["dependencies"] if isinstance(d, dict))
    assert pip == pins


def _readme_main_command() -> list[str]:
    """The snakemake part of the README's main command (the line after <!-- main-command -->)."""
    lines = (REPO / "README.md").read_text().splitlines()
    line = lines[lines.index("<!-- main-command -->") + 2]
    command = line.split("&&")[-1].split()
    assert command[0] == "snakemake", line
    return command[1:]


def test_a_fresh_clone_keeps_the_committed_files_byte_for_byte(tmp_path):
    """git gives a clone's files their checkout order as times; the README's main command must take
    the committed experts and runs for up to date (it would retrain the whole grid), and figures and
    tables rendered again from the same runs must be the committed bytes."""
    if not (REPO / ".git").exists():
        pytest.skip("not a git checkout")
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "--quiet", str(REPO), str(clone)], check=True)
    status = lambda: subprocess.run(["git", "status", "--porcelain"], cwd=clone, capture_output=True,  # noqa: E731
                                    text=True, check=True).stdout
    result = _snakemake(clone, *_readme_main_command())
    assert result.returncode == 0, result.stderr[-3000:]
    assert "Nothing to be done" in result.stdout + result.stderr, result.stderr[-3000:]
    assert status() == ""
    # a committed expert file whose time moves and whose content does not (a checkout, a copy, an
    # evaluation refused for lack of --force) retrains nothing; the reports that read it render again
    for name in subprocess.run(["git", "ls-files", "experts"], cwd=clone, capture_output=True, text=True,
                               check=True).stdout.split():
        (clone / name).touch()
    touched = _snakemake(clone, "-n", "all")
    assert touched.returncode == 0, touched.stderr[-3000:]
    planned = _job_counts(touched.stdout + touched.stderr) if "Job stats:" in touched.stdout else {}
    assert not [rule for rule in planned if rule.startswith("run") or rule in ("demos", "evaluate_expert")], planned
    again = _snakemake(clone, "all", "--forcerun", "figure1", "figure2", "tables", "paper_tables")
    assert again.returncode == 0 and "figure1" in again.stdout + again.stderr, again.stderr[-3000:]
    assert status() == "", "rendering the committed runs again changed these files"
    # a run missing behind committed reports (a grid still being trained) is trained again by the
    # report's target, not taken for done because the figure exists; the dataset it needs is the
    # committed one, read as it is (not sampled again), and the finished runs that read it are not
    # trained again
    preset = load_preset(default_preset())
    task = preset["tasks"][0]
    run = f"results/{preset['name']}/{task}/ds{preset['ds'][task][0]}/bc/seed{preset['seeds'][0]}/log.csv"
    (clone / run).unlink()
    missing = _snakemake(clone, "-n", "figure1")
    assert missing.returncode == 0 and "Nothing to be done" not in missing.stdout + missing.stderr
    assert run in missing.stdout + missing.stderr
    assert _job_counts(missing.stdout + missing.stderr) == {"run": 1, "figure1": 1}


def test_what_the_workflow_imports_does_not_load_torch():
    """The Snakefile and its rule files import `algos.core` modules only (read off their import lines),
    and those import without torch, so a dry run never pays for loading it."""
    sources = [REPO / "Snakefile", *sorted((REPO / "rules").glob("*.smk"))]
    modules = set()
    for source in sources:
        for line in source.read_text().splitlines():
            found = re.match(r"\s*from (algos(?:\.\w+)*) import (.+)", line) or re.match(r"\s*import (algos(?:\.\w+)*)", line)
            if found:
                modules.add(found.group(1))
                if found.group(1) in ("algos", "algos.core"):  # from algos.core import study_plan
                    modules |= {f"{found.group(1)}.{name.split(' as ')[0].strip()}" for name in found.group(2).split(",")}
    assert {"algos.core.config", "algos.core.files", "algos.core.study_plan"} <= modules
    assert all(m.startswith("algos.core") for m in modules), modules  # the workflow reads the core layer only
    code = f"import sys, importlib; [importlib.import_module(m) for m in {sorted(modules)!r}]; print('torch' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                          cwd=REPO).stdout.strip() == "False"


@pytest.mark.parametrize("preset", ["six_tasks", "laptop", "dac"])
def test_every_presets_committed_tables_are_what_its_committed_runs_render(preset, tmp_path):
    """Not only the default preset's: each committed grid's tables and paper_tables.md render again from
    its committed runs to the committed bytes (a generator changed without rendering them fails here)."""
    from algos.analysis.reports import paper_tables, write_tables
    from algos.core.config import report_paths

    write_tables(preset, tmp_path)
    paper_tables(preset, tmp_path / "paper_tables.md", tmp_path)
    committed = {REPO / "results" / preset / path.name: path for path in tmp_path.iterdir()}
    committed[REPO / report_paths(preset)[0]] = committed.pop(REPO / "results" / preset / "paper_tables.md")
    stale = [str(path.relative_to(REPO)) for path, fresh in committed.items() if path.read_bytes() != fresh.read_bytes()]
    assert not stale, f"render them again (python -m algos report tables / paper_tables --preset {preset}): {stale}"
