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

