"""The generated blocks of the landing pages: the README's Claims' verdicts from the default preset's
committed tables, and Table 2 in ``docs/experts.md`` from the shipped experts' files
(``python -m algos report readme``; tests compare both)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from algos.analysis.claims import readme_markdown
from algos.analysis.runs import load_runs
from algos.core.config import default_preset, load_preset
from algos.core.files import atomic_write_text
from algos.core.performance import read_performance
from algos.core.tasks import TASKS


README_TABLE2 = ("<!-- table2:start (python -m algos report readme) -->", "<!-- table2:end -->")
README_CLAIMS = ("<!-- claims:start (python -m algos report readme, from the default preset's tables) -->",
                 "<!-- claims:end -->")


def experts_markdown(experts_root: Path | str = "experts") -> str:
    """Table 2 for all six tasks from the shipped experts' files, as ``docs/experts.md`` shows it."""
    lines = ["| task (ours / paper) | obs dim | act dim | random (ours) | random (paper) | expert (ours) | "
             "expert (paper) | ours vs paper | TRPO steps (kept chunk) |", "|" + "---|" * 9]
    pm = lambda m, s: f"{m:.2f} ± {s:.2f}"  # noqa: E731
    for spec in TASKS.values():
        folder = Path(experts_root) / spec.name
        head = (f"| {spec.env_id} / {spec.paper_name} | {spec.obs_dim} / {spec.paper_obs_dim} | "
                f"{spec.act_dim} / {spec.paper_act_dim} |")
        paper_random, paper_expert = pm(*spec.paper_random), pm(*spec.paper_expert)
        if not (folder / "performance.json").is_file():
            lines.append(f"{head} not yet | {paper_random} | not yet trained | {paper_expert} | | |")
            continue
        perf = read_performance(folder)
        mean = perf["expert"]["mean"]
        versus = (f"{100 * mean / spec.paper_expert[0]:.0f}%" if spec.paper_expert[0] > 0
                  else f"{mean - spec.paper_expert[0]:+.2f}")
        trained = int(pd.read_csv(folder / "training_log.csv").timesteps.iloc[-1])
        selection = folder / "selection_log.csv"
        scores = pd.read_csv(selection) if selection.is_file() else pd.DataFrame()
        kept = int(scores.timesteps[scores.deterministic_return.idxmax()]) if not scores.empty else trained
        lines.append(f"{head} {pm(perf['random']['mean'], perf['random']['std'])} | {paper_random} | "
                     f"{pm(mean, perf['expert']['std'])} | {paper_expert} | {versus} | {trained:,} ({kept:,}) |")
    return "\n".join(lines) + "\n"


def _replace_block(text: str, markers: tuple[str, str], body: str, source: Path) -> str:
    start, end = markers
    if start not in text or end not in text:
        raise ValueError(f"{source} has no block between {start!r} and {end!r}")
    head, rest = text.split(start, 1)
    return f"{head}{start}\n{body}{end}{rest.split(end, 1)[1]}"


def readme_claims(preset: str) -> str:
    """The README's Claims block: ``claims.readme_markdown`` of ``preset``'s committed tables and runs."""
    return readme_markdown(load_preset(preset), Path("results") / preset, load_runs(preset))


def update_readme(out: Path | str = "README.md", experts_page: Path | str = "docs/experts.md",
                  experts_root: Path | str = "experts") -> bool:
    """Rewrite the generated blocks: the Claims' verdicts of the README at ``out`` from the default
    preset's tables, and ``experts_page``'s Table 2 from the experts' files, saying which changed;
    True if either did."""
    changed = False
    for page, markers, body in ((Path(out), README_CLAIMS, readme_claims(default_preset())),
                                (Path(experts_page), README_TABLE2, experts_markdown(experts_root))):
        text = page.read_text()
        new = _replace_block(text, markers, body, page)
        if new != text:
            atomic_write_text(page, new)
            changed = True
        print(f"[report] {page}: generated block {'rewritten' if new != text else 'already up to date'}")
    return changed
