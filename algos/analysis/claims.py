"""The *Claims* section of ``paper_tables.md``: each of the paper's claims, the rule that decides it,
the measured numbers, and a verdict: *holds*, *does not hold*, or *not testable at this preset's
budget*.

A claim about reaching the expert cannot be refuted by a run that stopped before the paper's budget,
M episodes (Algorithm 1's loop; Appendix B: 2,000, Humanoid 10,000), so a cell where Ours did not
reach PRR 0.9 and whose Ours runs stopped at their interaction cap before M episodes is *not
testable* rather than *does not hold*; a run that completed M episodes is at the paper's budget
whatever its interactions. A comparison between two methods neither of which reached PRR 0.5 says
nothing about either and is *not testable* as well; one between runs of different lengths compares
them at the shorter run's last evaluation, unless every run of both completed the paper's M episodes
(the same budget, the paper's, however many interactions each took). The numbers come from
the tables beside the runs (``final.csv``, ``interactions.csv``, ``table1.csv``) and, for Hopper, from
the study (``results/study/study.csv``) where it has been run; C2 and C3 on Hopper ds 4 are decided
again against the GAIL the paper compared with (the paper preset's 50,000 pairs per iteration, one
seed) where that run or its early stop's note exists.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from algos.analysis.metrics import cpu_kinds, cpu_time_kind, interactions_to, mean_time_to_expert
from algos.core.config import DISPLAY_NAMES, load_preset
from algos.core.files import PAPER_GAIL_NOTES, PAPER_GAIL_RUNS, STUDY_CSV
from algos.core.machine import NOT_RECORDED
from algos.core.tasks import get_task

REACHED = 0.9  # "PRR about 1"
MEANINGFUL = 0.5  # below this for both methods, a comparison is not testable
MARGIN = 0.05  # differences of final PRR smaller than this count as equal
HOLDS, FAILS, UNTESTABLE = "holds", "does not hold", "not testable at this preset's budget"


class Budget(NamedTuple):
    """How far a method's finished runs of a cell trained, over their seeds (their last log rows):
    episodes and interactions (min, max); ``m``: the paper's M episodes on the task."""

    episodes: tuple[int, int] | None  # None: no finished run
    interactions: tuple[int, int] | None
    m: int

    @property
    def at_paper(self) -> bool:
        """Every run completed the paper's M episodes."""
        return self.episodes is not None and self.episodes[0] >= self.m

    @property
    def episodes_text(self) -> str:
        if self.episodes is None:
            return f"no finished run of the paper's {self.m:,} episodes"
        return f"{_span(self.episodes)} of {self.m:,} episodes ({_span(self.interactions)} interactions)"


def _span(pair: tuple[int, int]) -> str:
    low, high = pair
    return f"{low:,}" if low == high else f"{low:,}-{high:,}"


def _last_rows(runs: pd.DataFrame, task: str, ds: int, algo: str, upto: float = np.inf) -> pd.DataFrame:
    """Each seed's last log row of ``algo`` in the cell, among the rows at or before ``upto`` interactions."""
    rows = runs[(runs.task == task) & (runs.ds == ds) & (runs.algo == algo) & (runs.interactions <= upto)]
    if rows.empty:
        return rows
    return rows.sort_values("interactions", kind="stable").groupby("seed").tail(1)


def run_budget(runs: pd.DataFrame, task: str, ds: int, algo: str = "ours", upto: float = np.inf) -> Budget:
    """The ``Budget`` of ``algo``'s finished runs in the cell (``load_runs``' frame), up to ``upto``
    interactions."""
    last, m = _last_rows(runs, task, ds, algo, upto), get_task(task).paper_episodes
    if last.empty or "episodes" not in last:
        return Budget(None, None, m)
    pair = lambda column: (int(last[column].min()), int(last[column].max()))  # noqa: E731
    return Budget(pair("episodes"), pair("interactions"), m)


def gail_budget(preset: dict, task: str) -> tuple[int, int]:
    """(pairs per TRPO iteration, total interactions) of the preset's GAIL on ``task``."""
    g = {**preset["gail"], **preset["gail"].get("task_overrides", {}).get(task, {})}
    return g["steps_per_iter"], g["steps_per_iter"] * g["iterations"]


