# dpig-repro: the paper's comparisons as one workflow.
#   snakemake all                          # the default preset (config/config.yaml: six_tasks); profiles/default sets 2 cores
#   snakemake all --config preset=smoke
from snakemake.utils import min_version, validate

min_version("9.0")

configfile: "config/config.yaml"
validate(config, "config/workflow.schema.yaml")

include: "rules/common.smk"
include: "rules/experts.smk"
include: "rules/runs.smk"


if "study" in P:

    include: "rules/study.smk"


include: "rules/reports.smk"
include: "rules/batch.smk"

rule all:
    default_target: True
    input:
        REPORT_TARGETS,  # the preset's reports (config/reports.yaml), with the runs and experts they read
