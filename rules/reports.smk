# Figures and tables, gathered over the grid.


rule figure1:
    input:
        grid(FIGURE1_ALGOS),
    output:
        png=f"{FIGURES}/figure1.png",
        pdf=f"{FIGURES}/figure1.pdf",
        **unfinished_marker("figure1", grid(FIGURE1_ALGOS)),
    params:
        preset=PRESET,
        algos=",".join(FIGURE1_ALGOS),
        stem=output_stem,
    log:
        f"{LOGS}/figure1.log",
    conda:
        ENV
    shell:
        "python -m algos report figure1 --preset {params.preset} --algos {params.algos} "
        "--out {params.stem} > {log} 2>&1"


rule figure2:
    input:
        grid(["ours", "mgail"], tasks=["hopper"]) if HAS_FIGURE2 else [],
    output:
        png=f"{FIGURES}/figure2.png",
        pdf=f"{FIGURES}/figure2.pdf",
    params:
        preset=PRESET,
        stem=output_stem,
    log:
        f"{LOGS}/figure2.log",
    conda:
        ENV
    shell:
        "python -m algos report figure2 --preset {params.preset} --out {params.stem} > {log} 2>&1"


rule tables:
    input:
        grid(P["algos"]),
        expand(f"{EXPERTS}/{{task}}/performance.json", task=P["tasks"]),
    output:
        table1=f"{RESULTS}/table1.csv",
        table1_md=f"{RESULTS}/table1.md",
        table2=f"{RESULTS}/table2.csv",
        interactions=f"{RESULTS}/interactions.csv",
        final=f"{RESULTS}/final.csv",
        **unfinished_marker("tables", grid(P["algos"])),  # last: the rule reads its folder off output[0]
    params:
        preset=PRESET,
        out=output_folder,
    log:
        f"{LOGS}/tables.log",
    conda:
        ENV
    shell:
        "python -m algos report tables --preset {params.preset} --out {params.out} > {log} 2>&1"


rule table1:
    input:
        rules.tables.output.table1,
        rules.tables.output.table1_md,


rule table2:
    input:
        rules.tables.output.table2,


rule paper_tables:
    input:
        tables=[rules.tables.output[name] for name in ("table1", "table1_md", "table2", "interactions", "final")],
        # the study's table and the paper-settings GAIL, where they exist (algos/analysis/claims.py)
        claims=[str(path) for path in CLAIM_SOURCES if path.is_file()],
    output:
        PAPER_TABLES,
    params:
        preset=PRESET,
        tables=input_folder,
    log:
        f"{LOGS}/paper_tables.log",
    conda:
        ENV
    shell:
        "python -m algos report paper_tables --preset {params.preset} --tables {params.tables} "
        "--out {output} > {log} 2>&1"


# A preset with `compare_with` (dac): its methods beside another preset's runs of the same experts.
if "compare_with" in P:
    OTHER = load_preset(P["compare_with"]["preset"])

    rule comparison:
        input:
            grid(P["algos"]),
            [run_path(t, ds, a, s, OTHER["name"]) for t in P["tasks"] if t in OTHER["tasks"]
             for ds in P["ds"][t] if ds in OTHER["ds"][t] for a in P["compare_with"]["algos"] for s in OTHER["seeds"]],
        output:
            md=f"{RESULTS}/comparison.md",
            png=f"{RESULTS}/comparison.png",
            pdf=f"{RESULTS}/comparison.pdf",
        params:
            preset=PRESET,
            stem=lambda w, output: os.path.splitext(output.md)[0],
        log:
            f"{LOGS}/comparison.log",
        conda:
            ENV
        shell:
            "python -m algos report comparison --preset {params.preset} --out {params.stem} > {log} 2>&1"


# Aggregates across tasks (rliable) for a preset with more than one task (not the study's variants).
rule aggregate:
    input:
        grid(P["algos"]),
    output:
        md=f"{RESULTS}/aggregate.md",
        png=f"{FIGURES}/{PRESET}_aggregate.png",
        pdf=f"{FIGURES}/{PRESET}_aggregate.pdf",
    params:
        preset=PRESET,
        stem=lambda w, output: os.path.splitext(output.png)[0],
    log:
        f"{LOGS}/aggregate.log",
    conda:
        ENV
    shell:
        "python -m algos report aggregate --preset {params.preset} --out {output.md} --figure {params.stem} "
        "> {log} 2>&1"