class Finding(NamedTuple):
    """A claim's verdict on one cell, and the numbers it rests on (``text`` ends with the verdict)."""

    task: str
    ds: int
    verdict: str
    text: str


def _final(final: pd.DataFrame, task: str, ds: int, algo: str) -> float | None:
    row = final[(final.task == task) & (final.ds == ds) & (final.algo == algo)]
    return float(row.final_prr.iloc[0]) if not row.empty else None


def _to(inter: pd.DataFrame, task: str, ds: int, algo: str, level: float) -> float | None:
    row = inter[(inter.task == task) & (inter.ds == ds) & (inter.algo == algo)]
    return float(row[f"to_{level}"].iloc[0]) if not row.empty else None


def _seeds_so_far(preset: dict, counts: dict[str, int]) -> str:
    """" (seeds so far: GAIL 1 of 3)" where a method's finding rests on fewer seeds than the preset
    runs (a grid still being trained); "" where every method has all of them."""
    want = len(preset["seeds"])
    short = [f"{DISPLAY_NAMES[algo]} {n}" for algo, n in counts.items() if n < want]
    return f" (seeds so far: {', '.join(short)} of {want})" if short else ""


def _n_seeds(table: pd.DataFrame, task: str, ds: int, algos: tuple[str, ...]) -> dict[str, int]:
    """Seeds behind each method's row of ``table`` (``final.csv`` or ``interactions.csv``) in a cell."""
    cell = table[(table.task == task) & (table.ds == ds)]
    return {algo: int(cell[cell.algo == algo].n.iloc[0]) for algo in algos if (cell.algo == algo).any()}


def _overall(verdicts: list[str]) -> str:
    if not verdicts:
        return UNTESTABLE
    if FAILS in verdicts:
        return FAILS
    return HOLDS if all(v == HOLDS for v in verdicts) else UNTESTABLE


def _cells(final: pd.DataFrame) -> list[tuple[str, int]]:
    return list(dict.fromkeys(zip(final.task, final.ds)))


def claim_c1(preset, final, inter, t1, runs) -> tuple[str, list[str]]:
    lines = []
    for task, ds in _cells(final):
        prr = _final(final, task, ds, "ours")
        if prr is None:
            continue
        budget = run_budget(runs, task, ds)
        v = HOLDS if prr >= REACHED else (FAILS if budget.at_paper else UNTESTABLE)
        averaged = _final(final, task, ds, "ours_avg")
        also = "" if averaged is None else f"; its averaged policy (beyond the paper) {averaged:.2f}"
        seeds = _seeds_so_far(preset, _n_seeds(final, task, ds, ("ours",)))
        lines.append(Finding(task, ds, v, f"{task} ds {ds}: final PRR {prr:.2f}{also}, after "
                                          f"{budget.episodes_text}{seeds}: {v}"))
    return _overall([f.verdict for f in lines]), lines


def _c2_verdict(ours: float, gail: float, gail_total: int, ours_short: str) -> tuple[str, str]:
    """C2's rule on one cell: interactions to PRR 0.9 of Ours and GAIL (inf: never), GAIL's
    interactions run, and the verdict where Ours never reached it."""
    if not np.isfinite(ours):
        return ours_short, "Ours never reached it"
    if np.isfinite(gail):
        return (HOLDS if gail / ours >= 10 else FAILS), f"GAIL / Ours = {gail / ours:.1f}"
    bound = gail_total / ours
    return (HOLDS if bound >= 10 else UNTESTABLE), f"GAIL never reached it in {gail_total:,}: ratio > {bound:.1f}"


def claim_c2(preset, final, inter, t1, runs) -> tuple[str, list[str]]:
    lines = []
    for task, ds in _cells(final):
        ours, gail = _to(inter, task, ds, "ours", REACHED), _to(inter, task, ds, "gail", REACHED)
        if ours is None or gail is None:
            continue
        pairs, gail_total = gail_budget(preset, task)
        budget = run_budget(runs, task, ds)
        v, what = _c2_verdict(ours, gail, gail_total, FAILS if budget.at_paper else UNTESTABLE)
        averaged = _to(inter, task, ds, "ours_avg", REACHED)
        also = "" if averaged is None else f" (its averaged policy, beyond the paper: {_n(averaged)})"
        seeds = _seeds_so_far(preset, _n_seeds(inter, task, ds, ("ours", "gail")))
        lines.append(Finding(task, ds, v, f"{task} ds {ds} (GAIL {pairs:,} pairs per iteration, Ours: "
                                          f"{budget.episodes_text}): interactions to PRR {REACHED}: Ours {_n(ours)}{also}, "
                                          f"GAIL {_n(gail)}; {what}{seeds}: {v}"))
    return _overall([f.verdict for f in lines]), lines


