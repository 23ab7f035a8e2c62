# The reports the suite writes, one entry each (docs/adding-a-report.md). `python -m algos report <name>`
# and the workflow's report rules (rules/reports.smk) are made from these entries.
#   <name>: the report's name on the command line and, where the workflow builds it, its rule's
#     module, function: the function that writes it, called with its outputs' paths and its options'
#              and arguments' values as keyword arguments (out=..., figure=..., preset=..., algos=...)
#     outputs: each output by the command-line option that names it (out: --out, figure: --figure),
#              with its path for the preset ({results}: results/<preset>, {figures} and {paper_tables}:
#              the preset's figures folder and paper_tables.md, {preset}: its name), and
#              suffixes: a path without suffix, whose files are <path><suffix> (a figure: [.png, .pdf]);
#              files: a folder, holding those files; neither: one file
#     options: the other command-line options it takes, each passed on as the argument of that name
#              (optional): preset (--preset), algos (--algos, comma-separated; default: its `algos`
#              argument), or the name of a report it reads (--tables: that report's `out`, by default
#              where that report writes it for the preset)
#     arguments: fixed arguments (optional): algos (the methods it draws: a list, or {all_but: [...]},
#              the preset's methods but those), tasks (a list; default the preset's), title
#     reads:   what its rule's inputs are (optional): runs (the preset's runs of its algos on its tasks),
#              experts (each task's performance.json), claim_sources (the study's table and the
#              paper-settings GAIL, where they exist), compared_runs (the compare_with preset's runs),
#              study_runs, precision_runs (the study's runs, and those of its bfloat16 check), or another
#              report's name (that report's files)
#     needs:   what a preset must have for the report to be one of its own (optional; and every method
#              and task of a fixed algos and tasks): grid (a grid of runs, not the study's variants),
#              study, study_precision, compare_with, several_tasks (more than one task)
#     marker:  an output that is not committed (optional): unfinished (while any of its runs is missing,
#              so that its target trains them and renders it again) or done (always)
#     rule:    the workflow rule's name (optional; default the report's name), or false: no rule, the
#              command line only
#     all:     whether `snakemake all` builds it, in each preset that has it
figure1:
  module: algos.analysis.figures
  function: curve_figure
  outputs: {out: {path: "{figures}/figure1", suffixes: [.png, .pdf]}}
  options: [preset, algos]
  arguments: {algos: {all_but: [mgail]}, title: "Figure 1: PRR against interactions"}
  reads: [runs]
  needs: [grid]
  marker: unfinished
  all: true
figure2:
  module: algos.analysis.figures
  function: curve_figure
  outputs: {out: {path: "{figures}/figure2", suffixes: [.png, .pdf]}}
  options: [preset, algos]
  arguments: {algos: [ours, mgail], tasks: [hopper], title: "Figure 2: Ours and MGAIL on Hopper"}
  reads: [runs]
  all: true
tables:
  module: algos.analysis.reports
  function: write_tables
  outputs: {out: {path: "{results}", files: [table1.csv, table1.md, table2.csv, interactions.csv, final.csv]}}
  options: [preset]
  reads: [runs, experts]
  needs: [grid]
  marker: unfinished
  all: true
paper_tables:
  module: algos.analysis.reports
  function: paper_tables
  outputs: {out: {path: "{paper_tables}"}}
  options: [preset, tables]
  reads: [tables, claim_sources]
  needs: [grid]
  all: true
comparison:
  module: algos.analysis.reports
  function: comparison_report
  outputs: {out: {path: "{results}/comparison", suffixes: [.md, .png, .pdf]}}
  options: [preset]
  reads: [runs, compared_runs]
  needs: [compare_with]
  all: true
aggregate:
  module: algos.analysis.aggregate
  function: aggregate_report
  outputs:
    out: {path: "{results}/aggregate.md"}
    figure: {path: "{figures}/{preset}_aggregate", suffixes: [.png, .pdf]}
  options: [preset]
  reads: [runs]
  needs: [grid, several_tasks]
  all: true
study:
  module: algos.analysis.study
  function: write_report
  outputs:
    out: {path: "{results}", files: [study.md, study.csv]}
    figure: {path: figures/study_hopper, suffixes: [.png, .pdf]}
  options: [preset]
  reads: [study_runs]
  needs: [study]
  marker: done
  all: true
precision:
  module: algos.analysis.precision
  function: write_report
  outputs:
    out: {path: "{results}/precision.md"}
    figure: {path: figures/study_precision, suffixes: [.png, .pdf]}
  options: [preset]
  reads: [precision_runs]
  needs: [study_precision]
  rule: study_precision
  all: true
results:
  module: algos.analysis.results_page
  function: write_page
  outputs: {out: {path: docs/results.md}}
  rule: false
  all: false
readme:
  module: algos.analysis.readme
  function: update_readme
  outputs: {out: {path: README.md}}
  rule: false
  all: false
