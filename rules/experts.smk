# Experts and their datasets. Shipped experts (experts/) are only trained where their files are missing.
PRESET_FLAG = f"--preset {PRESET}" if "experts" in P else ""


rule train_expert:
    output:
        model=f"{EXPERTS}/{{task}}/model.zip",
        stats=f"{EXPERTS}/{{task}}/vecnormalize.pkl",
        log=f"{EXPERTS}/{{task}}/training_log.csv",
    log:
        f"{LOGS}/experts/{{task}}.train.log",
    benchmark:
        f"{LOGS}/experts/{{task}}.train.tsv"
    threads: 1
    resources:
        runtime=lambda wc: 10 if PRESET == "smoke" else 180,
        mem_mb=2000,
    shell:
        "python -m algos expert --task {wildcards.task} --out {EXPERTS}/{wildcards.task} "
        "--threads {threads} {PRESET_FLAG} > {log} 2>&1"


rule evaluate_expert:
    input:
        rules.train_expert.output.model,
        rules.train_expert.output.stats,
    output:
        ensure(f"{EXPERTS}/{{task}}/performance.json", non_empty=True),
    log:
        f"{LOGS}/experts/{{task}}.evaluate.log",
    benchmark:
        f"{LOGS}/experts/{{task}}.evaluate.tsv"
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    shell:
        "python -m algos evaluate-expert --task {wildcards.task} --out {EXPERTS}/{wildcards.task} "
        "--threads {threads} {PRESET_FLAG} > {log} 2>&1"


rule demos:
    input:
        rules.train_expert.output.model,
        rules.train_expert.output.stats,
    output:
        ensure(f"{EXPERTS}/{{task}}/demos.npz", non_empty=True),
    log:
        f"{LOGS}/experts/{{task}}.demos.log",
    threads: 1
    resources:
        runtime=30,
        mem_mb=4000,
    shell:
        "python -m algos demos --task {wildcards.task} --expert {EXPERTS}/{wildcards.task} "
        "--out {output} --threads {threads} > {log} 2>&1"