def _c3_verdict(ratio: float, criterion_gail: str, criterion_ours: str) -> str:
    """C3's rule on one cell: GAIL's CPU time over Ours' to the expert, and each one's criterion."""
    return (HOLDS if ratio >= 1 else FAILS) if criterion_gail == criterion_ours == "a" else UNTESTABLE


def claim_c3(preset, final, inter, t1, runs) -> tuple[str, list[str]]:
    lines = []
    for row in t1.itertuples(index=False):
        v = _c3_verdict(row.ratio, row.criterion_gail, row.criterion_ours)
        pairs, _ = gail_budget(preset, row.task)
        kind = getattr(row, "ours_time_kind", "single runs")
        cpus = {a: getattr(row, f"cpus_{a}", NOT_RECORDED) for a in ("gail", "ours")}  # a table1.csv from before them
        seeds = _seeds_so_far(preset, {"ours": row.n_ours, "gail": row.n_gail})
        lines.append(Finding(row.task, row.ds, v, f"{row.task} ds {row.ds} (GAIL {pairs:,} pairs per iteration; "
                                                  f"Ours' CPU time: {kind}): ratio {row.ratio:.2f} (paper "
                                                  f"{row.paper_ratio:.2f}), criteria GAIL {row.criterion_gail} / "
                                                  f"Ours {row.criterion_ours}{seeds}; CPUs: GAIL "
                                                  f"{cpus['gail']}, Ours {cpus['ours']}: {v}"))
    return _overall([f.verdict for f in lines]), lines


def _common_end(runs: pd.DataFrame, task: str, ds: int, algos: tuple[str, str]) -> float | None:
    """Where two methods' runs of a cell trained for different interactions (both interacting), the
    shorter one's last evaluation (the least of its seeds' last interactions); else None."""
    ends = []
    for algo in algos:
        last = _last_rows(runs, task, ds, algo)
        if last.empty or not last.interactions.max():  # BC does not interact
            return None
        ends.append((int(last.interactions.max()), int(last.interactions.min())))
    (long_a, short_a), (long_b, short_b) = ends
    return None if long_a == long_b else float(short_b if long_a > long_b else short_a)


def _compare(preset, final, runs, task, ds, better: str, worse: str) -> tuple[str, str]:
    """Is ``better``'s final PRR above ``worse``'s in this cell? Runs of different lengths (not all at
    the paper's M episodes) are compared at the shorter run's last evaluation (the mean over seeds of
    each one's PRR there). Not testable where neither reached PRR 0.5, or where ``better`` (an Ours
    variant) is still short of the expert before the paper's budget (its runs, or the shorter ones
    compared with them, short of M episodes)."""
    a, b = _final(final, task, ds, better), _final(final, task, ds, worse)
    if a is None or b is None:
        return "", ""
    at_paper, worse_at_paper = (run_budget(runs, task, ds, algo).at_paper for algo in (better, worse))
    if at_paper and worse_at_paper:  # the same budget, the paper's, whatever the interactions
        end, where = None, " (each after the paper's M episodes)"
    else:
        end, where = _common_end(runs, task, ds, (better, worse)), ""
    if end is not None:  # where both ran, which is short of M episodes for one of them at least
        a, b = (float(_last_rows(runs, task, ds, algo, end).prr.mean()) for algo in (better, worse))
        at_paper, where = False, f" at {end:,.0f} interactions (the shorter runs' last evaluation)"
    if max(a, b) < MEANINGFUL or (a < REACHED and not at_paper and a <= b + MARGIN):
        v = UNTESTABLE
    else:
        v = HOLDS if a > b + MARGIN else FAILS
    gap = " (within the margin: no clear difference)" if abs(a - b) <= MARGIN else ""
    seeds = _seeds_so_far(preset, _n_seeds(final, task, ds, (better, worse)))
    return v, f"{DISPLAY_NAMES[better]} {a:.2f}, {DISPLAY_NAMES[worse]} {b:.2f}{where}{gap}{seeds}"


