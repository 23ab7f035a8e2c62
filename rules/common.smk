# The preset, the grid and the paths every rule file uses.
import os
import subprocess
import time
from typing import NamedTuple

from algos.core.config import load_preset, runs_on, stopped_cells
from algos.core.files import CLAIM_SOURCES, dataset_file, run_dir
from algos.core.registry import METHODS
from algos.core.report_registry import READS, REPORTS
from algos.core.tasks import get_task


SETTLED = ".snakemake/committed-file-times-settled"


def settle_committed_file_times():
    """On a checkout's first use, give every file git tracks the same time.

    git does not keep file times, so a fresh clone's files carry their checkout order, and Snakemake
    9 reruns a job whose input is newer than its output whatever --rerun-triggers says: a clone
    would re-evaluate the committed experts and retrain every committed run. One time for all of
    them makes the committed experts and results count as up to date; later changes count as usual.
    The marker file records the first use (Snakemake creates .snakemake/ itself before it reads the
    Snakefile, so the folder's existence does not say).
    """
    if os.path.exists(SETTLED):
        return
    try:
        listed = subprocess.run(["git", "ls-files", "-z"], capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return  # not a git checkout
    now = time.time()
    for name in filter(None, listed.decode().split("\0")):
        if os.path.isfile(name):
            os.utime(name, (now, now))
    os.makedirs(os.path.dirname(SETTLED), exist_ok=True)
    with open(SETTLED, "w") as marker:
        marker.write(f"{now}\n")


settle_committed_file_times()
PRESET = config["preset"]
P = load_preset(PRESET)  # validated by algos.core.config against config/schema.yaml ...
validate(P, "../config/schema.yaml")  # ... and by Snakemake's validate, before any job starts
EXPERTS = P["experts_root"]
DEMOS_FILE = dataset_file("", P["common"]["demos"]).name  # demos.npz or demos_stochastic.npz


def demos_file(algo):
    """The dataset file a method's runs read: its registry's ``demos`` if it has one, else the preset's."""
    return dataset_file("", METHODS[algo].demos).name if METHODS[algo].demos else DEMOS_FILE


LOGS = f"logs/{PRESET}"
PRESET_FLAG = f"--preset {PRESET}" if "experts" in P else ""  # a preset's own (tiny) experts
ENV = "../envs/dpig.yaml"


wildcard_constraints:
    task="|".join(P["tasks"]),
    algo="|".join(P["algos"]),
    ds=r"\d+",
    seed=r"\d+",


def run_path(task, ds, algo, seed, preset=PRESET):
    """A run's log.csv (``run_dir``, the one spelling of a run directory); with ``"{task}"``-style
    arguments, the wildcard pattern of the rules' outputs."""
    return str(run_dir(preset, task, ds, algo, seed) / "log.csv")


# `batch: cell`: one job per (task, ds) trains the cell's Ours-family runs together (rules/runs.smk).
BATCH_ALGOS = [a for a in P["algos"] if METHODS[a].batched] if P.get("batch") == "cell" else []
SINGLE_ALGOS = [a for a in P["algos"] if a not in BATCH_ALGOS]
STOPPED = stopped_cells(P)  # (task, ds, algo) of cells stopped before their budget: not trained here


def cell_batch(task, ds):
    """(algo, seed) of the Ours-family runs the cell's batch job trains: those whose log.csv is
    missing, or all of them when none is, so that the job never names (and Snakemake never deletes
    before it runs) a finished run while it trains the others."""
    members = [(a, s) for a in BATCH_ALGOS if (task, ds, a) not in STOPPED for s in P["seeds"]]
    return [(a, s) for a, s in members if not os.path.isfile(run_path(task, ds, a, s))] or members


class BatchJob(NamedTuple):
    """One job that trains several runs in one process (`batch: cell`; the rule in rules/batch.smk)."""

    name: str  # the rule's name
    task: str
    demos: str  # the expert dataset its runs read
    outputs: list[str]  # each run's log.csv
    flags: str  # the `algos run` flags that name its runs and their changes (not --preset, --threads)


BATCH_JOBS: list[BatchJob] = []  # filled by rules/runs.smk and rules/study.smk


def grid(algos, tasks=None):
    """log.csv of every (task, ds, algo, seed) of the preset's grid (``runs_on``), for the given methods,
    but the stopped cells'."""
    return [run_path(t, ds, a, s) for t in (tasks or P["tasks"]) for ds in P["ds"][t]
            for a in algos for s in P["seeds"] if runs_on(a, t) and (t, ds, a) not in STOPPED]


def dataset_input(dataset, runs):
    """``dataset`` as a training job's input where it exists or one of the job's ``runs`` has no
    log.csv; else nothing. The small tasks' datasets are committed and read as they are; Humanoid's are
    sampled on demand, and Snakemake reruns a job whose input another job writes (ancient() or not):
    on a fresh clone, sampling it for one missing run would otherwise retrain every finished run that
    reads it. Where the dataset exists it stays an input, so that a job run here keeps the set of
    inputs it recorded. ancient(): a file time is no reason to retrain (a resumed run refuses a
    dataset of other bytes by its recorded demos_sha256)."""
    if os.path.isfile(dataset) or any(not os.path.isfile(r) for r in runs):
        return ancient(dataset)
    return []


def unfinished_marker(name, runs):
    """A marker output (not committed) while any of ``runs`` has no log.csv. Snakemake does not train a
    missing run behind a report that exists, and a preset's reports are committed while its grid is
    still being trained (six_tasks): the missing marker makes `snakemake figure1` train the missing runs
    and redo the report. With every run finished there is no marker, and nothing to do."""
    return {"marker": touch(f"{LOGS}/{name}.grid-was-unfinished")} if any(not os.path.exists(r) for r in runs) else {}


def output_folder(wildcards, output):
    return os.path.dirname(output[0])


def input_folder(wildcards, input):
    return os.path.dirname(input[0])


# Slurm runtimes (minutes): generous for the paper preset, whose runs are long.
RUN_MINUTES = {"smoke": 10, "laptop": 120}.get(PRESET, 48 * 60)
EXPERT_MINUTES = 10 if PRESET == "smoke" else 300


# The inputs of the report rules (rules/reports.smk): the files of each thing a report of
# config/reports.yaml may read.
def report_runs(report):
    """The preset's runs of the report's methods (all of the preset's where it names none) on its tasks."""
    return grid(report.methods(P) or P["algos"], report.arguments.get("tasks"))


def expert_files(report):
    return [f"{EXPERTS}/{task}/performance.json" for task in P["tasks"]]


def claim_sources(report):
    """The study's table and the paper-settings GAIL (algos/analysis/claims.py), where they exist."""
    return [str(path) for path in CLAIM_SOURCES if path.is_file()]


def compared_runs(report):
    """The `compare_with` preset's runs of its listed methods, on this preset's tasks and dataset sizes."""
    other = load_preset(P["compare_with"]["preset"])
    return [run_path(t, ds, a, s, other["name"]) for t in P["tasks"] if t in other["tasks"]
            for ds in P["ds"][t] if ds in other["ds"][t] for a in P["compare_with"]["algos"] for s in other["seeds"]]


def study_runs(report):
    return [f"{run.out}/log.csv" for run in STUDY_RUNS]


def precision_runs(report):
    """The study's runs that its bfloat16 check compares: the base and the variant, seed for seed."""
    check = P["study"]["precision"]
    return [f"{run.out}/log.csv" for run in STUDY_RUNS if run.algo == check["algo"] and run.task in check["tasks"]
            and run.variant in (check["base"], check["variant"])]


READ_FILES = {"runs": report_runs, "experts": expert_files, "claim_sources": claim_sources,
              "compared_runs": compared_runs, "study_runs": study_runs, "precision_runs": precision_runs}
assert set(READ_FILES) == set(READS), "every input a report may read (algos/core/report_registry.py) has its files here"


def report_files(name):
    """The files that report ``name`` writes for the preset (its marker aside)."""
    return REPORTS[name].files(REPORTS[name].paths(PRESET))


def report_inputs(report):
    """The files of what the report reads: another report's, or those of READ_FILES."""
    return [path for read in report.reads
            for path in (report_files(read) if read in REPORTS else READ_FILES[read](report))]


def report_marker(report):
    """Its marker output (not committed), while any of its runs is missing (unfinished) or always (done:
    Snakemake does not look behind a committed report, and the marker makes a fresh checkout run what
    is missing and render the report again)."""
    if report.marker == "done":
        return {"marker": touch(f"{LOGS}/{report.rule}.done")}
    return unfinished_marker(report.rule, report_runs(report)) if report.marker == "unfinished" else {}
