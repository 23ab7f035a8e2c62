# One rule for every run of every method (with `batch: cell`, one for the Ours-family runs of each
# (task, ds) cell); a run's checkpoint is not an output, so a killed run resumes from it when the
# workflow is rerun.


rule run:
    input:
        perf=ancient(f"{EXPERTS}/{{task}}/performance.json"),  # rules/experts.smk says why
        demos=lambda w: dataset_input(f"{EXPERTS}/{w.task}/{demos_file(w.algo)}",
                                      [run_path(w.task, w.ds, w.algo, w.seed)]),
    output:
        ensure(run_path("{task}", "{ds}", "{algo}", "{seed}"), non_empty=True),
    wildcard_constraints:
        algo="|".join(SINGLE_ALGOS),
    params:
        preset=PRESET,
    log:
        f"{LOGS}/runs/{{task}}_ds{{ds}}_{{algo}}_seed{{seed}}.log",
    benchmark:
        f"{LOGS}/runs/{{task}}_ds{{ds}}_{{algo}}_seed{{seed}}.tsv"
    threads: 1
    resources:
        runtime=RUN_MINUTES,
        mem_mb=4000,
        gpu=int(P["common"]["device"] == "cuda"),
    conda:
        ENV
    shell:
        "python -m algos run --algo {wildcards.algo} --task {wildcards.task} --ds {wildcards.ds} "
        "--seed {wildcards.seed} --preset {params.preset} --threads {threads} > {log} 2>&1"


# `batch: cell`: one job per (task, ds) cell trains its Ours-family runs (rule in rules/batch.smk).
for task in P["tasks"] if BATCH_ALGOS else []:
    for ds in P["ds"][task]:
        members = cell_batch(task, ds)
        if not members:  # each of its Ours-family methods stopped
            continue
        algos = ",".join(dict.fromkeys(a for a, _ in members))
        seeds = ",".join(str(s) for s in dict.fromkeys(s for _, s in members))
        BATCH_JOBS.append(BatchJob(
            name=f"run_batch_{task}_ds{ds}",
            task=task,
            demos=f"{EXPERTS}/{task}/{DEMOS_FILE}",
            outputs=[run_path(task, ds, a, s) for a, s in members],
            flags=f"--algo {algos} --task {task} --ds {ds} --seed {seeds}",
        ))