def claim_c4(preset, final, inter, t1, runs) -> tuple[str, list[str]]:
    return _pairwise(preset, final, runs, [("ours", "ours_nossf")])


def claim_c5(preset, final, inter, t1, runs) -> tuple[str, list[str]]:
    return _pairwise(preset, final, runs, [("ours", "bc"), ("ours", "bc_stochastic"), ("ours", "ours_int")])


def _pairwise(preset, final, runs, pairs) -> tuple[str, list[str]]:
    lines = []
    for task, ds in _cells(final):
        for better, worse in pairs:
            v, numbers = _compare(preset, final, runs, task, ds, better, worse)
            if v:
                lines.append(Finding(task, ds, v, f"{task} ds {ds}: final PRR {numbers}: {v}"))
    return _overall([f.verdict for f in lines]), lines


def claim_c6(preset, final, inter, t1, runs) -> tuple[str, list[str]]:
    """Mean PRR over the interactions both methods ran (the area under each mean curve)."""
    lines = []
    hopper = runs[(runs.task == "hopper") & runs.algo.isin(["ours", "mgail"])]
    for ds, cell in hopper.groupby("ds"):
        curves = {a: cell[cell.algo == a].groupby("interactions").prr.mean() for a in ("ours", "mgail")}
        if any(c.empty for c in curves.values()):
            continue
        end = min(c.index.max() for c in curves.values())
        grid = np.linspace(0, end, 101)
        area = {a: float(np.interp(grid, c.index, c.values).mean()) for a, c in curves.items()}
        best = max(float(c[c.index <= end].max()) for c in curves.values())
        v = UNTESTABLE if best < MEANINGFUL else (HOLDS if area["ours"] > area["mgail"] + MARGIN else FAILS)
        seeds = _seeds_so_far(preset, {a: cell[cell.algo == a].seed.nunique() for a in ("ours", "mgail")})
        lines.append(Finding("hopper", ds, v, f"hopper ds {ds}: mean PRR over the first {end:,.0f} interactions: "
                                              f"Ours {area['ours']:.2f}, MGAIL {area['mgail']:.2f}{seeds}: {v}"))
    return _overall([f.verdict for f in lines]), lines


def _n(x: float) -> str:
    return f"{x:,.0f}" if np.isfinite(x) else "never"


CLAIMS = [
    ("C1", "Ours reaches PRR about 1 on every task (Figure 1)",
     f"final PRR of Ours >= {REACHED} in every cell; a cell below it whose Ours runs stopped at their "
     "interaction cap before the paper's M episodes is not testable", claim_c1),
    ("C2", "Ours needs at least ten times fewer interactions than GAIL to get there",
     f"interactions to PRR {REACHED} (median over seeds): GAIL / Ours >= 10; where GAIL never reached it, "
     "its whole budget over Ours' gives a lower bound", claim_c2),
    ("C3", "GAIL needs several times the CPU time of Ours to reach the expert (Table 1)",
     "both methods reached PRR 1 (criterion a in Table 1) and GAIL's time / Ours' >= 1; a cell with "
     "criterion b is not testable", claim_c3),
    ("C4", "The state screening function helps: Ours beats Ours\\SSF",
     f"final PRR of Ours above Ours\\SSF's by more than {MARGIN}; not testable where neither reached "
     f"{MEANINGFUL}, or where Ours is below PRR {REACHED} and not ahead before the paper's M episodes; runs "
     "of different lengths compared at the shorter runs' last evaluation, unless all of both completed "
     "the paper's M episodes",
     claim_c4),
    ("C5", "BC and Ours\\int stay below Ours",
     f"final PRR of Ours above BC's and Ours\\int's by more than {MARGIN}; not testable as for C4",
     claim_c5),
    ("C6", "Ours is more sample-efficient than MGAIL on Hopper (Figure 2)",
     f"mean PRR over the interactions both ran: Ours above MGAIL by more than {MARGIN}; not testable where "
     f"neither reached {MEANINGFUL}", claim_c6),
]


