"""A run's directory, ``<task>/ds<N>/<algo>/seed<K>``, is spelled once: ``algos.core.files.run_dir``
(and ``run_subdir``, the part below a cell). The package, the workflow's rules, tools and benchmarks
call it; none writes ``f"seed{...}"`` or ``f"ds{...}"`` as a path segment."""

from __future__ import annotations

import ast
import re
from pathlib import Path

from algos.cli import member_dirs
from algos.core import study_plan
from algos.core.files import preset_run_dir, run_dir, run_subdir
from tests.conftest import REPO

SEGMENTS = ("seed", "ds")  # the path segments of a run directory that carry a number
SPELLING = REPO / "algos" / "core" / "files.py"
SMK_SEGMENT = re.compile(r"""(?:^|[/"'])(?:seed|ds)\{""", re.M)  # /seed{{seed}} in a rule file's f-string


def segments_spelled(tree: ast.Module) -> list[str]:
    """The f-strings of ``tree`` that build a ``seed<K>`` or ``ds<N>`` path segment: a literal part
    whose last ``/``-separated piece is ``seed`` or ``ds``, followed by a formatted value."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.JoinedStr):
            for part, after in zip(node.values, node.values[1:]):
                if (isinstance(part, ast.Constant) and isinstance(after, ast.FormattedValue)
                        and part.value.rsplit("/", 1)[-1] in SEGMENTS):
                    found.append(ast.unparse(node))
    return found


def _python_files() -> list[Path]:
    return [p for folder in ("algos", "tools", "benchmarks") for p in sorted((REPO / folder).rglob("*.py"))
            if p != SPELLING]


def test_only_core_files_spells_a_run_directory():
    wrong = [f"{p.relative_to(REPO)}: {text}" for p in _python_files()
             for text in segments_spelled(ast.parse(p.read_text()))]
    wrong += [f"{p.relative_to(REPO)}: {m.group()!r}" for p in [REPO / "Snakefile", *sorted((REPO / "rules").glob("*.smk"))]
              for m in SMK_SEGMENT.finditer(p.read_text())]
    assert not wrong, wrong


def test_the_check_sees_the_spellings_of_a_run_directory():
    tree = ast.parse('a = out / algo / f"seed{seed}"\nb = f"{root}/ds{ds}/{algo}"\n'
                     'c = f"[{algo} {task} ds{ds} seed{seed}]"\nd = f"{task}_ds{ds}_{algo}_seed{seed}.log"\n')
    assert sorted(segments_spelled(tree)) == ["f'seed{seed}'", "f'{root}/ds{ds}/{algo}'"]  # not a tag nor a log
    assert SMK_SEGMENT.findall('f"{a}/{{algo}}-{v}/seed{{seed}}"\nf"{LOGS}/{{task}}_ds{{ds}}_seed{{seed}}.log"') == ["/seed{"]
    assert segments_spelled(ast.parse(SPELLING.read_text()))  # the one spelling is found where it is


def test_the_spellings_of_a_run_directory_agree():
    assert run_dir("six_tasks", "hopper", 4, "ours", 2) == Path("results/six_tasks/hopper/ds4") / run_subdir("ours", 2)
    assert preset_run_dir(Path("/x"), "hopper", 4, "ours", 2) == Path("/x/hopper/ds4/ours/seed2")
    template = str(run_dir("smoke", "{task}", "{ds}", "{algo}", "{seed}"))
    assert Path(template.format(task="hopper", ds=4, algo="bc", seed=1)) == run_dir("smoke", "hopper", 4, "bc", 1)
    run = study_plan.StudyRun("1", "hopper", 4, "ours_int", "obsnorm", 1)
    assert run.out == Path("results/study/hopper/ds4/ours_int-obsnorm/seed1")
    assert Path(run.out_template.format(algo="ours_int", seed=1)) == run.out


def test_a_study_run_lies_under_the_study_root(tmp_path, monkeypatch):
    """The study's tests (and any reader) move the study's runs by moving ``study_plan.ROOT``."""
    monkeypatch.setattr(study_plan, "ROOT", tmp_path)
    run = study_plan.StudyRun("1", "hopper", 4, "ours", "paper", 0)
    assert run.out == tmp_path / "hopper" / "ds4" / "ours-paper" / "seed0"
    assert run.out_template == str(tmp_path / "hopper" / "ds4" / "{algo}-paper" / "seed{seed}")
    assert member_dirs(Path("r"), [("ours", 0), ("bc", 3)]) == [Path("r/ours/seed0"), Path("r/bc/seed3")]
