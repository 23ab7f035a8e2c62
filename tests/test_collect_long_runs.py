"""tools/collect_long_runs.py: what the repository keeps of runs trained outside the work tree."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pandas as pd
import pytest

from algos.core.files import ROOT

spec = importlib.util.spec_from_file_location("collect_long_runs", ROOT / "tools" / "collect_long_runs.py")
collect_long_runs = importlib.util.module_from_spec(spec)
spec.loader.exec_module(collect_long_runs)

CELL = Path("hopper/ds4/ours/seed0")


def _log(rows: int, prr_shift: float = 0.0) -> pd.DataFrame:
    return pd.DataFrame({"interactions": [5000 * i for i in range(rows)], "episodes": [3 * i for i in range(rows)],
                         "cpu_time_s": [1.5 * i for i in range(rows)], "wall_time_s": [2.5 * i for i in range(rows)],
                         "prr": [0.1 * i + prr_shift for i in range(rows)]})


def _run(source: Path, files: dict[str, pd.DataFrame | str], preset: str = "six_tasks") -> Path:
    run = source / CELL
    run.mkdir(parents=True)
    (run / "config.yaml").write_text(f"algo: ours\npreset: {preset}\n")
    for name, content in files.items():
        if isinstance(content, pd.DataFrame):
            content.to_csv(run / name, index=False)
        else:
            (run / name).write_text(content)
    return run


def test_an_unfinished_run_is_committed_as_a_partial_log_and_an_earlier_runs_moves_aside(tmp_path):
    source, repo = tmp_path / "out", tmp_path / "repo"
    notes = repo / "results/notes/budget/six_tasks" / CELL
    notes.mkdir(parents=True)
    _log(8, prr_shift=0.01).to_csv(notes / "partial_log.csv", index=False)  # another run's rows
    (notes / "config.yaml").write_text("algo: ours\n")
    _run(source, {"progress.csv": _log(4)})

    lines = collect_long_runs.collect(source, "six_tasks", repo)

    assert "another run's" in lines[0]
    pd.testing.assert_frame_equal(pd.read_csv(notes / "partial_log.csv"), _log(4))
    pd.testing.assert_frame_equal(pd.read_csv(notes / "earlier/partial_log.csv"), _log(8, prr_shift=0.01))
    assert (notes / "earlier/config.yaml").read_text() == "algo: ours\n"


def test_the_same_runs_partial_log_is_replaced_when_behind_and_kept_when_ahead(tmp_path):
    source, repo = tmp_path / "out", tmp_path / "repo"
    notes = repo / "results/notes/budget/six_tasks" / CELL
    notes.mkdir(parents=True)
    ahead = _log(6).assign(cpu_time_s=lambda d: d.cpu_time_s + 7)  # the same rows, another process's timing
    ahead.to_csv(notes / "partial_log.csv", index=False)
    run = _run(source, {"progress.csv": _log(4)})

    assert "further along" in collect_long_runs.collect(source, "six_tasks", repo)[0]
    pd.testing.assert_frame_equal(pd.read_csv(notes / "partial_log.csv"), ahead)

    _log(9).to_csv(run / "progress.csv", index=False)
    collect_long_runs.collect(source, "six_tasks", repo)
    pd.testing.assert_frame_equal(pd.read_csv(notes / "partial_log.csv"), _log(9))
    assert not (notes / "earlier").exists()


def test_a_finished_run_replaces_the_cells_older_run_and_its_partial_logs(tmp_path):
    """Its own evaluations so far go; an earlier run's, whose checkpoint was lost, stay on record."""
    source, repo = tmp_path / "out", tmp_path / "repo"
    older, notes = repo / "results/six_tasks" / CELL, repo / "results/notes/budget/six_tasks" / CELL
    (notes / "earlier").mkdir(parents=True)
    _log(8, prr_shift=0.01).to_csv(notes / "earlier/partial_log.csv", index=False)
    _log(4).to_csv(notes / "partial_log.csv", index=False)
    (notes / "config.yaml").write_text("algo: ours\n")
    older.mkdir(parents=True)
    (older / "stale.txt").write_text("x")
    _run(source, {"log.csv": _log(5), "policy.pt": "p", "policy_avg.pt": "a", "checkpoint.pt": "c"})

    collect_long_runs.collect(source, "six_tasks", repo)

    assert sorted(p.name for p in older.iterdir()) == ["config.yaml", "log.csv", "policy.pt", "policy_avg.pt"]
    assert sorted(str(p.relative_to(notes)) for p in notes.rglob("*")) == ["earlier", "earlier/partial_log.csv"]

    (notes / "earlier/partial_log.csv").unlink()
    (notes / "earlier").rmdir()
    _log(4).to_csv(notes / "partial_log.csv", index=False)
    collect_long_runs.collect(source, "six_tasks", repo)
    assert not notes.exists()  # nothing else was there


def test_a_run_of_another_preset_is_refused_by_its_config_file(tmp_path):
    _run(tmp_path / "out", {"progress.csv": _log(2)}, preset="laptop")
    with pytest.raises(ValueError, match=r"config.yaml: preset 'laptop', expected 'six_tasks'"):
        collect_long_runs.collect(tmp_path / "out", "six_tasks", tmp_path / "repo")


def test_a_source_that_is_not_a_folder_of_runs_is_refused_by_name(tmp_path, monkeypatch, capsys):
    for source, said in ((tmp_path / "missing", "not a folder"), (tmp_path, "no <task>/ds<N>/<algo>/seed<K>/config.yaml")):
        monkeypatch.setattr("sys.argv", ["collect_long_runs.py", str(source), "--preset", "six_tasks"])
        with pytest.raises(SystemExit):
            collect_long_runs.main()
        assert f"source {source}: {said}" in capsys.readouterr().err