def study_lines(study_csv: Path = STUDY_CSV) -> list[str]:
    """The study's Ours variants on Hopper, for the claims that concern it, as Markdown list items:
    the longest runs first, then by area under the PRR curve."""
    if not study_csv.is_file():
        return ["- The study (`snakemake study --config preset=study`) has not been run."]
    table = pd.read_csv(study_csv)
    # the readings of the paper, not the precision check (the same reading in bfloat16 products)
    ours = table[(table.task == "hopper") & (table.method == "Ours") & (table.phase != "precision")].sort_values(
        ["interactions", "AUC"], ascending=False)
    lines = [f"- The study on Hopper ({study_csv.parent / 'study.md'}), Ours' variants, the longest runs first, "
             "then by area under the PRR curve:"]
    lines += [f"  - `{r['variant']}` ({_seeds(r)}, {r['interactions']:,} interactions): final PRR "
              f"{r['final PRR']:.2f} ({r['min']:.2f}-{r['max']:.2f}), best {r['best PRR']:.2f}, "
              f"PRR 0.9 at some evaluation in {r['reached 0.9']} of {r['n']} seeds"
              for _, r in ours.head(5).iterrows()]
    return lines


def _seeds(row: dict) -> str:
    """``row``'s seeds, with how many are partial (unfinished runs' evaluations so far)."""
    partial = row["n"] - row.get("finished", row["n"])
    return f"{row['n']} seeds" + (f", {partial} of them partial, so far" if partial else "")


def _finished(study: pd.DataFrame) -> pd.Series:
    """The study rows whose every run ran to its budget."""
    return study["finished"] == study["n"] if "finished" in study else pd.Series(True, index=study.index)


class PaperGailSeed(NamedTuple):
    """One seed of the paper-settings GAIL as the claims read it."""

    seed: int
    run_dir: Path  # the directory of its log and config.yaml
    log: pd.DataFrame
    ran: str  # how far it ran, with its file
    # stopped before PRR 1 and before its budget: its interactions to a level it has not reached are unknown
    early: bool


def _paper_gail_log(seed: int, run: Path, note: Path) -> PaperGailSeed | None:
    """Seed ``seed`` of the paper-settings GAIL, from its finished run or the note of a stop before its
    budget (at its first evaluation with PRR >= 1, or early); None where it has neither."""
    if run.is_file():
        log = pd.read_csv(run)
        ran = f"finished at {int(log.interactions.max()):,} interactions (`{run}`)"
        return PaperGailSeed(seed, run.parent, log, ran, False)
    if not note.is_file():
        return None
    log = pd.read_csv(note)
    last = int(log.interactions.max())
    if log.prr.iloc[-1] >= 1.0 and (log.prr.iloc[:-1] < 1.0).all():
        ran = f"stopped at its first evaluation with PRR >= 1.0, {last:,} interactions (`{note}`)"
        return PaperGailSeed(seed, note.parent, log, ran, False)
    return PaperGailSeed(seed, note.parent, log, f"stopped early at {last:,} interactions (`{note}`)", True)


def _gail_median_to(seeds: list[PaperGailSeed], level: float) -> tuple[float, float]:
    """The range of GAIL's median interactions to PRR ``level`` over ``seeds``: a seed stopped early
    below it counts at the interactions it ran for the low end and as never for the high end (the two
    agree where it does not decide the median); a finished seed that never reached it counts as never."""
    to = [interactions_to(s.log, level) for s in seeds]
    low = [float(s.log.interactions.max()) if s.early and not np.isfinite(t) else t for s, t in zip(seeds, to)]
    return float(np.median(low)), float(np.median(to))


def _c2_against(ours: float, gail: tuple[float, float], budget: int) -> tuple[str, str, str]:
    """C2's rule against the paper-settings GAIL, whose median interactions to PRR 0.9 lie in ``gail``
    (low, high; ``budget``: a finished seed's interactions): decided where the whole range is on one
    side of ten times Ours'. GAIL's median in words, the reason and the verdict."""
    low, high = gail
    if not np.isfinite(ours) or np.isfinite(low) and low == high:  # one cell's rule: a known median
        verdict, what = _c2_verdict(ours, low, budget, UNTESTABLE)
        return _n(high), what, verdict
    if not np.isfinite(low):  # the median seed ran its whole budget without reaching it
        verdict = HOLDS if budget / ours >= 10 else UNTESTABLE
        return "never", f"GAIL's median seed never reached it in {budget:,}: ratio > {budget / ours:.1f}", verdict
    verdict = HOLDS if low / ours >= 10 else FAILS if high / ours < 10 else UNTESTABLE
    early = "a seed stopped early below it decides GAIL's median"
    if np.isfinite(high):
        return f"{low:,.0f} to {high:,.0f}", f"{early}: GAIL / Ours = {low / ours:.1f} to {high / ours:.1f}", verdict
    return f"{low:,.0f} or more", f"{early}: GAIL / Ours > {low / ours:.1f}", verdict


