# One rule for every run of every method (with `batch: cell`, one for the Ours-family runs of each
# (task, ds) cell); a run's checkpoint is not an output, so a killed run resumes from it when the
# workflow is rerun.


rule run:
    input:
        perf=f"{EXPERTS}/{{task}}/performance.json",
        # a regenerated dataset has the same bytes, so its new file time is no reason to rerun
        demos=ancient(f"{EXPERTS}/{{task}}/{DEMOS_FILE}"),
    output:
        ensure(f"{RESULTS}/{{task}}/ds{{ds}}/{{algo}}/seed{{seed}}/log.csv", non_empty=True),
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


# `batch: cell`: one job per (task, ds) cell; named rules, since each job's outputs are its own list.
for task in P["tasks"] if BATCH_ALGOS else []:
    for ds in P["ds"][task]:
        members = cell_batch(task, ds)

        rule:
            name:
                f"run_batch_{task}_ds{ds}"
            input:
                perf=f"{EXPERTS}/{task}/performance.json",
                demos=ancient(f"{EXPERTS}/{task}/{DEMOS_FILE}"),
            output:
                [ensure(run_path(task, ds, a, s), non_empty=True) for a, s in members],
            params:
                preset=PRESET,
                task=task,
                ds=ds,
                algos=",".join(dict.fromkeys(a for a, _ in members)),
                seeds=",".join(str(s) for s in dict.fromkeys(s for _, s in members)),
            log:
                f"{LOGS}/runs/{task}_ds{ds}_batch.log",
            benchmark:
                f"{LOGS}/runs/{task}_ds{ds}_batch.tsv"
            threads: 1
            resources:
                # K runs in one process: no slower than K single runs; one process's memory plus K runs' buffers
                runtime=RUN_MINUTES * len(members),
                mem_mb=2000 + 2000 * len(members),
                gpu=int(P["common"]["device"] == "cuda"),
            conda:
                ENV
            shell:
                "python -m algos run --algo {params.algos} --task {params.task} --ds {params.ds} "
                "--seed {params.seeds} --preset {params.preset} --threads {threads} > {log} 2>&1"
