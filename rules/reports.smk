# Figures and tables, gathered over the grid.


rule figure1:
    input:
        grid(FIGURE1_ALGOS),
    output:
        png=f"{FIGURES}/figure1.png",
        pdf=f"{FIGURES}/figure1.pdf",
    log:
        f"{LOGS}/figure1.log",
    shell:
        "python -m algos report figure1 --preset {PRESET} --algos {ALGOS_FIG1} --out {FIGURES}/figure1 > {log} 2>&1"


rule figure2:
    input:
        grid(["ours", "mgail"], tasks=["hopper"]) if HAS_FIGURE2 else [],
    output:
        png=f"{FIGURES}/figure2.png",
        pdf=f"{FIGURES}/figure2.pdf",
    log:
        f"{LOGS}/figure2.log",
    shell:
        "python -m algos report figure2 --preset {PRESET} --out {FIGURES}/figure2 > {log} 2>&1"


rule tables:
    input:
        grid(P["algos"]),
        expand(f"{EXPERTS}/{{task}}/performance.json", task=P["tasks"]),
    output:
        table1=f"{RESULTS}/table1.csv",
        table2=f"{RESULTS}/table2.csv",
        interactions=f"{RESULTS}/interactions.csv",
    log:
        f"{LOGS}/tables.log",
    shell:
        "python -m algos report tables --preset {PRESET} --out {RESULTS} > {log} 2>&1"


rule table1:
    input:
        rules.tables.output.table1,


rule table2:
    input:
        rules.tables.output.table2,


rule paper_tables:
    input:
        rules.tables.output,
    output:
        f"{REPORTS}/paper_tables.md",
    log:
        f"{LOGS}/paper_tables.log",
    shell:
        "python -m algos report paper_tables --preset {PRESET} --tables {RESULTS} --out {output} > {log} 2>&1"