def paper_gail_lines(study_csv: Path = STUDY_CSV, runs: Sequence[Path] = PAPER_GAIL_RUNS,
                     notes: Sequence[Path] = PAPER_GAIL_NOTES) -> dict[str, list[str]]:
    """C2's and C3's rules on Hopper ds 4 against the GAIL the paper compared with (the paper preset's
    settings, 50,000 pairs per iteration; ``runs[k]`` and ``notes[k]``: seed k's finished log and
    note), beside each finished Ours variant of the study whose median run reached PRR 0.9; Markdown
    list items per claim. GAIL's interactions to PRR 0.9 are the median over its seeds
    (``_gail_median_to``: a range where a seed stopped early decides it); its CPU time to the expert
    the mean over its seeds, as in Table 1."""
    pairs, budget = gail_budget(load_preset("paper"), "hopper")
    seeds = [found for seed, (run, note) in enumerate(zip(runs, notes))
             if (found := _paper_gail_log(seed, run, note)) is not None]
    if not seeds or not study_csv.is_file():
        return {}
    study = pd.read_csv(study_csv)
    fast = study[(study.task == "hopper") & (study.ds == 4) & (study.method == "Ours") & _finished(study)
                 & np.isfinite(study["to PRR 0.9"])].sort_values("to PRR 0.9")
    if fast.empty:
        return {}
    gail_to = _gail_median_to(seeds, REACHED)
    gail_cpu, gail_crit, _ = mean_time_to_expert([s.log for s in seeds])
    gail_cpus = cpu_kinds([str(s.run_dir) for s in seeds])
    paper_ratio = get_task("hopper").paper_ratio(4)
    over = f"{len(seeds)} seeds, the median of their interactions and the mean of their CPU times: " \
        if len(seeds) > 1 else ""
    head = (f"hopper ds 4 against the paper's GAIL ({pairs:,} pairs per iteration, to PRR 1 or its "
            f"{budget:,} interactions, the study's stop rule; {over}"
            + "; ".join(f"seed {s.seed} {s.ran}" for s in seeds) + ")")
    c2, c3 = [f"- {head}:"], [f"- {head}:"]
    for r in fast.to_dict("records"):
        gail, what, v = _c2_against(r["to PRR 0.9"], gail_to, budget)
        c2.append(f"  - the study's `{r['variant']}` ({r['n']} seeds): interactions to PRR {REACHED}: "
                  f"Ours {_n(r['to PRR 0.9'])}, GAIL {gail}; {what}: {v}")
        dirs = r["runs"].split()
        ours_cpu, ours_crit, _ = mean_time_to_expert([pd.read_csv(Path(d) / "log.csv") for d in dirs])
        v = _c3_verdict(gail_cpu / ours_cpu, gail_crit, ours_crit)
        c3.append(f"  - the study's `{r['variant']}` (Ours' CPU time: {cpu_time_kind(dirs)}): CPU s to the "
                  f"expert: GAIL {gail_cpu:,.0f}, Ours {ours_cpu:,.0f}; ratio {gail_cpu / ours_cpu:.2f} (paper "
                  f"{paper_ratio:.2f}), criteria GAIL {gail_crit} / Ours {ours_crit}; CPUs: GAIL {gail_cpus}, "
                  f"Ours {cpu_kinds(dirs)}: {v}")
    return {"C2": c2, "C3": c3}


SHORT = {HOLDS: "holds", FAILS: "does not hold", UNTESTABLE: "not testable"}
COMBINED = ("A claim's verdict over all cells (and a cell's, where a claim has several findings there): "
            "*does not hold* if any finding does not hold, *holds* if every finding holds, else *not testable*.")


