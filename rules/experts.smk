# Experts and their datasets. Shipped experts (experts/) are only trained where their files are missing,
# and their evaluation and datasets only made where those are missing: the inputs are ancient(), since
# a file time moved by a checkout or a copy is no reason to evaluate or sample again (sampled on another
# kind of CPU, a dataset differs in bytes). The training rules read performance.json the same way.
# Replacing a committed expert on purpose: --forcerun evaluate_expert demos, then the runs.


rule train_expert:
    output:
        model=f"{EXPERTS}/{{task}}/model.zip",
        stats=f"{EXPERTS}/{{task}}/vecnormalize.pkl",
        log=f"{EXPERTS}/{{task}}/training_log.csv",
    params:
        out=output_folder,
        preset=PRESET_FLAG,
    log:
        f"{LOGS}/experts/{{task}}.train.log",
    benchmark:
        f"{LOGS}/experts/{{task}}.train.tsv"
    threads: 1
    resources:
        runtime=EXPERT_MINUTES,
        mem_mb=2000,
    conda:
        ENV
    shell:
        "python -m algos expert --task {wildcards.task} --out {params.out} --threads {threads} "
        "{params.preset} > {log} 2>&1"


rule evaluate_expert:
    input:
        ancient(rules.train_expert.output.model),
        ancient(rules.train_expert.output.stats),
    output:
        ensure(f"{EXPERTS}/{{task}}/performance.json", non_empty=True),
    params:
        out=output_folder,
        preset=PRESET_FLAG,
    log:
        f"{LOGS}/experts/{{task}}.evaluate.log",
    benchmark:
        f"{LOGS}/experts/{{task}}.evaluate.tsv"
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    conda:
        ENV
    shell:
        "python -m algos evaluate-expert --task {wildcards.task} --out {params.out} --threads {threads} "
        "{params.preset} > {log} 2>&1"


rule demos:
    input:
        ancient(rules.train_expert.output.model),
        ancient(rules.train_expert.output.stats),
    output:
        ensure(f"{EXPERTS}/{{task}}/demos.npz", non_empty=True),
    params:
        expert=input_folder,
        mode="",
    log:
        f"{LOGS}/experts/{{task}}.demos.log",
    benchmark:
        f"{LOGS}/experts/{{task}}.demos.tsv"
    threads: 1
    resources:
        runtime=30,
        mem_mb=4000,
    conda:
        ENV
    shell:
        "python -m algos demos --task {wildcards.task} --expert {params.expert} --out {output} "
        "{params.mode} --threads {threads} > {log} 2>&1"


use rule demos as demos_stochastic with:
    output:
        ensure(f"{EXPERTS}/{{task}}/demos_stochastic.npz", non_empty=True),
    log:
        f"{LOGS}/experts/{{task}}.demos_stochastic.log",
    benchmark:
        f"{LOGS}/experts/{{task}}.demos_stochastic.tsv"
    params:
        expert=input_folder,
        mode="--mode stochastic",
