# The preset, the grid and the paths every rule file uses.
from algos.config import load_preset
from algos.tasks import get_task

PRESET = config["preset"]
P = load_preset(PRESET)  # validated by algos.config against config/schema.yaml ...
validate(P, "../config/schema.yaml")  # ... and by Snakemake's validate, before any job starts
EXPERTS = P["experts_root"]
RESULTS = f"results/{PRESET}"
LOGS = f"logs/{PRESET}"
# The default preset writes the top-level figures and paper_tables.md; others write under results/.
REPORTS = "." if PRESET == "laptop" else RESULTS
FIGURES = "figures" if PRESET == "laptop" else f"{RESULTS}/figures"
FIGURE1_ALGOS = [a for a in P["algos"] if a != "mgail"]
ALGOS_FIG1 = ",".join(FIGURE1_ALGOS)
HAS_FIGURE2 = "mgail" in P["algos"] and "hopper" in P["tasks"]


wildcard_constraints:
    task="|".join(P["tasks"]),
    algo="|".join(P["algos"]),
    ds=r"\d+",
    seed=r"\d+",


def run_path(task, ds, algo, seed):
    return f"{RESULTS}/{task}/ds{ds}/{algo}/seed{seed}/log.csv"


def grid(algos, tasks=None):
    """log.csv of every (task, ds, algo, seed) of the preset, for the given methods."""
    return [run_path(t, ds, a, s) for t in (tasks or P["tasks"]) for ds in P["ds"][t]
            for a in algos for s in P["seeds"]]


def run_minutes(wildcards):
    """Slurm runtime of one run: generous for the paper preset, whose runs are long."""
    return {"smoke": 10, "laptop": 120}.get(PRESET, 48 * 60)