def verdict_table(preset: dict, findings: dict[str, list[Finding]], runs: pd.DataFrame) -> list[str]:
    """Markdown lines: one row per cell that any claim decided, the episodes Ours' runs completed of
    the paper's M (with the interactions that took), and each claim's verdict there (several findings
    in one cell, as C5's two comparisons, combine as the overall verdict does); "-" where the claim
    has no finding in the cell."""
    cells = list(dict.fromkeys((f.task, f.ds) for key in findings for f in findings[key]))
    order = {task: i for i, task in enumerate(preset["tasks"])}
    cells.sort(key=lambda cell: (order.get(cell[0], len(order)), cell[1]))
    if not cells:
        return []
    keys = list(findings)
    lines = ["Per cell (the details and the numbers follow, claim by claim):", "",
             "| task | ds | Ours' episodes of the paper's M (interactions) | "
             + " | ".join(keys) + " |",
             "|" + "---|" * (3 + len(keys))]
    for task, ds in cells:
        budget = run_budget(runs, task, ds)
        cell = "-" if budget.episodes is None else (f"{_span(budget.episodes)} of {budget.m:,} "
                                                   f"({_span(budget.interactions)})")
        verdicts = []
        for key in keys:
            here = [f.verdict for f in findings[key] if (f.task, f.ds) == (task, ds)]
            verdicts.append(SHORT[_overall(here)] if here else "-")
        lines.append(f"| {task} | {ds} | {cell} | " + " | ".join(verdicts) + " |")
    return [*lines, ""]


def read_tables(tables_dir: Path) -> dict[str, pd.DataFrame]:
    """The preset's tables the claims read: ``final.csv``, ``interactions.csv``, ``table1.csv``."""
    return {name: pd.read_csv(Path(tables_dir) / f"{name}.csv") for name in ("final", "interactions", "table1")}


def decide_claims(preset: dict, tables: dict[str, pd.DataFrame],
                  runs: pd.DataFrame) -> dict[str, tuple[str, list[Finding]]]:
    """Each claim's key -> (overall verdict, its findings per cell), from ``read_tables``' tables and
    ``runs`` (``load_runs``)."""
    return {key: decide(preset, tables["final"], tables["interactions"], tables["table1"], runs)
            for key, _, _, decide in CLAIMS}


def readme_markdown(preset: dict, tables_dir: Path, runs: pd.DataFrame) -> str:
    """The README's short form of the Claims: the verdict of each claim per cell and over all cells."""
    decided = decide_claims(preset, read_tables(tables_dir), runs)
    per_cell = verdict_table(preset, {key: findings for key, (_, findings) in decided.items()}, runs)[2:-1]
    if not per_cell:
        return "No cell of this preset has the runs any claim needs yet.\n"
    overall = " | ".join(SHORT[verdict] for verdict, _ in decided.values())
    claims = "; ".join(f"{key}: {claim}" for key, claim, _, _ in CLAIMS)
    return "\n".join([*per_cell, f"| all cells | | | {overall} |", "", f"{COMBINED} {claims}.", ""])


def claims_markdown(preset: dict, tables_dir: Path, runs: pd.DataFrame) -> str:
    """The *Claims* section for the tasks ``preset`` ran."""
    tables = read_tables(tables_dir)
    out = ["## Claims", "",
           f"Each claim of the paper, the rule that decides it here, and the verdict: *{HOLDS}*, *{FAILS}*, "
           f"or *{UNTESTABLE}* (a run that stopped long before the paper's budget cannot refute a claim "
           "about where training ends; a comparison of two methods that both stayed below PRR "
           f"{MEANINGFUL} says nothing about either).", ""]
    decided = decide_claims(preset, tables, runs)
    out += verdict_table(preset, {key: findings for key, (_, findings) in decided.items()}, runs)
    out += [COMBINED, ""]
    for key, claim, rule, _ in CLAIMS:
        verdict, lines = decided[key]
        out += [f"### {key}: {claim}", f"Rule: {rule}.", "", f"**Verdict: {verdict}.**", ""]
        out += [f"- {line.text}" for line in lines] or ["- no cell of this preset has the runs this claim needs"]
        if key in ("C1", "C5") and "hopper" in set(tables["final"].task):
            out += study_lines()
        if key in ("C2", "C3") and "hopper" in set(tables["final"].task):
            out += paper_gail_lines().get(key, [])
        out.append("")
    return "\n".join(out)
