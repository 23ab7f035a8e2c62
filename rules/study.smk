# The study preset (algos/core/study_plan.py): a variant's runs are results/study/<task>/ds<N>/<algo>-<variant>/seed<K>/.
# Phase 2 and the ablations are scheduled once phase 1 is finished: run the `study` target again then.
import shlex

from algos.core import study_plan

STUDY_RUNS = study_plan.planned_runs(P)
# `batch: cell`: a variant's Ours-family seeds train as one batch job (rules/batch.smk); other runs one by one.
STUDY_BATCHES = study_plan.batches(STUDY_RUNS) if BATCH_ALGOS else []
STUDY_SINGLE_ALGOS = [a for a in P["algos"] if not STUDY_BATCHES or a not in BATCH_ALGOS]


rule study_run:
    input:
        perf=f"{EXPERTS}/{{task}}/performance.json",
        demos=lambda w: dataset_input(study_plan.demos_path(P, w.task, w.variant),
                                      [run_path(w.task, w.ds, study_plan.variant_algo(w.algo, w.variant), w.seed)]),
    output:
        ensure(run_path("{task}", "{ds}", study_plan.variant_algo("{algo}", "{variant}"), "{seed}"), non_empty=True),
    wildcard_constraints:
        algo="|".join(STUDY_SINGLE_ALGOS),
        variant=r"[a-z0-9_]+",
    params:
        preset=PRESET,
        out=output_folder,
        sets=lambda w: study_plan.set_flags(P["study"], w.variant),
    log:
        f"{LOGS}/runs/{{task}}_ds{{ds}}_{{algo}}-{{variant}}_seed{{seed}}.log",
    benchmark:
        f"{LOGS}/runs/{{task}}_ds{{ds}}_{{algo}}-{{variant}}_seed{{seed}}.tsv"
    threads: 1
    resources:
        runtime=RUN_MINUTES,
        mem_mb=4000,
        gpu=int(P["common"]["device"] == "cuda"),
    conda:
        ENV
    shell:
        "python -m algos run --algo {wildcards.algo} --task {wildcards.task} --ds {wildcards.ds} "
        "--seed {wildcards.seed} --preset {params.preset} --out {params.out} {params.sets} "
        "--threads {threads} > {log} 2>&1"


for members in STUDY_BATCHES:
    first = members[0]
    out_template = shlex.quote(first.out_template)  # each run's directory, filled in per run by `algos run`
    seeds = ",".join(str(run.seed) for run in members)
    BATCH_JOBS.append(BatchJob(
        name=f"study_batch_{first.task}_ds{first.ds}_{first.algo}-{first.variant}",
        task=first.task,
        demos=study_plan.demos_path(P, first.task, first.variant),
        outputs=[f"{run.out}/log.csv" for run in members],
        flags=f"--algo {first.algo} --task {first.task} --ds {first.ds} --seed {seeds} "
        f"--out {out_template} {study_plan.set_flags(P['study'], first.variant)}",
    ))


# The report is committed while runs are still missing, and Snakemake does not look behind an output
# that exists: the marker (not committed) makes a fresh checkout run the missing runs and redo the report.
rule study:
    input:
        [f"{run.out}/log.csv" for run in STUDY_RUNS],
    output:
        marker=touch(f"{LOGS}/study.done"),
        md=f"{RESULTS}/study.md",
        csv=f"{RESULTS}/study.csv",
        png="figures/study_hopper.png",
        pdf="figures/study_hopper.pdf",
    params:
        preset=PRESET,
        out=lambda w, output: os.path.dirname(output.md),
        stem=lambda w, output: os.path.splitext(output.png)[0],
    log:
        f"{LOGS}/study.log",
    conda:
        ENV
    shell:
        "python -m algos report study --preset {params.preset} --out {params.out} --figure {params.stem} "
        "> {log} 2>&1"


if "precision" in P["study"]:
    PRECISION = P["study"]["precision"]

    rule study_precision:
        input:
            [f"{run.out}/log.csv" for run in STUDY_RUNS
             if run.algo == PRECISION["algo"] and run.task in PRECISION["tasks"]
             and run.variant in (PRECISION["base"], PRECISION["variant"])],
        output:
            md=f"{RESULTS}/precision.md",
            png="figures/study_precision.png",
            pdf="figures/study_precision.pdf",
        params:
            preset=PRESET,
            stem=lambda w, output: os.path.splitext(output.png)[0],
        log:
            f"{LOGS}/study_precision.log",
        conda:
            ENV
        shell:
            "python -m algos report precision --preset {params.preset} --out {output.md} --figure {params.stem} "
            "> {log} 2>&1"
