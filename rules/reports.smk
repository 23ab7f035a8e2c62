# Figures and tables, gathered over the grid: one rule per report of the report registry
# (config/reports.yaml) that the preset has, its inputs from what the entry reads (rules/common.smk).
from algos.core.report_registry import REPORTS, command_flags


REPORT_TARGETS = []  # the outputs of the reports that `snakemake all` builds
for report in REPORTS.values():
    if report.rule is None or not report.of_preset(P):
        continue

    rule:
        name:
            report.rule
        input:
            report_inputs(report),
        output:
            *report_files(report.name),
            **report_marker(report),
        log:
            f"{LOGS}/{report.rule}.log",
        params:
            # the command, made now: a shell string is formatted when the job runs, when the loop's
            # `report` is the registry's last
            command=f"python -m algos report {report.name} {command_flags(REPORTS, report.name, PRESET)}",
        conda:
            ENV
        shell:
            "{params.command} > {log} 2>&1"

    if report.all:
        REPORT_TARGETS += getattr(rules, report.rule).output


# Table 1 and Table 2 alone: the tables report's files of each.
if REPORTS["tables"].of_preset(P):

    rule table1:
        input:
            [path for path in report_files("tables") if os.path.basename(path).startswith("table1.")],


    rule table2:
        input:
            [path for path in report_files("tables") if os.path.basename(path).startswith("table2.")],
