"""Bring runs trained outside the work tree into the repository.

Long runs train from a fixed worktree with their run directories (and checkpoints) elsewhere; this
copies what the repository keeps of each run below SOURCE (``<task>/ds<N>/<algo>/seed<K>/``):

- a finished run (``log.csv``): its ``config.yaml``, ``log.csv`` and policies into
  ``results/<preset>/...``, replacing the cell's older run there, and its evaluations under
  ``results/notes/budget/<preset>/...`` are removed (its log supersedes them), while those of earlier
  runs of it whose checkpoints were lost (``earlier*/``, below) stay there;
- an unfinished run (``progress.csv``): its ``config.yaml`` and evaluations so far, as
  ``partial_log.csv``, under ``results/notes/budget/<preset>/...``. A committed partial log that is not
  this run's (its rows differ from this run's at the same interactions: an earlier run of the same
  settings, whose checkpoint was lost) moves to ``earlier/`` beside it, so that what it did stays on
  record; one of this run's that is further along than its ``progress.csv`` is kept.

    python tools/collect_long_runs.py /work/longruns_out/six_tasks --preset six_tasks

Then render the reports again, ``snakemake --cores 1 all`` (the preset's figures and tables) and
``python -m algos report paper_tables --preset <preset>`` (*The grid's runs* reads the partial logs),
``python -m algos report results`` and ``python -m algos report readme``, and commit.
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

import pandas as pd
import yaml

from algos.analysis.reports import BUDGET_NOTES
from algos.core.files import PARTIAL_LOG, preset_run_dir
from algos.harness.context import TIMING_COLUMNS  # differ between two processes computing the same rows

KEPT_FILES = ("config.yaml", "log.csv", "policy.pt", "policy_avg.pt")  # a finished run's, as committed
EARLIER = "earlier"  # an earlier run's partial log, beside the current run's
NOTE_FILES = (PARTIAL_LOG, "config.yaml")  # an unfinished run's, under results/notes/budget/


def run_dirs(source: Path) -> list[Path]:
    """The run directories below ``source``: ``<task>/ds<N>/<algo>/seed<K>`` holding a config.yaml."""
    pattern = preset_run_dir(Path(), "*", "*", "*", "*") / "config.yaml"
    return sorted(p.parent for p in source.glob(str(pattern)))


def same_run(committed: pd.DataFrame, progress: pd.DataFrame) -> bool:
    """Whether two logs are one run's: their rows agree, timing aside, wherever both have them."""
    if list(committed.columns) != list(progress.columns):
        return False
    n, keep = min(len(committed), len(progress)), [c for c in committed.columns if c not in TIMING_COLUMNS]
    return committed[keep].iloc[:n].reset_index(drop=True).equals(progress[keep].iloc[:n].reset_index(drop=True))


def _move_earlier(notes: Path) -> Path:
    """Move the partial log and config in ``notes`` to a free ``earlier``, ``earlier_2``, ... folder."""
    n, target = 1, notes / EARLIER
    while target.exists():
        n += 1
        target = notes / f"{EARLIER}_{n}"
    target.mkdir()
    for name in NOTE_FILES:
        if (notes / name).exists():
            shutil.move(notes / name, target / name)
    return target


def collect_finished(run: Path, results: Path, notes: Path) -> str:
    if results.exists():
        shutil.rmtree(results)
    results.mkdir(parents=True)
    for name in KEPT_FILES:
        if (run / name).exists():
            shutil.copy2(run / name, results / name)
    for name in NOTE_FILES:  # an earlier run's (``earlier*/``) stays on record
        (notes / name).unlink(missing_ok=True)
    if notes.is_dir() and not any(notes.iterdir()):
        notes.rmdir()
    return f"finished -> {results}"


def collect_unfinished(run: Path, notes: Path) -> str:
    progress = pd.read_csv(run / "progress.csv")
    committed_log = notes / PARTIAL_LOG
    said = ""
    if committed_log.exists():
        committed = pd.read_csv(committed_log)
        if not same_run(committed, progress):
            said = f"; the committed partial log was another run's, moved to {_move_earlier(notes)}"
        elif len(committed) > len(progress):
            return f"kept {committed_log}: it is further along ({len(committed)} rows, here {len(progress)})"
    notes.mkdir(parents=True, exist_ok=True)
    shutil.copy2(run / "config.yaml", notes / "config.yaml")
    shutil.copy2(run / "progress.csv", committed_log)
    last = progress.iloc[-1]
    return f"partial -> {committed_log} ({int(last.episodes):,} episodes, {int(last.interactions):,} interactions){said}"


def collect(source: Path, preset: str, root: Path = Path(".")) -> list[str]:
    """Copy every run below ``source`` into ``root``'s results; one line per run saying what was done."""
    lines = []
    for run in run_dirs(source):
        rel = run.relative_to(source)
        recorded = yaml.safe_load((run / "config.yaml").read_text()).get("preset")
        if recorded != preset:
            raise ValueError(f"{run / 'config.yaml'}: preset {recorded!r}, expected {preset!r}; nothing copied from it on")
        results, notes = root / "results" / preset / rel, root / BUDGET_NOTES / preset / rel
        if (run / "log.csv").exists():
            lines.append(f"{rel}: {collect_finished(run, results, notes)}")
        elif (run / "progress.csv").exists():
            lines.append(f"{rel}: {collect_unfinished(run, notes)}")
        else:
            lines.append(f"{rel}: no evaluation yet, nothing copied")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("source", type=Path, help="folder of <task>/ds<N>/<algo>/seed<K> run directories")
    parser.add_argument("--preset", required=True, help="the preset the runs belong to (results/<preset>)")
    args = parser.parse_args()
    if not args.source.is_dir():
        parser.error(f"source {args.source}: not a folder")
    try:
        lines = collect(args.source, args.preset)
    except ValueError as e:
        parser.error(str(e))
    if not lines:
        parser.error(f"source {args.source}: no <task>/ds<N>/<algo>/seed<K>/config.yaml below it")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
