# One named rule per batch job (BATCH_JOBS, from rules/runs.smk and rules/study.smk): each job's
# outputs are its own list of runs, so the rules cannot share wildcards.


for job in BATCH_JOBS:

    rule:
        name:
            job.name
        input:
            perf=ancient(f"{EXPERTS}/{job.task}/performance.json"),
            demos=dataset_input(job.demos, job.outputs),
        output:
            [ensure(path, non_empty=True) for path in job.outputs],
        params:
            preset=PRESET,
            # a function, so that Snakemake leaves the braces of an --out template alone
            flags=lambda w, flags=job.flags: flags,
        log:
            f"{LOGS}/runs/{job.name}.log",
        benchmark:
            f"{LOGS}/runs/{job.name}.tsv"
        threads: 1
        resources:
            # K runs in one process: no slower than K single runs; one process's memory plus K runs' buffers
            runtime=RUN_MINUTES * len(job.outputs),
            mem_mb=2000 + 2000 * len(job.outputs),
            gpu=int(P["common"]["device"] == "cuda"),
        conda:
            ENV
        shell:
            "python -m algos run {params.flags} --preset {params.preset} --threads {threads} > {log} 2>&1"
