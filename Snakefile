# dpig-repro: the paper's comparisons as one workflow.
#   snakemake all                          # laptop preset (default); profiles/default sets 2 cores
#   snakemake all --config preset=smoke
from snakemake.utils import min_version, validate

min_version("9.0")

configfile: "config/config.yaml"
validate(config, "config/workflow.schema.yaml")

include: "rules/common.smk"
include: "rules/experts.smk"
include: "rules/runs.smk"
include: "rules/reports.smk"


if "study" in P:

    include: "rules/study.smk"


include: "rules/batch.smk"

rule all:
    default_target: True
    input:
        rules.study.output if "study" in P else [],
        rules.study_precision.output if "study" in P and "precision" in P["study"] else [],
        rules.figure1.output if "study" not in P else [],
        rules.figure2.output if HAS_FIGURE2 else [],
        rules.tables.output if "study" not in P else [],
        rules.paper_tables.output if "study" not in P else [],
        rules.comparison.output if "compare_with" in P else [],
        rules.aggregate.output if "study" not in P and len(P["tasks"]) > 1 else [],
